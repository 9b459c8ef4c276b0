import { workerPool, type WorkerPool } from '../../ui/worker-pool';
import { decodePage, PageIntegrityError, type BandSink, type DecodedPage, type PageJob, type SliceBand } from '../page-decode';

/**
 * Decodes montage pages: in a few workers where the browser has them, else in this thread. With
 * a `sink`, the slices go to it band by band as they are decoded, and the page holds no codes.
 */
export type PageDecoder = (job: PageJob, sink?: BandSink) => Promise<DecodedPage>;

/**
 * Page workers: as many as the device has cores, at most 4 (each holds the page it decodes, its
 * PNG and its codes: about 40 MB for a 4096² page of a 16-bit CT, or 30 MB where the codes go on
 * band by band).
 */
export const PAGE_WORKERS = Math.max(1, Math.min(4, (typeof navigator === 'undefined' ? 2 : navigator.hardwareConcurrency) || 2));

/** How long the page workers wait for another page before they end. */
const IDLE_MS = 1000;

let shared: WorkerPool<PageJob, DecodedPage> | null = null;

/** The page's own error (PageIntegrityError) as it was thrown in the worker. */
const failure = (message: string, name: string) => (name === 'PageIntegrityError' ? new PageIntegrityError(message) : new Error(message));

/** The page's decoder: the shared pool of page workers, started for a load and ended a second after it. */
export function pageDecoder(): PageDecoder {
  if (typeof Worker === 'undefined') return (job, sink) => decodePage(job, true, sink);
  shared ??= workerPool<PageJob, DecodedPage>({
    size: PAGE_WORKERS,
    make: () => new Worker(new URL('./page-worker.ts', import.meta.url), { type: 'module', name: 'Tessera pages' }),
    failure,
    stopped: 'a page worker stopped',
    // Between loads the workers end, and the memory their heaps grew to while decoding goes with them.
    idleMs: IDLE_MS,
  });
  const pool = shared;
  // The page's bytes, and the buffer its codes may go into, move to the worker: the caller hands them over.
  return (job, sink) =>
    pool.run(job, job.spare ? [job.bytes.buffer, job.spare] : [job.bytes.buffer], sink && ((band) => sink(band as SliceBand)));
}
