/** Patient groups in D1 (migrations/0011_patient_groups.sql): the Worker's reads. */
import type { PatientGroup } from '../../../contracts/api/groups';
import { MEMBER_CHECK_SQL, type GroupStatement } from './group-statements';

/** A shared statement bound for D1. */
export const preparedGroupStatement = (db: D1Database, [sql, params]: GroupStatement) => db.prepare(sql).bind(...params);

/** The datasets of these ids that exist, with the group each is in (for memberProblem). */
export async function groupCandidates(db: D1Database, ids: readonly string[]) {
  const { results } = await db
    .prepare(MEMBER_CHECK_SQL)
    .bind(JSON.stringify(ids))
    .all<{ id: string; title: string; groupId: string | null }>();
  return results;
}

interface MemberRow {
  group_id: string;
  updated_at: number;
  dataset_id: string | null;
  title: string | null;
  label: string | null;
  study_date: string | null;
}

/** Rows of groups with their members, oldest study first, to groups. */
function toGroups(rows: readonly MemberRow[]): PatientGroup[] {
  const groups = new Map<string, PatientGroup>();
  for (const r of rows) {
    const g = groups.get(r.group_id) ?? { id: r.group_id, updatedAt: r.updated_at, members: [] };
    if (r.dataset_id) g.members.push({ datasetId: r.dataset_id, title: r.title!, label: r.label!, date: r.study_date! });
    groups.set(r.group_id, g);
  }
  return [...groups.values()];
}

const GROUP_ROWS = `SELECT g.id AS group_id, g.updated_at, m.dataset_id, d.title, m.label, m.study_date
  FROM patient_groups g LEFT JOIN patient_group_members m ON m.group_id = g.id LEFT JOIN datasets d ON d.id = m.dataset_id`;

/** Every group (the admin's view), the last changed first. */
export async function listGroups(db: D1Database): Promise<PatientGroup[]> {
  const { results } = await db.prepare(`${GROUP_ROWS} ORDER BY g.updated_at DESC, g.id, m.study_date, m.label`).all<MemberRow>();
  return toGroups(results);
}

export async function groupById(db: D1Database, id: string): Promise<PatientGroup | null> {
  const { results } = await db.prepare(`${GROUP_ROWS} WHERE g.id = ? ORDER BY m.study_date, m.label`).bind(id).all<MemberRow>();
  return toGroups(results)[0] ?? null;
}

/**
 * The members of a dataset's group that a user may see (userId null: an admin, who sees all),
 * itself included, oldest study first. A member without the user's grant is not in the answer at
 * all: nothing of it (title, label, how many) reaches a reader who may not see it.
 */
export async function visibleMembers(db: D1Database, datasetId: string, userId: string | null) {
  const { results } = await db
    .prepare(
      `SELECT m.dataset_id AS datasetId, d.title, d.modality, m.label, m.study_date AS date
       FROM patient_group_members self
       JOIN patient_group_members m ON m.group_id = self.group_id
       JOIN datasets d ON d.id = m.dataset_id
       WHERE self.dataset_id = ?1
         AND (?2 IS NULL OR EXISTS (SELECT 1 FROM dataset_grants g WHERE g.dataset_id = m.dataset_id AND g.user_id = ?2))
       ORDER BY m.study_date, m.label`,
    )
    .bind(datasetId, userId)
    .all<{ datasetId: string; title: string; modality: string; label: string; date: string }>();
  return results.map((m) => ({ ...m, current: m.datasetId === datasetId }));
}
