// npm run ci:environments [-- --live OWNER/REPO]
// Checks the workflows in .github/workflows against the documented GitHub environments
// (.github/environments.json, scripts/ci/environments.ts); with --live, also the repository's real
// environment settings through GitHub's API (GITHUB_TOKEN in the environment, never an argument).
import { readdirSync, readFileSync } from 'node:fs';
import { InputError } from '../../converter/errors';
import { defineCli, parseCommandLine, runCli } from '../lib/cli';
import { fromRoot } from '../lib/paths';
import { type GithubEnvironment, parseEnvironmentRules, ruleProblems, settingsProblems, workflowProblems } from './environments';

const CLI = defineCli({
  name: 'ci:environments',
  usage: 'usage: ci:environments [-- --live OWNER/REPO]  (--live needs GITHUB_TOKEN)',
  options: { live: { type: 'string' } },
});

async function github(path: string, token: string): Promise<unknown | null> {
  const response = await fetch(`https://api.github.com${path}`, {
    headers: { Authorization: `Bearer ${token}`, Accept: 'application/vnd.github+json', 'X-GitHub-Api-Version': '2022-11-28' },
    signal: AbortSignal.timeout(15_000),
  });
  if (response.status === 404) return null;
  if (!response.ok)
    throw new InputError(`GitHub answered ${response.status} for ${path}; the token needs read access to the repository's administration`);
  return response.json();
}

async function liveEnvironments(repo: string, names: string[]): Promise<Record<string, GithubEnvironment | null>> {
  const token = process.env['GITHUB_TOKEN'];
  if (!token) throw new InputError('--live needs GITHUB_TOKEN in the environment');
  if (!/^[\w.-]+\/[\w.-]+$/.test(repo)) throw new InputError('--live takes OWNER/REPO');
  const live: Record<string, GithubEnvironment | null> = {};
  for (const name of names) {
    const env = (await github(`/repos/${repo}/environments/${encodeURIComponent(name)}`, token)) as GithubEnvironment | null;
    if (env?.deployment_branch_policy?.custom_branch_policies) {
      const policies = (await github(`/repos/${repo}/environments/${encodeURIComponent(name)}/deployment-branch-policies`, token)) as {
        branch_policies?: Array<{ name: string }>;
      } | null;
      env.branchPolicies = (policies?.branch_policies ?? []).map((p) => p.name);
    }
    live[name] = env;
  }
  return live;
}

runCli(CLI, async (argv) => {
  const { values } = parseCommandLine(CLI, argv);
  const rules = parseEnvironmentRules(readFileSync(fromRoot('.github/environments.json'), 'utf8'));
  const dir = fromRoot('.github/workflows');
  const problems = [
    ...ruleProblems(rules),
    ...readdirSync(dir)
      .filter((f) => /\.ya?ml$/.test(f))
      .flatMap((f) => workflowProblems(f, readFileSync(`${dir}/${f}`, 'utf8'), rules)),
  ];
  if (values.live) problems.push(...settingsProblems(rules, await liveEnvironments(values.live, Object.keys(rules))));
  for (const problem of problems) console.error(`ci:environments: ${problem}`);
  if (problems.length) process.exit(1);
  console.log(
    `[tessera] ${Object.keys(rules).length} environments as documented${values.live ? ` in ${values.live}` : ' (workflows only)'}`,
  );
});
