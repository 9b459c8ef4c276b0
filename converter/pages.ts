/**
 * Page PNGs from codes: the tiles of planPages laid out row by row (contracts/montage.ts), one
 * gray byte a voxel, or 16 bits: one 16-bit gray sample (a montage's) or split high and low over
 * R and G (a segmentation's label pages). The grey montage and the label pages are written by the
 * same code.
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

/** Codes to lay out, whether they take 16 bits, and for 16 bits whether as one gray sample (else over R and G). */
export interface PageCodes {
  codes: Codes;
  sixteen: boolean;
  gray16?: boolean;
}

/**
 * 16-bit codes as one 16-bit gray sample take two bytes a voxel where R and G take three (B is
 * always 0): measured on a 4096² page of the CT phantom, the PNG is 8 % smaller and inflates in
 * two thirds of the time (node:zlib, this machine), and inflating is most of a page's decode.
 */
const bytesPerVoxel = ({ sixteen, gray16 }: PageCodes) => (!sixteen ? 1 : gray16 ? 2 : 3);

/** The PNG's channels and bits per sample for these codes. */
const pngLayout = (encoded: PageCodes) =>
  !encoded.sixteen
    ? ({ channels: 1, depth: 8 } as const)
    : encoded.gray16
      ? ({ channels: 1, depth: 16 } as const)
      : ({ channels: 3, depth: 8 } as const);

/** Fills row y of a page with the codes of its tiles; padding past the last tile stays zero. */
function pageRows(encoded: PageCodes, plan: PagePlan, nx: number, ny: number) {
  const { codes, sixteen } = encoded;
  const bpp = bytesPerVoxel(encoded);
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
        let o = column * nx * bpp;
        for (let i = 0; i < nx; i++, o += bpp) {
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
    const png = await encodePng({ width: plan.width, height: plan.height, ...pngLayout(encoded), row }, writer.deflate);
    const file = pageFileName(index, level);
    await writer.write({ name: file, bytes: png });
    pages.push({ file, sha256: await sha256Hex(png), bytes: png.byteLength, ...plan });
  }
  return pages;
}
