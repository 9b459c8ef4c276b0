import type { D1Migration } from 'cloudflare:test';

declare global {
  namespace Cloudflare {
    interface Env {
      TEST_MIGRATIONS: D1Migration[];
      SCHEMA_MIGRATIONS: D1Migration[];
      SCHEMA_DB: D1Database;
      NODE_PASSWORD: string;
      NODE_HASH: string;
    }
  }
}
