import { pakoSegment, type DeflateSegment } from '../../../converter/png';
import { workerPool } from '../ui/worker-pool';
import type { DeflateJob } from './deflate-worker';

/**
 * A page's segments deflated in parallel by a few workers (deflate-worker.ts), each taking the
 * next segment as it frees up; where workers cannot start workers (an older browser), in this
 * thread. The bytes are the same either way: each segment deflates on its own (png.ts).
 */
export function deflatePool(size = Math.max(1, Math.min(4, navigator.hardwareConcurrency || 2))): {
  deflate: DeflateSegment;
  close(): void;
} {
  if (typeof Worker === 'undefined') return { deflate: pakoSegment, close: () => undefined };
  const pool = workerPool<DeflateJob, Uint8Array>({
    size,
    make: () => new Worker(new URL('./deflate-worker.ts', import.meta.url), { type: 'module', name: 'Tessera deflate' }),
    failure: (message) => new Error(`deflate failed: ${message}`),
    stopped: 'a deflate worker stopped',
  });
  // The segment's buffer moves to the worker (png.ts gives each its own).
  const deflate: DeflateSegment = (bytes, settings, last) => pool.run({ bytes, settings, last }, [bytes.buffer]);
  return { deflate, close: pool.close };
}
