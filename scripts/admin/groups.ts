import { GroupBody, type GroupMemberInput } from '../../contracts/api/groups';
import { InputError } from '../../converter/errors';
import { deleteGroupStatement, MEMBER_CHECK_SQL, memberProblem, writeGroupStatements } from '../../worker/src/db/group-statements';
import { auditStatement, type Store } from '../lib/store';

/**
 * The admin CLI's patient groups: the same statements and checks as the admin page's (the
 * Worker's db/groups.ts), over a local or remote store, each change audited with the operator.
 */

/** `--member DATASET-ID,YYYY-MM-DD,LABEL` (the label is the rest, commas and all). */
export function parseMember(text: string): GroupMemberInput {
  const [datasetId, date, ...label] = text.split(',');
  if (!datasetId || !date || !label.length) throw new InputError(`--member must be DATASET-ID,YYYY-MM-DD,LABEL (got "${text}")`);
  return { datasetId: datasetId.trim(), date: date.trim(), label: label.join(',').trim() };
}

/** Makes a group of these members (or, given its id, replaces that group's); its id. */
export async function saveGroup(store: Store, members: GroupMemberInput[], id?: string): Promise<string> {
  const parsed = GroupBody.safeParse({ members });
  if (!parsed.success) throw new InputError(`the group is refused: ${parsed.error.issues[0]!.message}`);
  const groupId = id ?? crypto.randomUUID();
  if (id && !(await store.query('SELECT id FROM patient_groups WHERE id = ?', [id])).length)
    throw new InputError(`no patient group with id ${id}`);
  const found = await store.query<{ id: string; title: string; groupId: string | null }>(MEMBER_CHECK_SQL, [
    JSON.stringify(parsed.data.members.map((m) => m.datasetId)),
  ]);
  const problem = memberProblem(parsed.data.members, found, groupId);
  if (problem) throw new InputError(problem);
  const detail = { members: parsed.data.members };
  await store.batch([
    ...writeGroupStatements(groupId, parsed.data.members, null, Date.now(), Boolean(id)),
    auditStatement(store, id ? 'group.edit' : 'group.create', groupId, detail, 'admin-cli'),
  ]);
  return groupId;
}

export async function removeGroup(store: Store, id: string): Promise<void> {
  if (!(await store.query('SELECT id FROM patient_groups WHERE id = ?', [id])).length)
    throw new InputError(`no patient group with id ${id}`);
  await store.batch([deleteGroupStatement(id), auditStatement(store, 'group.delete', id, {}, 'admin-cli')]);
}

/** Every group with its members (oldest study first), for `group list`. */
export async function listGroupMembers(store: Store) {
  return store.query<{
    group_id: string;
    dataset_id: string | null;
    title: string | null;
    label: string | null;
    study_date: string | null;
  }>(
    `SELECT g.id AS group_id, m.dataset_id, d.title, m.label, m.study_date
     FROM patient_groups g LEFT JOIN patient_group_members m ON m.group_id = g.id LEFT JOIN datasets d ON d.id = m.dataset_id
     ORDER BY g.updated_at DESC, g.id, m.study_date, m.label`,
  );
}
