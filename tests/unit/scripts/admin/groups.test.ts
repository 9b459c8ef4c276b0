import { describe, expect, it } from 'vitest';
import { listGroupMembers, parseMember, removeGroup, saveGroup } from '../../../../scripts/admin/groups';
import { useLocalStore } from '../local-store';

const local = useLocalStore('admin-groups');

async function addDataset(title: string): Promise<string> {
  const id = crypto.randomUUID();
  await local
    .store()
    .run("INSERT INTO datasets (id, title, object_prefix, manifest, created_at, updated_at) VALUES (?, ?, ?, '{}', 0, 0)", [
      id,
      title,
      `datasets/${id}`,
    ]);
  return id;
}

describe('the admin CLI’s patient groups, on a real local D1', () => {
  it('reads --member as id, date and label (commas kept in the label), and refuses another shape', () => {
    expect(parseMember('abc-1,2025-03-14,CT, contrast')).toEqual({ datasetId: 'abc-1', date: '2025-03-14', label: 'CT, contrast' });
    for (const bad of ['abc-1', 'abc-1,2025-03-14', ',2025-03-14,CT']) expect(() => parseMember(bad)).toThrow(/--member must be/);
  });

  it('makes, lists, replaces and removes a group as the admin page does, each change audited with the operator', async () => {
    const [today, prior, other] = [await addDataset('Today'), await addDataset('Prior'), await addDataset('Other')];
    const id = await saveGroup(local.store(), [
      { datasetId: today, date: '2025-03-14', label: 'CT 2025-03' },
      { datasetId: prior, date: '2024-11-02', label: 'CT 2024-11' },
    ]);
    const listed = (await listGroupMembers(local.store())).filter((r) => r.group_id === id);
    expect(listed.map((r) => [r.title, r.label, r.study_date])).toEqual([
      ['Prior', 'CT 2024-11', '2024-11-02'],
      ['Today', 'CT 2025-03', '2025-03-14'],
    ]);
    // Refusals: the shared contract's and the shared check's words, and nothing written.
    await expect(saveGroup(local.store(), [{ datasetId: other, date: '2025-01-01', label: 'x' }])).rejects.toThrow(/at least two/);
    await expect(
      saveGroup(local.store(), [
        { datasetId: other, date: '2025-01-01', label: 'x' },
        { datasetId: prior, date: '2025-01-02', label: 'y' },
      ]),
    ).rejects.toThrow('“Prior” is already in another patient group.');
    await expect(
      saveGroup(local.store(), [
        { datasetId: other, date: '2025-13-01', label: 'x' },
        { datasetId: today, date: '2025-01-02', label: 'y' },
      ]),
    ).rejects.toThrow(/calendar date/);
    await saveGroup(
      local.store(),
      [
        { datasetId: today, date: '2025-03-14', label: 'CT 2025-03' },
        { datasetId: other, date: '2023-01-01', label: 'MR 2023' },
      ],
      id,
    );
    const replaced = (await listGroupMembers(local.store())).filter((r) => r.group_id === id);
    expect(replaced.map((r) => r.title)).toEqual(['Other', 'Today']);
    await expect(removeGroup(local.store(), 'no-such-group')).rejects.toThrow(/no patient group/);
    await removeGroup(local.store(), id);
    expect((await listGroupMembers(local.store())).filter((r) => r.group_id === id)).toEqual([]);
    const audit = await local
      .store()
      .query<{ action: string; actor_id: string }>('SELECT action, actor_id FROM audit_log WHERE target = ? ORDER BY rowid', [id]);
    expect(audit.map((a) => a.action)).toEqual(['group.create', 'group.edit', 'group.delete']);
    expect(audit.every((a) => a.actor_id.startsWith('cli:'))).toBe(true);
    // The datasets stay.
    expect(await local.store().query('SELECT id FROM datasets WHERE id IN (?, ?, ?)', [today, prior, other])).toHaveLength(3);
  });
});
