/**
 * Patient groups' writes and checks as plain statements, `[sql, params]`, with no D1 type: the
 * Worker (db/groups.ts) and the admin CLI make and check a group the same way.
 */
import type { GroupMemberInput } from '../../../contracts/api/groups';

export type GroupStatement = [sql: string, params: Array<string | number | null>];

/** Makes a group of these members, or (existing) replaces a group's members: one batch. */
export function writeGroupStatements(
  id: string,
  members: readonly GroupMemberInput[],
  actorId: string | null,
  now: number,
  existing: boolean,
): GroupStatement[] {
  return [
    existing
      ? ['UPDATE patient_groups SET updated_at = ? WHERE id = ?', [now, id]]
      : ['INSERT INTO patient_groups (id, created_by, created_at, updated_at) VALUES (?, ?, ?, ?)', [id, actorId, now, now]],
    ['DELETE FROM patient_group_members WHERE group_id = ?', [id]],
    ...members.map(
      (m): GroupStatement => [
        'INSERT INTO patient_group_members (dataset_id, group_id, label, study_date) VALUES (?, ?, ?, ?)',
        [m.datasetId, id, m.label, m.date],
      ],
    ),
  ];
}

/** Ends a group (its datasets stay, in no group). */
export const deleteGroupStatement = (id: string): GroupStatement => ['DELETE FROM patient_groups WHERE id = ?', [id]];

/**
 * Why these members cannot form group `id` (null: they can): a dataset that does not exist, or
 * one already in another group. Checked before the write so the admin is told which; the
 * dataset's primary key in the members table still refuses a race between two writes.
 */
export const MEMBER_CHECK_SQL = `SELECT d.id AS id, d.title AS title, m.group_id AS groupId
  FROM datasets d LEFT JOIN patient_group_members m ON m.dataset_id = d.id WHERE d.id IN (SELECT value FROM json_each(?))`;

export function memberProblem(
  members: readonly GroupMemberInput[],
  found: ReadonlyArray<{ id: string; title: string; groupId: string | null }>,
  id: string,
): string | null {
  const missing = members.filter((m) => !found.some((f) => f.id === m.datasetId));
  if (missing.length) return `No dataset with the id ${missing[0]!.datasetId}.`;
  // The first of the members, in the admin's order, that another group holds.
  const taken = members.map((m) => found.find((f) => f.id === m.datasetId)!).find((f) => f.groupId !== null && f.groupId !== id);
  return taken ? `“${taken.title}” is already in another patient group.` : null;
}
