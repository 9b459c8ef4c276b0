/**
 * Page PNGs from codes: the tiles of planPages laid out row by row (contracts/montage.ts), one
 * gray byte a voxel, or 16 bits split high and low over R and G. The grey montage and the label
 * pages of a segmentation are written by the same code.
 */
import { sha256Hex } from '../contracts/digest';
import { pageFileName, type PageInfo, type PagePlan, type Vec3 } from '../contracts/montage';
import { encodePng, type DeflateSegment } from './png';
import type { Codes } from './quantize';

/** A montage file as it is made: pages first, then the thumbnail, the manifest last. */
export interface MontageFile {
  name: string;
  bytes: Uint8Array;
}

/** A manifest as the converter writes it (one line of JSON, then a newline). */
export function manifestBytes(manifest: object): Uint8Array {
  return new TextEncoder().encode(`${JSON.stringify(manifest)}\n`);
}

/** Codes to lay out, and whether they take 16 bits. */
export interface PageCodes {
  codes: Codes;
  sixteen: boolean;
}

/** Fills row y of a page with the codes of its tiles; padding past the last tile stays zero. */
function pageRows({ codes, sixteen }: PageCodes, plan: PagePlan, nx: number, ny: number) {
  const values = 'offset' in codes ? codes.data : codes;
  const offset = 'offset' in codes ? codes.offset : 0;
  return (y: number, out: Uint8Array) => {
    out.fill(0);
    const tileRow = Math.floor(y / ny);
    const j = y % ny;
    for (let column = 0; column < plan.columns; column++) {
      const k = tileRow * plan.columns + column;
      if (k >= plan.sliceCount) break;
      const src = (plan.firstSlice + k) * nx * ny + j * nx;
      if (sixteen) {
        let o = column * nx * 3;
        for (let i = 0; i < nx; i++, o += 3) {
          const v = values[src + i]! - offset;
          out[o] = v >> 8;
          out[o + 1] = v & 0xff;
        }
      } else {
        out.set((values as Uint8Array).subarray(src, src + nx), column * nx);
      }
    }
  };
}

export interface PageWriter {
  deflate: DeflateSegment;
  write(file: MontageFile): void | Promise<void>;
  /** Called with the slices finished as each row of tiles completes. */
  onSlices?: (n: number) => void;
}

/** Makes the pages of `encoded` (plans from planPages), named for their level. */
export async function writePages(
  writer: PageWriter,
  encoded: PageCodes,
  dims: Vec3,
  plans: PagePlan[],
  level: 'page' | 'coarse',
): Promise<PageInfo[]> {
  const pages: PageInfo[] = [];
  for (const [index, plan] of plans.entries()) {
    const rows = pageRows(encoded, plan, dims[0], dims[1]);
    const ny = dims[1];
    const row = (y: number, out: Uint8Array) => {
      rows(y, out);
      if (writer.onSlices && y % ny === ny - 1) {
        const tileRow = Math.floor(y / ny);
        writer.onSlices(Math.max(0, Math.min(plan.columns, plan.sliceCount - tileRow * plan.columns)));
      }
    };
    const png = await encodePng({ width: plan.width, height: plan.height, channels: encoded.sixteen ? 3 : 1, row }, writer.deflate);
    const file = pageFileName(index, level);
    await writer.write({ name: file, bytes: png });
    pages.push({ file, sha256: await sha256Hex(png), bytes: png.byteLength, ...plan });
  }
  return pages;
}
