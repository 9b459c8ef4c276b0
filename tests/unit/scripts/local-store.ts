import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll } from 'vitest';
import { applyLocalMigrations } from '../../../scripts/lib/local-setup';
import { localStore, type Store } from '../../../scripts/lib/store';

/**
 * A real local D1 and R2 (Miniflare on its own state folder) with the real migrations applied,
 * for the test file that calls this; `folder` is a scratch folder inside it.
 */
export function useLocalStore(name: string): { store: () => Store; folder: string } {
  const folder = mkdtempSync(join(tmpdir(), `tessera-${name}-`));
  let store: Store | undefined;
  beforeAll(async () => {
    await applyLocalMigrations(folder);
    store = localStore(folder);
  }, 60_000);
  afterAll(async () => {
    await store?.close();
    rmSync(folder, { recursive: true, force: true });
  });
  return { store: () => store!, folder };
}
