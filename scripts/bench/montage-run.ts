// One conversion in a fresh process, so its peak memory is its own: prints one JSON line.
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { convert } from '../make-montage/convert';

const [input, bits, modality] = process.argv.slice(2);
const out = join(mkdtempSync(join(tmpdir(), 'tessera-bench-')), 'montage');
global.gc?.();
const baseline = process.memoryUsage().rss;
const started = performance.now();
const { manifest } = await convert(input!, out, { ...(bits === '8' ? { bits: 8 as const } : {}), ...(modality ? { modality } : {}) });
const ms = performance.now() - started;
const peakRss = process.resourceUsage().maxRSS * 1024;
rmSync(join(out, '..'), { recursive: true, force: true });
console.log(JSON.stringify({ ms, bytes: manifest.pages.reduce((n, p) => n + p.bytes, 0), encoding: manifest.encoding.kind, dims: manifest.dims, peakDelta: Math.max(0, peakRss - baseline) }));
