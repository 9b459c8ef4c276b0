import { pakoSegment, type DeflateSegment } from '../../../converter/png';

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
  const workers = Array.from(
    { length: size },
    () => new Worker(new URL('./deflate-worker.ts', import.meta.url), { type: 'module', name: 'Tessera deflate' }),
  );
  const busy = new Map<Worker, number>(workers.map((w) => [w, 0]));
  const waiting = new Map<number, { resolve: (out: Uint8Array) => void; reject: (err: Error) => void; worker: Worker }>();
  let next = 0;
  for (const worker of workers) {
    worker.addEventListener('message', (event: MessageEvent<{ id: number; out?: Uint8Array; error?: string }>) => {
      const job = waiting.get(event.data.id);
      if (!job) return;
      waiting.delete(event.data.id);
      busy.set(worker, busy.get(worker)! - 1);
      if (event.data.out) job.resolve(event.data.out);
      else job.reject(new Error(`deflate failed: ${event.data.error}`));
    });
    worker.addEventListener('error', (event) => {
      event.preventDefault();
      for (const [id, job] of waiting) {
        if (job.worker !== worker) continue;
        waiting.delete(id);
        job.reject(new Error('a deflate worker stopped'));
      }
    });
  }
  const deflate: DeflateSegment = (bytes, settings, last) =>
    new Promise((resolve, reject) => {
      // The least busy worker takes it; the segment's buffer moves there (png.ts gives each its own).
      const worker = workers.reduce((a, b) => (busy.get(b)! < busy.get(a)! ? b : a));
      const id = next++;
      busy.set(worker, busy.get(worker)! + 1);
      waiting.set(id, { resolve, reject, worker });
      worker.postMessage({ id, bytes, settings, last }, [bytes.buffer]);
    });
  return { deflate, close: () => workers.forEach((w) => w.terminate()) };
}
