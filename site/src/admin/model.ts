import type { PublicUser } from '../../../contracts/api/users';
import type { GrantRow } from '../../../contracts/api/admin';

/**
 * The admin page's pure logic: which users a search shows, the grants matrix, and the audit log's
 * query string from the filter form. The page's modules only draw what these compute.
 */

/** Users whose username, name, email or role contains every word of the query (any case). */
export function matchUsers<U extends Pick<PublicUser, 'username' | 'name' | 'email' | 'role'>>(users: readonly U[], query: string): U[] {
  const words = query.toLowerCase().split(/\s+/).filter(Boolean);
  if (!words.length) return [...users];
  return users.filter((u) => {
    const text = `${u.username} ${u.name} ${u.email} ${u.role}`.toLowerCase();
    return words.every((w) => text.includes(w));
  });
}

export interface MatrixCell {
  datasetId: string;
  granted: boolean;
}

/**
 * The users × datasets matrix: a row per user (admins see every dataset without grants, so they
 * are left out), a cell per dataset in the datasets' order, granted or not.
 */
export function grantMatrix<U extends Pick<PublicUser, 'id' | 'role'>>(
  users: readonly U[],
  datasets: ReadonlyArray<{ id: string }>,
  grants: ReadonlyArray<Pick<GrantRow, 'userId' | 'datasetId'>>,
): Array<{ user: U; cells: MatrixCell[] }> {
  const granted = new Set(grants.map((g) => `${g.userId}\u0000${g.datasetId}`));
  return users
    .filter((u) => u.role !== 'admin')
    .map((user) => ({ user, cells: datasets.map((d) => ({ datasetId: d.id, granted: granted.has(`${user.id}\u0000${d.id}`) })) }));
}

export interface AuditFilterForm {
  /** A username (turned into its id), or an actor as stored (an id, `cli:…`). */
  actor: string;
  action: string;
  target: string;
  outcome: string;
  /** Dates as a date input gives them (YYYY-MM-DD), in the reader's time zone; both days included. */
  from: string;
  to: string;
}

const DAY = /^(\d{4})-(\d{2})-(\d{2})$/;

/** The start of a local calendar day, in ms, or null for an empty or malformed date. */
export function localDayStart(date: string): number | null {
  const m = DAY.exec(date);
  if (!m) return null;
  const t = new Date(Number(m[1]), Number(m[2]) - 1, Number(m[3])).getTime();
  return Number.isNaN(t) ? null : t;
}

/** The query string of `GET /api/admin/audit` (and its CSV) for a filter, a page size and a cursor. */
export function auditQuery(
  filter: AuditFilterForm,
  users: ReadonlyArray<Pick<PublicUser, 'id' | 'username'>>,
  page: { limit?: number; before?: number | null } = {},
): string {
  const params = new URLSearchParams();
  const actor = filter.actor.trim();
  if (actor) params.set('actor', users.find((u) => u.username.toLowerCase() === actor.toLowerCase())?.id ?? actor);
  for (const key of ['action', 'target', 'outcome'] as const) if (filter[key].trim()) params.set(key, filter[key].trim());
  const since = localDayStart(filter.from);
  const to = localDayStart(filter.to);
  if (since !== null) params.set('since', String(since));
  // Through the end of the last day: the start of the next one, exclusive.
  if (to !== null) params.set('until', String(new Date(new Date(to).setDate(new Date(to).getDate() + 1)).getTime()));
  if (page.limit) params.set('limit', String(page.limit));
  if (page.before) params.set('before', String(page.before));
  return params.toString();
}

/** Who an audit row's actor is, as a reader knows them: the username when it is a user, else as stored. */
export function actorName(actorId: string | null, users: ReadonlyArray<Pick<PublicUser, 'id' | 'username'>>): string {
  if (actorId === null) return '(nobody signed in)';
  return users.find((u) => u.id === actorId)?.username ?? actorId;
}
