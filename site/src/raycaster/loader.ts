import { sha256Hex } from '../../../contracts/digest';
import { checkPages, type MontageManifest } from '../../../contracts/montage';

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

/** A montage page that did not arrive intact. */
export class PageIntegrityError extends Error {
  override name = 'PageIntegrityError';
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
 * Pages in flight at once by default: as many as the device has cores, from 2 to 4 (parallel
 * enough to keep the browser's decoders busy; each page in flight holds its PNG, its decoded
 * bitmap and its 2D texture, about 100 MB for a 4096² page of a 16-bit CT).
 */
export const DECODE_CONCURRENCY = Math.max(2, Math.min(4, (typeof navigator === 'undefined' ? 4 : navigator.hardwareConcurrency) || 4));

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
  /** Leave each bitmap open after `onPage` (the caller keeps it); by default it is closed at once. */
  keepOpen?: boolean;
}

/**
 * Fetches the pages of a manifest (from `pages`), at most `concurrency` at once, checks each
 * page's SHA-256 with Web Crypto and decodes it with createImageBitmap (off the main thread, with
 * no colour conversion and no premultiplication), then hands it to `onPage` and closes it: no more
 * than the pages in flight are held. A page refused with 403 (a signed URL that expired) is asked
 * for once more with `attempt` 1, so the caller can sign a fresh URL.
 */
export async function streamMontagePages(
  manifest: Pick<MontageManifest, 'dims' | 'pages'>,
  pages: PageSource,
  onPage: (index: number, bitmap: ImageBitmap) => void,
  options: StreamOptions = {},
): Promise<void> {
  checkPages(manifest);
  const totalBytes = manifest.pages.reduce((n, p) => n + p.bytes, 0);
  let loadedBytes = 0;
  const tick = (n: number) => {
    loadedBytes += n;
    options.onProgress?.({ loadedBytes, totalBytes });
  };
  let next = 0;
  let failed = false;
  const worker = async () => {
    while (next < manifest.pages.length && !failed) {
      const index = next++;
      const page = manifest.pages[index]!;
      let response = await pages(page.file, 0);
      if (response.status === 403) {
        await response.body?.cancel();
        response = await pages(page.file, 1);
      }
      if (!response.ok) throw new PageFetchError(page.file, response.status);
      const bytes = await readWithProgress(response, tick);
      const digest = await sha256Hex(bytes);
      if (digest !== page.sha256) throw new PageIntegrityError(`page ${page.file} is damaged (its checksum does not match the manifest)`);
      const bitmap = await createImageBitmap(new Blob([bytes], { type: 'image/png' }), {
        colorSpaceConversion: 'none',
        premultiplyAlpha: 'none',
      });
      try {
        if (!failed) onPage(index, bitmap);
      } finally {
        if (!options.keepOpen) bitmap.close();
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

/** Every page of a manifest decoded (streamMontagePages, kept open), ready for Renderer.setMontage. */
export async function loadMontagePages(
  manifest: MontageManifest,
  urlFor: (file: string, attempt: number) => string | Promise<string>,
  onProgress: (p: LoadProgress) => void = () => undefined,
  init: RequestInit = {},
): Promise<ImageBitmap[]> {
  const pages: ImageBitmap[] = [];
  await streamMontagePages(manifest, fromUrls(urlFor, init), (index, bitmap) => void (pages[index] = bitmap), {
    onProgress,
    keepOpen: true,
  });
  return pages;
}
