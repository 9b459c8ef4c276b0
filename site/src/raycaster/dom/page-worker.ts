/// <reference lib="webworker" />
/**
 * One of the viewer's page workers: a montage page checked and decoded (page-decode.ts) off the
 * main thread. A job whose caller takes parts (`JobParts.taken`) gets its slices posted band by band as
 * they are decoded, through at most BAND_BUFFERS buffers that the viewer gives back once it has
 * uploaded them, so a page's codes never wait in a page-sized buffer.
 */
import { serveJobs, type JobParts } from '../../ui/worker-pool';
import { decodePage, type BandSink, type DecodedPage, type PageJob, type SliceBand } from '../page-decode';

/**
 * Bands of this worker on their way to the viewer (or back) at most: one the GPU is taking, one
 * waiting its turn, one just decoded. With two, the worker waited for the viewer: measured on the
 * 512×512×1024 CT (bench:render, 4 runs each, the GPU applying one piece at a time), the first
 * frame took 3.12–3.71 s against 2.91–3.11 s with three, at the same peak (1.39–1.42 times the
 * textures).
 */
const BAND_BUFFERS = 3;

/** This worker's band buffers: those back from the viewer, and how many there are in all. */
const free: ArrayBuffer[] = [];
let made = 0;

/** A buffer of at least `bytes` for a band: one given back, a new one while there are fewer than BAND_BUFFERS, else the next one back. */
async function bandBuffer(bytes: number, parts: JobParts): Promise<ArrayBuffer> {
  for (;;) {
    const buffer = free.pop();
    if (buffer && buffer.byteLength >= bytes) return buffer;
    // (One too small for this volume's bands is let go.)
    if (buffer) made--;
    if (made < BAND_BUFFERS) {
      made++;
      return new ArrayBuffer(bytes);
    }
    free.push(await parts.returned());
  }
}

/** Each band copied into a band buffer and posted to the viewer (the decoder's view is its own memory). */
function bandsTo(parts: JobParts): BandSink {
  return async (band) => {
    const buffer = await bandBuffer(band.codes.byteLength, parts);
    const codes =
      band.codes instanceof Uint16Array ? new Uint16Array(buffer, 0, band.codes.length) : new Uint8Array(buffer, 0, band.codes.length);
    codes.set(band.codes);
    parts.send({ firstSlice: band.firstSlice, sliceCount: band.sliceCount, codes } satisfies SliceBand, [buffer]);
  };
}

serveJobs<PageJob, DecodedPage>(async (job, parts) => {
  const out = await decodePage(job, true, parts.taken ? bandsTo(parts) : undefined);
  // (The ranges are views of the codes' buffer.)
  return { out, transfer: [out.codes.buffer, out.bytes.buffer] };
});
