import { readdirSync, readFileSync } from 'node:fs';

/** What a process is, for a breakdown: a Chromium child's `--type=` (renderer, gpu-process, utility…), else its command name. */
function kindOf(pid: string, comm: string): string {
  try {
    // (Chromium rewrites its children's titles: their switches are then separated by spaces, not NULs.)
    const type = /(?:^|[\0 ])--type=([a-z-]+)/.exec(readFileSync(`/proc/${pid}/cmdline`, 'utf8'));
    return type ? type[1]! : comm;
  } catch {
    return comm;
  }
}

/**
 * The resident memory (bytes) of each kind of process (kindOf) whose command name matches `name`:
 * for Chromium, its browser, renderer and GPU processes (on SwiftShader the GPU's textures live in
 * the GPU process). Linux only (/proc); empty elsewhere.
 */
export function residentByKind(name: RegExp, only?: number): Map<string, number> {
  const kinds = new Map<string, number>();
  let entries: string[];
  try {
    entries = readdirSync('/proc');
  } catch {
    return kinds;
  }
  for (const pid of entries) {
    if (!/^\d+$/.test(pid) || (only !== undefined && Number(pid) !== only)) continue;
    try {
      const comm = readFileSync(`/proc/${pid}/comm`, 'utf8').trim();
      if (!name.test(comm)) continue;
      const rss = /^VmRSS:\s+(\d+) kB/m.exec(readFileSync(`/proc/${pid}/status`, 'utf8'));
      if (!rss) continue;
      const kind = kindOf(pid, comm);
      kinds.set(kind, (kinds.get(kind) ?? 0) + Number(rss[1]) * 1024);
    } catch {
      // The process ended meanwhile.
    }
  }
  return kinds;
}

/** The resident memory of every process whose command name matches `name`, summed (residentByKind). */
export function residentBytes(name: RegExp, only?: number): number {
  return [...residentByKind(name, only).values()].reduce((a, b) => a + b, 0);
}

/**
 * Samples residentByKind every `everyMs` while `work` runs: the highest sum above what was there
 * before, and what each kind of process held above its own before at that moment.
 */
export async function peakWhile<T>(
  name: RegExp,
  work: () => Promise<T>,
  everyMs = 100,
  only?: number,
): Promise<{ result: T; peakBytes: number; peakParts: Record<string, number> }> {
  const before = residentByKind(name, only);
  const sum = (m: Map<string, number>) => [...m.values()].reduce((a, b) => a + b, 0);
  let peak = before;
  const sample = () => {
    const now = residentByKind(name, only);
    if (sum(now) > sum(peak)) peak = now;
  };
  const timer = setInterval(sample, everyMs);
  try {
    const result = await work();
    sample();
    const peakParts = Object.fromEntries([...peak].map(([kind, bytes]) => [kind, bytes - (before.get(kind) ?? 0)]));
    return { result, peakBytes: Math.max(0, sum(peak) - sum(before)), peakParts };
  } finally {
    clearInterval(timer);
  }
}
