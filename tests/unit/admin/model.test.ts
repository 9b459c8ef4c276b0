import { describe, expect, it } from 'vitest';
import { actorName, auditQuery, grantMatrix, localDayStart, matchUsers } from '../../../site/src/admin/model';

const users = [
  { id: 'u1', username: 'dr.ada', name: 'Ada Lovelace', email: 'ada@example.org', role: 'clinician' as const },
  { id: 'u2', username: 'root', name: 'The Admin', email: 'admin@example.org', role: 'admin' as const },
  { id: 'u3', username: 'guest', name: 'Visiting Reader', email: '', role: 'viewer' as const },
];
const blank = { actor: '', action: '', target: '', outcome: '', from: '', to: '' };

describe('the admin page model', () => {
  it('finds users by every word of a search, in any field and any case', () => {
    expect(matchUsers(users, '').map((u) => u.id)).toEqual(['u1', 'u2', 'u3']);
    expect(matchUsers(users, 'ADA').map((u) => u.id)).toEqual(['u1']);
    expect(matchUsers(users, 'example admin').map((u) => u.id)).toEqual(['u2']);
    expect(matchUsers(users, 'viewer reader').map((u) => u.id)).toEqual(['u3']);
    expect(matchUsers(users, 'nobody')).toEqual([]);
  });

  it('builds the grants matrix in the datasets’ order, leaving admins out (they need no grant)', () => {
    const matrix = grantMatrix(
      users,
      [{ id: 'd1' }, { id: 'd2' }],
      [
        { userId: 'u1', datasetId: 'd2' },
        { userId: 'u3', datasetId: 'd1' },
        { userId: 'u2', datasetId: 'd1' },
      ],
    );
    expect(matrix.map((r) => r.user.id)).toEqual(['u1', 'u3']);
    expect(matrix.map((r) => r.cells.map((c) => c.granted))).toEqual([
      [false, true],
      [true, false],
    ]);
    expect(matrix[0]!.cells.map((c) => c.datasetId)).toEqual(['d1', 'd2']);
  });

  it('writes the audit query: a username becomes its id, dates cover whole local days, empty fields are left out', () => {
    expect(auditQuery(blank, users)).toBe('');
    const q = new URLSearchParams(
      auditQuery({ actor: 'DR.ADA', action: ' grant.add ', target: '', outcome: 'ok', from: '2026-03-01', to: '2026-03-02' }, users, {
        limit: 50,
        before: 120,
      }),
    );
    expect(q.get('actor')).toBe('u1');
    expect(q.get('action')).toBe('grant.add');
    expect(q.has('target')).toBe(false);
    expect(Number(q.get('since'))).toBe(new Date(2026, 2, 1).getTime());
    expect(Number(q.get('until'))).toBe(new Date(2026, 2, 3).getTime());
    expect([q.get('limit'), q.get('before')]).toEqual(['50', '120']);
    // An actor that is no username is sent as written (a CLI operator, an id).
    expect(new URLSearchParams(auditQuery({ ...blank, actor: 'cli:ops@host' }, users)).get('actor')).toBe('cli:ops@host');
    expect(new URLSearchParams(auditQuery({ ...blank, from: '2026-13-45x' }, users)).has('since')).toBe(false);
  });

  it('reads dates as the date field gives them and names actors', () => {
    expect(localDayStart('2026-01-31')).toBe(new Date(2026, 0, 31).getTime());
    expect(localDayStart('')).toBeNull();
    expect(localDayStart('31/01/2026')).toBeNull();
    expect(actorName('u2', users)).toBe('root');
    expect(actorName('cli:ops@host', users)).toBe('cli:ops@host');
    expect(actorName(null, users)).toBe('(nobody signed in)');
  });
});
