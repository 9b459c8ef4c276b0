import { describe, expect, it } from 'vitest';
import { R2_DELETE_LIMIT } from '../../../../contracts/storage';
import { useLocalStore } from '../local-store';

const local = useLocalStore('store');

describe('the local store (Miniflare on its own state, the real migrations)', () => {
  it('binds parameters, and throws D1’s own message for a statement that fails', async () => {
    const store = local.store();
    await store.run("INSERT INTO audit_log (at, actor_id, action, target, outcome, detail) VALUES (?, ?, ?, ?, 'ok', ?)", [
      1,
      'cli:test',
      'store.test',
      "it's quoted",
      '{}',
    ]);
    const rows = await store.query<{ target: string; at: number }>('SELECT target, at FROM audit_log WHERE action = ?', ['store.test']);
    expect(rows).toEqual([{ target: "it's quoted", at: 1 }]);
    await expect(store.query('SELECT * FROM no_such_table')).rejects.toThrow(/no such table/);
  });

  it('runs a batch as one: a failing statement undoes the ones before it', async () => {
    const store = local.store();
    const insert =
      "INSERT INTO audit_log (at, actor_id, action, target, outcome, detail) VALUES (2, 'cli:test', 'store.batch', 't', 'ok', '{}')";
    await expect(
      store.batch([
        [insert, []],
        ['INSERT INTO no_such_table VALUES (?)', [1]],
      ]),
    ).rejects.toThrow(/no such table/);
    expect(await store.query("SELECT * FROM audit_log WHERE action = 'store.batch'")).toEqual([]);
    await store.batch([
      [insert, []],
      [insert, []],
    ]);
    expect(await store.query("SELECT * FROM audit_log WHERE action = 'store.batch'")).toHaveLength(2);
  });

  it('keeps objects byte for byte, a view into a larger buffer included, and deletes more than one call allows', async () => {
    const store = local.store();
    const pooled = Buffer.from(Array.from({ length: 300 }, (_, i) => i % 256));
    const view = pooled.subarray(10, 266);
    await store.putObject('test/one.bin', view, 'application/octet-stream');
    expect(await store.getObject('test/one.bin')).toEqual(new Uint8Array(view));
    expect(await store.getObject('test/none.bin')).toBeNull();
    const keys = Array.from({ length: R2_DELETE_LIMIT + 2 }, (_, i) => `test/many/${i}`);
    await store.putObject(keys[0]!, new Uint8Array([1]), 'application/octet-stream');
    await store.putObject(keys.at(-1)!, new Uint8Array([2]), 'application/octet-stream');
    await store.deleteObjects(keys);
    expect(await store.getObject(keys[0]!)).toBeNull();
    expect(await store.getObject(keys.at(-1)!)).toBeNull();
    await store.deleteObject('test/one.bin');
    expect(await store.getObject('test/one.bin')).toBeNull();
  });
});
