import { checkPages, type MontageManifest, type PageInfo } from '../../../../contracts/montage';
import { pageDecoder, PAGE_WORKERS, type PageDecoder } from './page-pool';
import { brickSize } from '../occupancy';
import { pageLayout, type DecodedPage, type SliceBand } from '../page-decode';

export { PageIntegrityError, type DecodedPage } from '../page-decode';

export interface LoadProgress {
  loadedBytes: number;
  totalBytes: number;
}

/** A montage page the server would not give (status says why: 403 for a refused or expired URL). */
export class PageFetchError extends Error {
  override name = 'PageFetchError';
  constructor(
    readonly file: string,
    readonly status: number,
  ) {
    super(`page ${file} could not be fetched (HTTP ${status})`);
  }
}

/** A reader that reads into the caller's buffer, where `body` is a byte stream (fetch's is, in Chromium and Firefox); else null. */
function byobReader(body: ReadableStream<Uint8Array>): ReadableStreamBYOBReader | null {
  try {
    return body.getReader({ mode: 'byob' });
  } catch {
    return null;
  }
}

/**
 * A response's bytes, counted as they arrive, read into `spare` where it is large enough (a buffer
 * an earlier page used, so pages in a row reuse the same memory) and into a larger one otherwise.
 * A byte stream is read straight into that buffer, with no chunk of its own each read: those
 * chunks were a page's worth of garbage a page on this thread. Measured on the 512×512×1024 CT in
 * Chromium (interleaved runs), the load's peak fell from 1.80–1.98 to 1.67–1.76 times its textures.
 */
async function readWithProgress(
  response: Response,
  onBytes: (n: number) => void,
  spare: ArrayBuffer | null,
): Promise<Uint8Array<ArrayBuffer>> {
  if (!response.body) {
    const bytes = new Uint8Array(await response.arrayBuffer());
    onBytes(bytes.length);
    return bytes;
  }
  let out = new Uint8Array(spare ?? new ArrayBuffer(1 << 16));
  let total = 0;
  const room = (need: number) => {
    if (need <= out.length) return;
    const larger = new Uint8Array(Math.max(2 * out.length, need));
    larger.set(out.subarray(0, total));
    out = larger;
  };
  const byob = byobReader(response.body);
  if (byob) {
    for (;;) {
      room(total + 1);
      const { done, value } = await byob.read(new Uint8Array(out.buffer, total, out.length - total));
      // The buffer comes back with the bytes read into it (a read moves it to the stream and back).
      if (value) out = new Uint8Array(value.buffer as ArrayBuffer);
      if (done) break;
      total += value!.length;
      onBytes(value!.length);
    }
    return out.subarray(0, total);
  }
  const reader = response.body.getReader();
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    room(total + value.length);
    out.set(value, total);
    total += value.length;
    onBytes(value.length);
  }
  return out.subarray(0, total);
}

/**
 * Pages in flight at once by default: one more than the page workers, so a page is on its way while
 * they decode. Each in flight holds its PNG (up to 14 MB for a 4096² page of a 16-bit CT); only
 * those decoding hold codes too (32 MB, or with `onBand` three bands of 4 MB), so no more pages
 * decode at once than there are workers.
 */
export const DECODE_CONCURRENCY = PAGE_WORKERS + 1;

/**
 * At most `n` holders at once: `take` resolves when one may go on, `give` lets the next waiting one
 * go on (in the order they asked).
 */
function slots(n: number): { take(): Promise<void>; give(): void } {
  let free = n;
  const waiting: Array<() => void> = [];
  return {
    take: () => (free > 0 ? (free--, Promise.resolve()) : new Promise<void>((go) => waiting.push(go))),
    give: () => {
      const next = waiting.shift();
      if (next) next();
      else free++;
    },
  };
}

/**
 * Where a montage's pages come from: a page's answer by its file name (`attempt` 1 after a 403,
 * so a signed URL can be signed afresh). A served study fetches them (fromUrls); a study opened
 * from the local disk answers from the converter's output in memory, with no request at all.
 */
export type PageSource = (file: string, attempt: number) => Promise<Response>;

/** Pages fetched from URLs (`urlFor` may sign a fresh one on the second attempt). */
export function fromUrls(urlFor: (file: string, attempt: number) => string | Promise<string>, init: RequestInit = {}): PageSource {
  return async (file, attempt) => fetch(await urlFor(file, attempt), init);
}

/** Pages held in memory (a local study's converted files), answered without a request. */
export function fromMemory(files: ReadonlyMap<string, Blob>): PageSource {
  return async (file) => {
    const blob = files.get(file);
    return blob ? new Response(blob) : new Response(null, { status: 404 });
  };
}

export interface StreamOptions {
  onProgress?: (p: LoadProgress) => void;
  concurrency?: number;
  /** Each page's slices bring their brick ranges (occupancy.ts, at the volume's brick size); false for a segmentation's pages. */
  ranges?: boolean;
  /** Where pages are decoded (the shared page workers by default). */
  decode?: PageDecoder;
  /** Pages decoding (and holding their codes) at once, at most: the page workers by default. */
  decoding?: number;
  /**
   * Takes each page's slices band by band as they are decoded (a view, valid until the promise
   * settles; the page's decoding waits for it), before `onPage` gets the page without codes: the
   * codes are then never held a page at a time. `index` is the page's.
   */
  onBand?: (index: number, band: SliceBand) => Promise<void>;
  /**
   * The caller keeps each page's codes after `onPage` (loadMontagePages); by default their memory
   * is reused for a later page as soon as `onPage` returns (or the promise it returns settles), so
   * `onPage` copies what it needs.
   */
  keep?: boolean;
}

/**
 * Fetches the pages of a manifest (from `pages`), at most `concurrency` at once, and has each
 * checked against its SHA-256 and decoded into its slices' codes (page-decode.ts, in the page
 * workers), then hands it to `onPage`; the caller keeps what it needs (an upload, codes), so no
 * more than the pages in flight are held. A page refused with 403 (a signed URL that expired) is
 * asked for once more with `attempt` 1, so the caller can sign a fresh URL.
 */
export async function streamMontagePages(
  manifest: Pick<MontageManifest, 'dims' | 'pages'> & { encoding: { kind: string; channels?: string } },
  pages: PageSource,
  onPage: (index: number, page: DecodedPage) => void | Promise<void>,
  options: StreamOptions = {},
): Promise<void> {
  checkPages(manifest);
  const decode = options.decode ?? pageDecoder();
  const [nx, ny, nz] = manifest.dims;
  const layout = pageLayout(manifest.encoding);
  const bricks = options.ranges === false ? 0 : brickSize(manifest.dims);
  const totalBytes = manifest.pages.reduce((n, p) => n + p.bytes, 0);
  const largest = manifest.pages.reduce((n, p) => Math.max(n, p.bytes), 0);
  let loadedBytes = 0;
  const tick = (n: number) => {
    loadedBytes += n;
    options.onProgress?.({ loadedBytes, totalBytes });
  };
  let next = 0;
  let failed = false;
  // Buffers a page is done with (its PNG's, and its codes' unless kept), for the next pages: the
  // pages in flight reuse the same memory instead of leaving a page's worth of garbage each.
  const spareBytes: ArrayBuffer[] = [];
  const spareCodes: ArrayBuffer[] = [];
  const fetchPage = async (page: PageInfo) => {
    let response = await pages(page.file, 0);
    if (response.status === 403) {
      await response.body?.cancel();
      response = await pages(page.file, 1);
    }
    if (!response.ok) throw new PageFetchError(page.file, response.status);
    // Each buffer holds the largest page and one byte more (a byte stream's end is read into it), so any page fits any.
    return readWithProgress(response, tick, spareBytes.pop() ?? new ArrayBuffer(largest + 1));
  };
  // A page fetched while the workers are busy waits its turn with its PNG alone; its codes' buffer
  // is taken when it decodes, and given back once `onPage` is done with it.
  const decoding = slots(options.decoding ?? PAGE_WORKERS);
  const worker = async () => {
    while (next < manifest.pages.length && !failed) {
      const index = next++;
      const page = manifest.pages[index]!;
      const bytes = await fetchPage(page);
      await decoding.take();
      try {
        const spare = spareCodes.pop();
        const { onBand } = options;
        const job = { bytes, page, nx, ny, nz, layout, brickSize: bricks, ...(spare ? { spare } : {}) };
        const decoded = await decode(job, onBand && ((band) => onBand(index, band)));
        if (!failed) await onPage(index, decoded);
        spareBytes.push(decoded.bytes.buffer as ArrayBuffer);
        if (!options.keep) spareCodes.push(decoded.codes.buffer as ArrayBuffer);
      } finally {
        decoding.give();
      }
    }
  };
  const workers = Array.from({ length: Math.max(1, Math.min(options.concurrency ?? DECODE_CONCURRENCY, manifest.pages.length)) }, () =>
    worker().catch((err: unknown) => {
      failed = true;
      throw err;
    }),
  );
  await Promise.all(workers);
}

/** Every page of a manifest decoded (streamMontagePages), ready for Renderer.setMontage. */
export async function loadMontagePages(
  manifest: MontageManifest,
  urlFor: (file: string, attempt: number) => string | Promise<string>,
  onProgress: (p: LoadProgress) => void = () => undefined,
  init: RequestInit = {},
): Promise<DecodedPage[]> {
  const pages: DecodedPage[] = [];
  await streamMontagePages(manifest, fromUrls(urlFor, init), (index, page) => void (pages[index] = page), { onProgress, keep: true });
  return pages;
}
