import { coarseManifest, type MontageManifest } from '../../../../contracts/montage';
import type { GpuLimits } from '../limits';
import { streamMontagePages, type LoadProgress, type PageSource } from '../loader';
import type { Renderer } from '../renderer';

/** Where a progressive load stands: which level is arriving, and the bytes of both levels together. */
export interface LevelProgress extends LoadProgress {
  level: 'coarse' | 'full';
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
 * picture keeps its framing when the full resolution replaces it.
 */
export async function loadProgressively(
  renderer: Pick<Renderer, 'beginMontage'>,
  manifest: MontageManifest,
  pages: PageSource,
  events: ProgressiveEvents = {},
  limits: Partial<GpuLimits> = {},
): Promise<void> {
  const coarse = coarseManifest(manifest);
  const bytes = (m: MontageManifest | null) => m?.pages.reduce((n, p) => n + p.bytes, 0) ?? 0;
  const totalBytes = bytes(coarse) + bytes(manifest);
  const level = async (m: MontageManifest, name: 'coarse' | 'full', before: number) => {
    const upload = renderer.beginMontage(m, limits);
    try {
      await streamMontagePages(m, pages, (index, bitmap) => upload.page(index, bitmap), {
        // One bar over both levels: this level's bytes after those loaded before it.
        onProgress: (p) => events.onProgress?.({ level: name, loadedBytes: before + p.loadedBytes, totalBytes }),
      });
      upload.finish();
    } catch (err) {
      upload.cancel();
      throw err;
    }
    events.onLevel?.(name);
  };
  if (coarse) await level(coarse, 'coarse', 0);
  await level(manifest, 'full', bytes(coarse));
}
