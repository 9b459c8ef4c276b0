import { existsSync, readdirSync, readFileSync, statSync } from 'node:fs';
import { dirname, join, relative, resolve } from 'node:path';
import { describe, expect, it } from 'vitest';

const ROOT = resolve(import.meta.dirname, '../../..');
const NODE_BUILTINS = ['fs', 'path', 'zlib', 'crypto', 'os', 'module', 'child_process', 'url', 'util', 'worker_threads'];

function sources(dir: string): string[] {
  return readdirSync(join(ROOT, dir)).flatMap((name) => {
    const path = join(dir, name);
    if (statSync(join(ROOT, path)).isDirectory()) return sources(path);
    return /\.(ts|astro|mjs)$/.test(name) && !name.endsWith('.d.ts') ? [path] : [];
  });
}

/** Every module a file imports, as a path from the repository root (packages as their bare names). */
function imports(file: string): string[] {
  const text = readFileSync(join(ROOT, file), 'utf8');
  return [...text.matchAll(/(?:from|import)\s*\(?\s*['"]([^'"]+)['"]/g)].map(([, spec]) =>
    spec!.startsWith('.') ? relative(ROOT, resolve(ROOT, dirname(file), spec!)) : spec!,
  );
}

/** The modules a file needs at run time: its imports and re-exports that are not `type` only. */
function runtimeImports(file: string): string[] {
  const text = readFileSync(join(ROOT, file), 'utf8');
  const found = [...text.matchAll(/^(?:import|export)\s+(type\s+)?(?:[^;'"]*?\sfrom\s*)?['"]([^'"]+)['"]/gms)]
    .filter(([, type]) => !type)
    .map(([, , spec]) => spec!);
  return found.map((spec) => (spec.startsWith('.') ? relative(ROOT, resolve(ROOT, dirname(file), spec)) : spec));
}

/** Everything the site's pages load at run time, following relative imports from site/src. */
function siteRuntimeModules(): Set<string> {
  const seen = new Set<string>();
  const queue = sources('site/src');
  while (queue.length) {
    const file = queue.pop()!;
    if (seen.has(file)) continue;
    seen.add(file);
    if (!/\.(ts|astro)$/.test(file)) continue;
    for (const m of runtimeImports(file)) {
      if (m.includes('/') && !m.startsWith('@')) {
        const path = [m, `${m}.ts`].find((p) => existsSync(join(ROOT, p)) && statSync(join(ROOT, p)).isFile());
        if (path) queue.push(path);
      } else seen.add(m);
    }
  }
  return seen;
}

describe('module boundaries', () => {
  it('contracts/ imports nothing of the site, the Worker or the scripts: only itself and zod', () => {
    const outside = sources('contracts').flatMap((f) =>
      imports(f)
        .filter((m) => !m.startsWith('contracts/') && m !== 'zod')
        .map((m) => `${f} -> ${m}`),
    );
    expect(outside).toEqual([]);
  });

  it('the Worker and the site meet only through contracts/', () => {
    const crossing = [
      ...sources('worker/src').flatMap((f) =>
        imports(f)
          .filter((m) => m.startsWith('site/'))
          .map((m) => `${f} -> ${m}`),
      ),
      ...sources('site').flatMap((f) =>
        imports(f)
          .filter((m) => m.startsWith('worker/'))
          .map((m) => `${f} -> ${m}`),
      ),
    ];
    expect(crossing).toEqual([]);
  });

  it('SQL lives in worker/src/db/ only', () => {
    const outside = sources('worker/src').filter(
      (f) => !f.startsWith('worker/src/db/') && /\.prepare\(/.test(readFileSync(join(ROOT, f), 'utf8')),
    );
    expect(outside).toEqual([]);
  });

  it('worker/src/db/ imports no Worker module outside db/ (shared types come from contracts/)', () => {
    const outside = sources('worker/src/db').flatMap((f) =>
      imports(f)
        .filter((m) => m.startsWith('worker/') && !m.startsWith('worker/src/db/'))
        .map((m) => `${f} -> ${m}`),
    );
    expect(outside).toEqual([]);
  });

  it('converter/ is the platform-free core: it imports only itself, contracts/ (types, tile arithmetic and digests; not the zod schema) and its libraries, and no node: module, Buffer or process', () => {
    const files = sources('converter');
    expect(files).toContain('converter/core.ts');
    const offending = files.flatMap((f) => {
      const text = readFileSync(join(ROOT, f), 'utf8');
      const modules = imports(f).filter(
        (m) =>
          m.startsWith('node:') ||
          NODE_BUILTINS.includes(m) ||
          (m.includes('/') && !m.startsWith('@') && !m.startsWith('converter/') && !m.startsWith('contracts/')) ||
          m === 'contracts/montage-schema' ||
          m === 'contracts/segmentation-schema' ||
          m.startsWith('contracts/api/') ||
          m === 'zod',
      );
      const globals = /\bBuffer\.|\bprocess\.|\brequire\(/.test(text.replace(/\/\*[\s\S]*?\*\/|\/\/.*$/gm, ''))
        ? ['Buffer, process or require']
        : [];
      return [...modules, ...globals].map((m) => `${f} -> ${m}`);
    });
    expect(offending).toEqual([]);
  });

  it('scripts/make-montage/ is the CLI over the core: its arguments, convert.ts and the Node platform, nothing of the core itself', () => {
    const files = sources('scripts/make-montage').filter((f) => !f.startsWith('scripts/make-montage/node/'));
    expect(files.sort()).toEqual(['scripts/make-montage/cli-args.ts', 'scripts/make-montage/cli.ts', 'scripts/make-montage/convert.ts']);
  });

  it('nothing under site/ imports the top-level scripts/ (the site reaches the converter through converter/)', () => {
    const reaching = sources('site').flatMap((f) =>
      imports(f)
        .filter((m) => m.startsWith('scripts/'))
        .map((m) => `${f} -> ${m}`),
    );
    expect(reaching).toEqual([]);
    expect(sources('site').some((f) => imports(f).some((m) => m.startsWith('converter/')))).toBe(true);
  });

  it('the renderer’s pure modules import nothing of gl/ or dom/: renderer.ts alone executes their plans', () => {
    const pure = sources('site/src/raycaster').filter(
      (f) => !f.includes('/gl/') && !f.includes('/dom/') && f !== 'site/src/raycaster/renderer.ts',
    );
    expect(pure).toContain('site/src/raycaster/frame-plan.ts');
    const reaching = pure.flatMap((f) =>
      imports(f)
        .filter((m) => m.startsWith('site/src/raycaster/gl/') || m.startsWith('site/src/raycaster/dom/'))
        .map((m) => `${f} -> ${m}`),
    );
    expect(reaching).toEqual([]);
  });

  it('the site carries no schema library: it reads the API and manifest types from contracts/ as types only', () => {
    const modules = siteRuntimeModules();
    expect(modules.has('site/src/scripts/viewer.ts')).toBe(true);
    expect(modules.has('contracts/view-state.ts')).toBe(true);
    const schemas = ['contracts/montage-schema.ts', 'contracts/segmentation-schema.ts'];
    expect([...modules].filter((m) => m === 'zod' || m.startsWith('contracts/api/') || schemas.includes(m))).toEqual([]);
  });
});
