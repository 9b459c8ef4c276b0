import type { Hono } from 'hono';
import { DatasetGroupAnswer, GroupAnswer, GroupBody, GroupsAnswer, type GroupInput } from '../../../contracts/api/groups';
import { OkAnswer } from '../../../contracts/api/users';
import type { AppEnv } from '../app-env';
import { define } from '../auth/policy';
import { auditStatement } from '../db/audit';
import { groupById, groupCandidates, listGroups, preparedGroupStatement as prepared, visibleMembers } from '../db/groups';
import { deleteGroupStatement, memberProblem, writeGroupStatements } from '../db/group-statements';
import { ApiError } from '../errors';
import { idParam } from '../http/guards';

const ADMIN = { access: 'role', role: 'admin' } as const;

/** Makes or replaces a group after checking its datasets; a race for a dataset answers 409 as the check would. */
async function writeGroup(db: D1Database, id: string, body: GroupInput, actorId: string, existing: boolean): Promise<void> {
  const found = await groupCandidates(
    db,
    body.members.map((m) => m.datasetId),
  );
  const problem = memberProblem(body.members, found, id);
  if (problem) throw new ApiError(problem.startsWith('No dataset') ? 400 : 409, 'group_members', problem, { members: problem });
  const detail = { members: body.members.map((m) => ({ datasetId: m.datasetId, label: m.label, date: m.date })) };
  try {
    await db.batch([
      ...writeGroupStatements(id, body.members, actorId, Date.now(), existing).map((s) => prepared(db, s)),
      auditStatement(db, { actorId, action: existing ? 'group.edit' : 'group.create', target: id, outcome: 'ok', detail }),
    ]);
  } catch (err) {
    if (/UNIQUE|PRIMARY KEY|constraint/i.test(String(err))) {
      const message = 'A dataset of the group was put in another patient group meanwhile.';
      throw new ApiError(409, 'group_members', message, { members: message });
    }
    throw err;
  }
}

/** Patient groups: the admin's links between a patient's datasets, and what a reader may see of their dataset's group. */
export function groupRoutes(app: Hono<AppEnv>): void {
  define(app, 'GET', '/api/admin/groups', { policy: ADMIN, answer: GroupsAnswer }, async (c, { send }) =>
    send({ groups: await listGroups(c.env.DB) }),
  );

  define(app, 'POST', '/api/admin/groups', { policy: ADMIN, body: GroupBody, answer: GroupAnswer }, async (c, { send, readBody }) => {
    const body = await readBody();
    const id = crypto.randomUUID();
    await writeGroup(c.env.DB, id, body, c.var.session.user.id, false);
    return send({ group: (await groupById(c.env.DB, id))! }, 201);
  });

  define(app, 'PUT', '/api/admin/groups/:id', { policy: ADMIN, body: GroupBody, answer: GroupAnswer }, async (c, { send, readBody }) => {
    const id = idParam(c);
    if (!(await groupById(c.env.DB, id))) throw new ApiError(404, 'not_found', 'No such patient group.');
    await writeGroup(c.env.DB, id, await readBody(), c.var.session.user.id, true);
    return send({ group: (await groupById(c.env.DB, id))! });
  });

  define(app, 'DELETE', '/api/admin/groups/:id', { policy: ADMIN, answer: OkAnswer }, async (c, { send }) => {
    const db = c.env.DB;
    const id = idParam(c);
    if (!(await groupById(db, id))) throw new ApiError(404, 'not_found', 'No such patient group.');
    await db.batch([
      prepared(db, deleteGroupStatement(id)),
      auditStatement(db, { actorId: c.var.session.user.id, action: 'group.delete', target: id, outcome: 'ok' }),
    ]);
    return send({ ok: true });
  });

  define(
    app,
    'GET',
    '/api/datasets/:id/group',
    { policy: { access: 'role', role: 'viewer', dataset: true }, answer: DatasetGroupAnswer },
    async (c, { send }) => {
      const { user } = c.var.session;
      return send({ members: await visibleMembers(c.env.DB, idParam(c), user.role === 'admin' ? null : user.id) });
    },
  );
}
