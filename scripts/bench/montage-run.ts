// One conversion in a fresh process, so its peak memory is its own: prints one JSON line.
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { writeFileSync } from 'node:fs';
import { ctPhantom } from '../datasets/phantom';
import { convert } from '../make-montage/convert';

const [input, bits, modality] = process.argv.slice(2);
const scratch = mkdtempSync(join(tmpdir(), 'tessera-bench-'));
const out = join(scratch, 'montage');
// Warm the runtime first (compiled code, grown heap spaces) on a tiny volume, so the peak below
// is what this conversion needs rather than the one-time cost of starting V8's optimiser.
const warm = join(scratch, 'warm.nrrd');
writeFileSync(warm, ctPhantom([24, 24, 16]));
await convert(warm, join(scratch, 'warm'), { ...(bits === '8' ? { bits: 8 as const } : {}) });
const baseline = Math.max(process.memoryUsage().rss, process.resourceUsage().maxRSS * 1024);
const started = performance.now();
const { manifest } = await convert(input!, out, { ...(bits === '8' ? { bits: 8 as const } : {}), ...(modality ? { modality } : {}) });
const ms = performance.now() - started;
const peakRss = process.resourceUsage().maxRSS * 1024;
rmSync(scratch, { recursive: true, force: true });
console.log(
  JSON.stringify({
    ms,
    bytes: manifest.pages.reduce((n, p) => n + p.bytes, 0),
    encoding: manifest.encoding.kind,
    dims: manifest.dims,
    peakDelta: Math.max(0, peakRss - baseline),
  }),
);
