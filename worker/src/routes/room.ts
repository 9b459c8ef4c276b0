import type { Hono } from 'hono';
import type { AppEnv } from '../app-env';
import { define } from '../auth/policy';
import { ApiError } from '../errors';
import { idParam } from '../http/guards';
import { colourOf, type Guest } from '../room/reading-room';
import { roomOf } from '../room/notify';

/** The live room's door: a WebSocket upgrade, authorised like any other call. */
export function roomRoutes(app: Hono<AppEnv>): void {
  define(
    app,
    'GET',
    '/api/datasets/:id/room',
    { policy: { access: 'role', role: 'viewer', dataset: true }, answer: 'socket' },
    async (c) => {
      if (c.req.header('Upgrade')?.toLowerCase() !== 'websocket')
        throw new ApiError(426, 'upgrade_required', 'This address takes a WebSocket connection.');
      // Browsers send the page's Origin with an upgrade and no CORS check applies: only this site's own pages get in.
      if (c.req.header('Origin') !== new URL(c.req.url).origin)
        throw new ApiError(403, 'cross_origin', 'This request must come from the Tessera site itself.');
      const datasetId = idParam(c);
      const { user, tokenHash } = c.var.session;
      const guest: Guest = {
        id: crypto.randomUUID(),
        userId: user.id,
        username: user.username,
        tokenHash,
        datasetId,
        colour: colourOf(user.id),
        presenting: false,
        following: null,
        window: { start: Date.now(), count: 0 },
      };
      const answer = await roomOf(c.env, datasetId).fetch(
        new Request('https://room/connect', { headers: { Upgrade: 'websocket', 'X-Room-Guest': JSON.stringify(guest) } }),
      );
      if (answer.status === 429)
        throw new ApiError(429, 'too_many_sockets', 'This study is open in too many of your tabs; close one and try again.');
      return answer;
    },
  );
}
