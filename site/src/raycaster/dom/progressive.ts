import { coarseManifest, type MontageManifest } from '../../../../contracts/montage';
import type { GpuLimits } from '../limits';
import { streamMontagePages, type LoadProgress, type PageSource } from './loader';
import type { Renderer } from '../renderer';
import type { UploadTimings } from '../gl/montage-upload';
import type { DecodedPage, SliceBand } from '../page-decode';

/** Where a progressive load stands: which level is arriving, and the bytes of both levels together. */
export interface LevelProgress extends LoadProgress {
  level: 'coarse' | 'full';
}

/** Where a level's load went, in milliseconds: the wall time of its stream (fetch, decode and upload overlapping), and its parts. */
export interface LevelTimings extends UploadTimings {
  streamMs: number;
  /** Making the volume current at the end (finish): nothing is left to do over the whole volume. */
  finishMs: number;
}

export interface ProgressiveEvents {
  onProgress?: (p: LevelProgress) => void;
  /** A level is now the renderer's volume (the coarse one first, when the manifest has one). */
  onLevel?: (level: 'coarse' | 'full') => void;
}

/**
 * Loads a montage coarse level first (when its manifest has one), then the full resolution, each
 * streamed page by page into the renderer's textures; the coarse volume stays shown, and can be
 * turned and read, while the full one arrives. Both fill the same box (coarseGeometry), so the
 * picture keeps its framing when the full resolution replaces it. Resolves with each level's timings.
 */
export async function loadProgressively(
  renderer: Pick<Renderer, 'beginMontage'>,
  manifest: MontageManifest,
  pages: PageSource,
  events: ProgressiveEvents = {},
  limits: Partial<GpuLimits> = {},
): Promise<{ coarse: LevelTimings | null; full: LevelTimings }> {
  const coarse = coarseManifest(manifest);
  const bytes = (m: MontageManifest | null) => m?.pages.reduce((n, p) => n + p.bytes, 0) ?? 0;
  const totalBytes = bytes(coarse) + bytes(manifest);
  const level = async (m: MontageManifest, name: 'coarse' | 'full', before: number) => {
    const upload = renderer.beginMontage(m, limits);
    const started = performance.now();
    let streamed = started;
    try {
      // Before the first slices, the device's answer for the textures, without blocking this thread.
      const onBand = async (_index: number, band: SliceBand) => {
        await upload.ready();
        await upload.streamSlices(band);
      };
      const onPage = async (index: number, decoded: DecodedPage) => {
        await upload.ready();
        await upload.streamPage(index, decoded);
      };
      // The slices go up band by band as the page workers decode them, so no page of codes is held.
      await streamMontagePages(m, pages, onPage, {
        onBand,
        // One bar over both levels: this level's bytes after those loaded before it.
        onProgress: (p) => events.onProgress?.({ level: name, loadedBytes: before + p.loadedBytes, totalBytes }),
      });
      streamed = performance.now();
      upload.finish();
    } catch (err) {
      upload.cancel();
      throw err;
    }
    const timings: LevelTimings = { ...upload.timings, streamMs: streamed - started, finishMs: performance.now() - streamed };
    events.onLevel?.(name);
    return timings;
  };
  const first = coarse ? await level(coarse, 'coarse', 0) : null;
  return { coarse: first, full: await level(manifest, 'full', bytes(coarse)) };
}
