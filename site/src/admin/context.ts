import type { z } from 'zod';
import type { AdminDatasetsAnswer, GrantsAnswer, UsersAnswer } from '../../../contracts/api/admin';
import type { PublicUser } from '../../../contracts/api/users';
import { api, ApiFailure } from '../ui/api';
import { byId } from '../ui/dom';

export type AdminDataset = z.infer<typeof AdminDatasetsAnswer>['datasets'][number];
export type Grant = z.infer<typeof GrantsAnswer>['grants'][number];

/** What the admin page's sections share: the data, one status line, one way to run an action. */
export interface AdminContext {
  me: PublicUser;
  users: PublicUser[];
  datasets: AdminDataset[];
  grants: Grant[];
  /** Reloads users, datasets and grants, then redraws every section. */
  reload(): Promise<void>;
  /**
   * Runs an action: its success message, or "Not done: <the server's reason>" on the status
   * line (the one error funnel of the page). True when it succeeded.
   */
  act(what: () => Promise<string>): Promise<boolean>;
  /** Shows a secret once (a one-time password, an invitation link, an enrolment code). */
  showSecret(text: string, value: string): void;
}

export function createContext(me: PublicUser, redraw: () => void): AdminContext {
  const status = byId('admin-status');
  const ctx: AdminContext = {
    me,
    users: [],
    datasets: [],
    grants: [],
    async reload() {
      const [users, datasets, grants] = await Promise.all([
        api<z.infer<typeof UsersAnswer>>('GET', '/api/admin/users'),
        api<z.infer<typeof AdminDatasetsAnswer>>('GET', '/api/admin/datasets'),
        api<z.infer<typeof GrantsAnswer>>('GET', '/api/admin/grants'),
      ]);
      ctx.users = users.users.sort((a, b) => a.username.localeCompare(b.username));
      ctx.datasets = datasets.datasets;
      ctx.grants = grants.grants;
      redraw();
    },
    async act(what) {
      try {
        status.textContent = await what();
        return true;
      } catch (err) {
        const reason = err instanceof ApiFailure ? (Object.values(err.fields)[0] ?? err.message) : 'the server could not be reached.';
        status.textContent = `Not done: ${reason}`;
        return false;
      }
    },
    showSecret(text, value) {
      byId('secret-text').textContent = text;
      byId('secret-value').textContent = value;
      byId('secret').hidden = false;
      byId('secret').scrollIntoView({ block: 'nearest' });
    },
  };
  byId('secret-hide').addEventListener('click', () => {
    byId('secret').hidden = true;
    byId('secret-value').textContent = '';
  });
  return ctx;
}
