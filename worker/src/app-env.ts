/** Hono's environment for this Worker: the bindings from wrangler.toml (`Env`, made by `wrangler types`). */
export type AppEnv = { Bindings: Env };
