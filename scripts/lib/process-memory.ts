import { readdirSync, readFileSync } from 'node:fs';

/**
 * The resident memory (bytes) of every process whose command name matches `name`, summed: for
 * Chromium, its browser, renderer and GPU processes together (on SwiftShader the GPU's textures
 * live in the GPU process). Linux only (/proc); 0 elsewhere.
 */
export function residentBytes(name: RegExp, only?: number): number {
  let total = 0;
  let entries: string[];
  try {
    entries = readdirSync('/proc');
  } catch {
    return 0;
  }
  for (const pid of entries) {
    if (!/^\d+$/.test(pid) || (only !== undefined && Number(pid) !== only)) continue;
    try {
      if (!name.test(readFileSync(`/proc/${pid}/comm`, 'utf8').trim())) continue;
      const rss = /^VmRSS:\s+(\d+) kB/m.exec(readFileSync(`/proc/${pid}/status`, 'utf8'));
      if (rss) total += Number(rss[1]) * 1024;
    } catch {
      // The process ended meanwhile.
    }
  }
  return total;
}

/** Samples `residentBytes` every `everyMs` while `work` runs; the highest sum above what was there before. */
export async function peakWhile<T>(
  name: RegExp,
  work: () => Promise<T>,
  everyMs = 100,
  only?: number,
): Promise<{ result: T; peakBytes: number }> {
  const before = residentBytes(name, only);
  let peak = before;
  const timer = setInterval(() => (peak = Math.max(peak, residentBytes(name, only))), everyMs);
  try {
    const result = await work();
    peak = Math.max(peak, residentBytes(name, only));
    return { result, peakBytes: Math.max(0, peak - before) };
  } finally {
    clearInterval(timer);
  }
}
