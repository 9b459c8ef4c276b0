import { randomBytes } from 'node:crypto';
import { mkdtempSync, copyFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { cloudflareTest, readD1Migrations } from '@cloudflare/vitest-pool-workers';
import { hashPassword } from './worker/src/auth/password';
import { defineConfig } from 'vitest/config';

// Worker tests run inside workerd against real (local) D1 and R2; storage is isolated per file.
export default defineConfig(async () => {
  const migrations = await readD1Migrations('./migrations');
  // schema.sql read by the same splitter as a one-file migration set, so a test can compare the two.
  const schemaDir = mkdtempSync(join(tmpdir(), 'tessera-schema-'));
  copyFileSync('./schema.sql', join(schemaDir, '0001_schema.sql'));
  const schema = await readD1Migrations(schemaDir);
  const secret = () => randomBytes(32).toString('base64url');
  const pepper = secret();
  // A hash made here in Node, as the admin CLI makes them, for a worker test to verify in workerd.
  const nodePassword = `node-made ${secret()}`;
  const nodeHash = await hashPassword(nodePassword, pepper);
  return {
    plugins: [
      cloudflareTest({
        main: './worker/src/index.ts',
        wrangler: { configPath: './wrangler.toml' },
        miniflare: {
          d1Databases: { DB: 'tessera-test', SCHEMA_DB: 'tessera-schema' },
          bindings: {
            TEST_MIGRATIONS: migrations,
            SCHEMA_MIGRATIONS: schema,
            PASSWORD_PEPPER: pepper,
            NODE_PASSWORD: nodePassword,
            NODE_HASH: nodeHash,
            MONTAGE_URL_KEY: secret(),
            TOTP_KEY: secret(),
            DEVICE_KEY: secret(),
            // A PACS behind its reverse proxy and one on the loopback: what the admin page's CSP must list.
            PACS_ORIGINS: 'https://pacs.example.org, http://127.0.0.1:8042',
          },
        },
      }),
    ],
    test: {
      include: ['tests/worker/**/*.test.ts'],
      setupFiles: ['./tests/worker/apply-migrations.ts'],
    },
  };
});
