import type { Session } from './auth/sessions';

/** Hono's environment for this Worker: the bindings from wrangler.toml (`Env`, made by `wrangler types`) and per-request state. */
export type AppEnv = {
  Bindings: Env;
  Variables: { session: Session };
};
