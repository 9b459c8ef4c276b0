import { describe, expect, it } from 'vitest';
import { planPages, type PageInfo, type Vec3 } from '../../../../contracts/montage';
import { pakoSegment } from '../../../../converter/png';
import { writePages, type MontageFile } from '../../../../converter/pages';
import { PageIntegrityError, streamMontagePages, type PageSource } from '../../../../site/src/raycaster/dom/loader';
import { decodePage, type PageJob } from '../../../../site/src/raycaster/page-decode';

const dims: Vec3 = [29, 17, 15];
/** 16-bit codes, mostly noise (so pages differ in size), as the converter's pages. */
async function montage() {
  const values = new Uint16Array(dims[0] * dims[1] * dims[2]);
  let seed = 3;
  for (let i = 0; i < values.length; i++) values[i] = (seed = (seed * 1103515245 + 12345) & 0x7fffffff) % (i % 5 === 0 ? 4 : 60000);
  const files: MontageFile[] = [];
  const pages = await writePages(
    { deflate: pakoSegment, write: (f) => void files.push(f) },
    { codes: values, sixteen: true },
    dims,
    planPages(dims, 1024, 2 * dims[0] * 2 * dims[1]),
    'page',
  );
  const manifest = { dims, pages, encoding: { kind: 'gray16' } };
  return { values, manifest, bytes: new Map(files.map((f) => [f.name, f.bytes])) };
}

/** A body in chunks of `chunk` bytes: a byte stream (as fetch's is) or a plain one. */
function body(bytes: Uint8Array, chunk: number, kind: 'bytes' | 'plain'): ReadableStream<Uint8Array> {
  let at = 0;
  const next = () => bytes.slice(at, (at += chunk));
  return kind === 'bytes'
    ? new ReadableStream({
        type: 'bytes',
        pull(c) {
          const request = c.byobRequest;
          if (at >= bytes.length) {
            c.close();
            request?.respond(0);
            return;
          }
          if (request) {
            const view = request.view as Uint8Array;
            const part = bytes.subarray(at, at + Math.min(chunk, view.byteLength));
            view.set(part);
            at += part.length;
            request.respond(part.length);
          } else c.enqueue(next());
        },
      })
    : new ReadableStream({
        pull(c) {
          if (at >= bytes.length) c.close();
          else c.enqueue(next());
        },
      });
}

describe('montage pages streamed into their slices', () => {
  for (const kind of ['bytes', 'plain'] as const)
    it(`gives every page's codes and counts every byte, from ${kind === 'bytes' ? 'a byte stream' : 'a plain stream'}, whatever size the manifest says`, async () => {
      const { values, manifest, bytes } = await montage();
      expect(manifest.pages.length).toBeGreaterThanOrEqual(4);
      const total = manifest.pages.reduce((n, p) => n + p.bytes, 0);
      // Each page's size as the manifest gives it: exact, too small (the buffer grows), too large.
      const stated = manifest.pages.map((p, i): PageInfo => ({ ...p, bytes: [p.bytes, 7, p.bytes * 3][i % 3]! }));
      const source: PageSource = async (file) => new Response(body(bytes.get(file)!, 1000, kind));
      const back = new Uint16Array(values.length);
      const seen: number[] = [];
      let counted = 0;
      await streamMontagePages(
        { ...manifest, pages: stated },
        source,
        (index, page) => {
          seen.push(index);
          back.set(page.codes, page.firstSlice * dims[0] * dims[1]);
        },
        { concurrency: 2, onProgress: (p) => (counted = p.loadedBytes) },
      );
      expect(seen.sort((a, b) => a - b)).toEqual(manifest.pages.map((_, i) => i));
      expect(back).toEqual(values);
      expect(counted).toBe(total);
    });

  it('fetches a page ahead of the decoders, decodes no more pages at once than it is told, and reuses their buffers', async () => {
    const { values, manifest, bytes } = await montage();
    const events: string[] = [];
    let decoding = 0;
    let most = 0;
    const source: PageSource = async (file) => {
      events.push(`fetch ${file}`);
      return new Response(body(bytes.get(file)!, 4096, 'bytes'));
    };
    const decode = async (job: PageJob) => {
      most = Math.max(most, ++decoding);
      events.push(`decode ${job.page.file}`);
      try {
        return await decodePage(job);
      } finally {
        decoding--;
        events.push(`decoded ${job.page.file}`);
      }
    };
    const back = new Uint16Array(values.length);
    const buffers = new Set<ArrayBufferLike>();
    await streamMontagePages(
      manifest,
      source,
      async (_, page) => {
        buffers.add(page.codes.buffer);
        back.set(page.codes, page.firstSlice * dims[0] * dims[1]);
        // An upload that takes its time (as one in pieces does): the page's decoding slot is held meanwhile.
        await new Promise((go) => setTimeout(go, 5));
      },
      { concurrency: 3, decoding: 2, decode },
    );
    expect(back).toEqual(values);
    expect(most).toBe(2);
    // The third page was fetched while the first two decoded: fetching runs ahead of the decoders.
    expect(events.indexOf(`fetch ${manifest.pages[2]!.file}`)).toBeLessThan(events.findIndex((e) => e.startsWith('decoded ')));
    // Two codes buffers, each taken again by a later page (the last page, smaller, may have its own).
    expect(buffers.size).toBeLessThanOrEqual(3);
    expect(buffers.size).toBeLessThan(manifest.pages.length);
  });

  it('refuses a page whose bytes are not the ones the manifest names, and asks for a refused page once more', async () => {
    const { manifest, bytes } = await montage();
    const asked: string[] = [];
    const source: PageSource = async (file, attempt) => {
      asked.push(`${file}:${attempt}`);
      if (attempt === 0 && file === manifest.pages[0]!.file) return new Response(null, { status: 403 });
      const b = bytes.get(file)!.slice();
      if (file === manifest.pages[1]!.file) b[b.length - 20]! ^= 1;
      return new Response(body(b, 4096, 'bytes'));
    };
    await expect(streamMontagePages(manifest, source, () => undefined, { concurrency: 1 })).rejects.toThrow(PageIntegrityError);
    expect(asked.slice(0, 3)).toEqual([`${manifest.pages[0]!.file}:0`, `${manifest.pages[0]!.file}:1`, `${manifest.pages[1]!.file}:0`]);
  });
});
