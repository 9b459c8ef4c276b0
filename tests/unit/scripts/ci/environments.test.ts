import { readdirSync, readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import {
  type EnvironmentRules,
  parseEnvironmentRules,
  ruleProblems,
  settingsProblems,
  workflowProblems,
} from '../../../../scripts/ci/environments';
import { fromRoot } from '../../../../scripts/lib/paths';

const rules = parseEnvironmentRules(readFileSync(fromRoot('.github/environments.json'), 'utf8'));
const workflows = readdirSync(fromRoot('.github/workflows')).filter((f) => f.endsWith('.yml'));
const job = (on: string, environment: string) =>
  `on:\n${on}\njobs:\n  steal:\n    runs-on: ubuntu-latest\n    environment: ${environment}\n    steps: []\n`;

describe('the GitHub environments', () => {
  it('the documented rules and every workflow agree: no environment a branch’s workflow can use unapproved', () => {
    expect(Object.keys(rules).sort()).toEqual(['preview', 'preview-cleanup', 'production']);
    expect(ruleProblems(rules)).toEqual([]);
    for (const file of workflows)
      expect(workflowProblems(file, readFileSync(fromRoot(`.github/workflows/${file}`), 'utf8'), rules)).toEqual([]);
    expect(rules['preview-cleanup']).toEqual({ requiredReviewers: false, branches: ['main'] });
  });

  it('an environment with neither reviewers nor a branch limit is refused (preview-cleanup as it was)', () => {
    const before: EnvironmentRules = { ...rules, 'preview-cleanup': { requiredReviewers: false, branches: 'any' } };
    expect(ruleProblems(before)).toEqual([expect.stringContaining('preview-cleanup has neither required reviewers nor a branch limit')]);
  });

  it('a workflow a pusher adds that names the clean-up environment from a branch is refused', () => {
    for (const on of ['  push:', '  push:\n    branches: [my-branch]', '  workflow_dispatch:', '  pull_request:'])
      expect(workflowProblems('steal.yml', job(on, 'preview-cleanup'), rules), on).toEqual([
        expect.stringContaining('job steal uses preview-cleanup (no reviewers) on an event that can run from a branch other than main'),
      ]);
    expect(workflowProblems('ok.yml', job('  push:\n    branches: [main]', 'production'), rules)).toEqual([]);
    expect(workflowProblems('x.yml', job('  push:', 'staging'), rules)).toEqual([expect.stringContaining('does not document')]);
  });

  it('compares the repository’s real settings, as GitHub’s API gives them, with the rules', () => {
    const reviewed = { protection_rules: [{ type: 'required_reviewers' }], deployment_branch_policy: null };
    const mainOnly = {
      protection_rules: [{ type: 'branch_policy' }],
      deployment_branch_policy: { protected_branches: false, custom_branch_policies: true },
      branchPolicies: ['main'],
    };
    expect(settingsProblems(rules, { preview: reviewed, 'preview-cleanup': mainOnly, production: mainOnly })).toEqual([]);
    const open = { protection_rules: [], deployment_branch_policy: null };
    expect(settingsProblems(rules, { preview: open, 'preview-cleanup': open, production: null })).toEqual([
      'environment preview must require reviewers',
      'environment preview-cleanup must be limited to the branches main (selected branches), not all branches',
      'environment production is not set up in the repository',
    ]);
    const wider = { ...mainOnly, branchPolicies: ['main', 'release/*'] };
    expect(settingsProblems(rules, { preview: reviewed, 'preview-cleanup': wider, production: mainOnly })).toHaveLength(1);
  });

  it('refuses a malformed rules file', () => {
    expect(() => parseEnvironmentRules('{"environments": {"x": {"branches": []}}}')).toThrow(/requiredReviewers/);
  });
});
