import { checkPages, type MontageManifest, type PageInfo } from '../../../contracts/montage';
import { pageDecoder, PAGE_WORKERS, type PageDecoder } from './dom/page-pool';
import { brickSize } from './occupancy';
import type { DecodedPage } from './page-decode';

export { PageIntegrityError, type DecodedPage } from './page-decode';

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

async function readWithProgress(response: Response, onBytes: (n: number) => void): Promise<Uint8Array<ArrayBuffer>> {
  if (!response.body) {
    const bytes = new Uint8Array(await response.arrayBuffer());
    onBytes(bytes.length);
    return bytes;
  }
  const reader = response.body.getReader();
  const parts: Uint8Array[] = [];
  let total = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    parts.push(value);
    total += value.length;
    onBytes(value.length);
  }
  const out = new Uint8Array(total);
  let offset = 0;
  for (const part of parts) {
    out.set(part, offset);
    offset += part.length;
  }
  return out;
}

/**
 * Pages in flight at once by default: one more than the page workers, so a page is on its way while
 * they decode (each in flight holds its PNG and its texels: about 50 MB for a 4096² page of a 16-bit CT).
 */
export const DECODE_CONCURRENCY = PAGE_WORKERS + 1;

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
}

/** Which montages' pages are 16-bit: a grey one's gray16, a segmentation's label16. */
const isSixteen = (kind: string) => kind === 'gray16' || kind === 'label16';

/**
 * Fetches the pages of a manifest (from `pages`), at most `concurrency` at once, and has each
 * checked against its SHA-256 and decoded into its slices' texels (page-decode.ts, in the page
 * workers), then hands it to `onPage`; the caller keeps what it needs (an upload, codes), so no
 * more than the pages in flight are held. A page refused with 403 (a signed URL that expired) is
 * asked for once more with `attempt` 1, so the caller can sign a fresh URL.
 */
export async function streamMontagePages(
  manifest: Pick<MontageManifest, 'dims' | 'pages'> & { encoding: { kind: string } },
  pages: PageSource,
  onPage: (index: number, page: DecodedPage) => void,
  options: StreamOptions = {},
): Promise<void> {
  checkPages(manifest);
  const decode = options.decode ?? pageDecoder();
  const [nx, ny] = manifest.dims;
  const sixteen = isSixteen(manifest.encoding.kind);
  const bricks = options.ranges === false ? 0 : brickSize(manifest.dims);
  const totalBytes = manifest.pages.reduce((n, p) => n + p.bytes, 0);
  let loadedBytes = 0;
  const tick = (n: number) => {
    loadedBytes += n;
    options.onProgress?.({ loadedBytes, totalBytes });
  };
  let next = 0;
  let failed = false;
  const fetchPage = async (page: PageInfo) => {
    let response = await pages(page.file, 0);
    if (response.status === 403) {
      await response.body?.cancel();
      response = await pages(page.file, 1);
    }
    if (!response.ok) throw new PageFetchError(page.file, response.status);
    return readWithProgress(response, tick);
  };
  const worker = async () => {
    while (next < manifest.pages.length && !failed) {
      const index = next++;
      const page = manifest.pages[index]!;
      const bytes = await fetchPage(page);
      const decoded = await decode({ bytes, page, nx, ny, sixteen, brickSize: bricks });
      if (!failed) onPage(index, decoded);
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
  await streamMontagePages(manifest, fromUrls(urlFor, init), (index, page) => void (pages[index] = page), { onProgress });
  return pages;
}
