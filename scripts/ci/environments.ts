// The GitHub environments' rules (.github/environments.json) checked against the workflows that
// name them and, given the repository's settings as GitHub's API returns them, against those.
// An environment's secrets reach any job that names it and passes its rules, so an environment
// without required reviewers must be limited to named branches, and every job that names it must
// run only from those branches.
import { parse } from 'yaml';

export interface EnvironmentRule {
  requiredReviewers: boolean;
  /** The branches that may deploy to it: a list, or "any" (allowed only with required reviewers). */
  branches: string[] | 'any';
}

export type EnvironmentRules = Record<string, EnvironmentRule>;

/** Reads .github/environments.json's rules; throws on a malformed file. */
export function parseEnvironmentRules(text: string): EnvironmentRules {
  const json = JSON.parse(text) as { environments?: Record<string, Partial<EnvironmentRule>> };
  const rules: EnvironmentRules = {};
  for (const [name, rule] of Object.entries(json.environments ?? {})) {
    const branches = rule.branches;
    if (typeof rule.requiredReviewers !== 'boolean' || !(branches === 'any' || (Array.isArray(branches) && branches.length > 0)))
      throw new Error(`environment ${name}: give requiredReviewers (true or false) and branches ("any" or a list)`);
    rules[name] = { requiredReviewers: rule.requiredReviewers, branches };
  }
  return rules;
}

/** What is wrong with the rules themselves: an environment anyone's branch may use with no approval. */
export function ruleProblems(rules: EnvironmentRules): string[] {
  return Object.entries(rules)
    .filter(([, rule]) => !rule.requiredReviewers && rule.branches === 'any')
    .map(
      ([name]) => `environment ${name} has neither required reviewers nor a branch limit: any workflow a pusher adds can use its secrets`,
    );
}

type Triggers = Record<string, { branches?: string[] } | null>;

/** The events a workflow runs on, as a map (the `on:` key may be a string, a list or a map). */
function triggersOf(on: unknown): Triggers {
  if (typeof on === 'string') return { [on]: null };
  if (Array.isArray(on)) return Object.fromEntries(on.map((e) => [String(e), null]));
  return (on ?? {}) as Triggers;
}

/** Whether every trigger runs the workflow from one of `branches` only (the ref an environment's branch rule sees). */
function runsOnlyFrom(triggers: Triggers, branches: string[]): boolean {
  return Object.entries(triggers).every(([event, filter]) => {
    // pull_request_target and schedule run the default branch's workflow, at its ref.
    if (event === 'pull_request_target' || event === 'schedule') return branches.includes('main');
    if (event === 'push') return Array.isArray(filter?.branches) && filter.branches.every((b) => branches.includes(b));
    return false;
  });
}

/** The problems of one workflow file against the rules: an undocumented environment, or a job that may run from another branch. */
export function workflowProblems(file: string, text: string, rules: EnvironmentRules): string[] {
  const workflow = parse(text) as { on?: unknown; jobs?: Record<string, { environment?: string | { name?: string } }> };
  // YAML 1.1 reads a bare `on` key as true; the yaml package (1.2) keeps it as "on".
  const triggers = triggersOf(workflow.on ?? (workflow as Record<string, unknown>)['true']);
  const problems: string[] = [];
  for (const [job, spec] of Object.entries(workflow.jobs ?? {})) {
    const name = typeof spec.environment === 'string' ? spec.environment : spec.environment?.name;
    if (name === undefined) continue;
    const rule = rules[name];
    if (!rule) problems.push(`${file}: job ${job} names environment ${name}, which .github/environments.json does not document`);
    else if (!rule.requiredReviewers && rule.branches !== 'any' && !runsOnlyFrom(triggers, rule.branches))
      problems.push(
        `${file}: job ${job} uses ${name} (no reviewers) on an event that can run from a branch other than ${rule.branches.join(', ')}`,
      );
  }
  return problems;
}

/** An environment as GitHub's REST API returns it (GET /repos/{owner}/{repo}/environments/{name}), with its branch policies' names. */
export interface GithubEnvironment {
  protection_rules?: Array<{ type: string }>;
  deployment_branch_policy?: { protected_branches: boolean; custom_branch_policies: boolean } | null;
  branchPolicies?: string[];
}

/** The differences between the documented rules and the repository's settings (an absent environment included). */
export function settingsProblems(rules: EnvironmentRules, live: Record<string, GithubEnvironment | null>): string[] {
  const problems: string[] = [];
  for (const [name, rule] of Object.entries(rules)) {
    const env = live[name];
    if (!env) {
      problems.push(`environment ${name} is not set up in the repository`);
      continue;
    }
    const reviewers = (env.protection_rules ?? []).some((r) => r.type === 'required_reviewers');
    if (rule.requiredReviewers && !reviewers) problems.push(`environment ${name} must require reviewers`);
    if (rule.branches === 'any') continue;
    const policy = env.deployment_branch_policy;
    const listed = [...(env.branchPolicies ?? [])].sort();
    if (!policy?.custom_branch_policies || listed.join() !== [...rule.branches].sort().join())
      problems.push(
        `environment ${name} must be limited to the branches ${rule.branches.join(', ')} (selected branches), not ${policy ? listed.join(', ') || 'protected branches' : 'all branches'}`,
      );
  }
  return problems;
}
