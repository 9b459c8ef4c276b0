import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

/** The repository root, whatever the current directory. */
export const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..', '..');

/** Resolves a path relative to the repository root. */
export function fromRoot(...parts: string[]): string {
  return join(ROOT, ...parts);
}

/** An executable installed in node_modules/.bin. */
export function bin(name: string): string {
  return fromRoot('node_modules', '.bin', name);
}
