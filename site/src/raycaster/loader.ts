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

const hex = (buffer: ArrayBuffer) => Array.from(new Uint8Array(buffer), (b) => b.toString(16).padStart(2, '0')).join('');

/**
 * Fetches every page of a manifest (URLs from `urlFor`), reporting byte progress, checks each
 * page's SHA-256 with Web Crypto, and decodes it natively with no colour conversion and no
 * premultiplication, ready for Renderer.setMontage. A page refused with 403 (a signed URL that
 * expired) is asked for once more with `attempt` 1, so the caller can sign a fresh URL.
 */
export async function loadMontagePages(manifest: MontageManifest, urlFor: (file: string, attempt: number) => string | Promise<string>, onProgress: (p: LoadProgress) => void = () => undefined, init: RequestInit = {}): Promise<ImageBitmap[]> {
  checkPages(manifest);
  const totalBytes = manifest.pages.reduce((n, p) => n + p.bytes, 0);
  let loadedBytes = 0;
  const tick = (n: number) => {
    loadedBytes += n;
    onProgress({ loadedBytes, totalBytes });
  };
  return Promise.all(
    manifest.pages.map(async (page) => {
      let response = await fetch(await urlFor(page.file, 0), init);
      if (response.status === 403) {
        await response.body?.cancel();
        response = await fetch(await urlFor(page.file, 1), init);
      }
      if (!response.ok) throw new PageFetchError(page.file, response.status);
      const bytes = await readWithProgress(response, tick);
      const digest = hex(await crypto.subtle.digest('SHA-256', bytes));
      if (digest !== page.sha256) throw new PageIntegrityError(`page ${page.file} is damaged (its checksum does not match the manifest)`);
      return createImageBitmap(new Blob([bytes], { type: 'image/png' }), { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
    }),
  );
}
