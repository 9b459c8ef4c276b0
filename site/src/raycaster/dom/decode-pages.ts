import { tileOrigin, type MontageManifest } from '../../../../contracts/montage';

/**
 * Writes the codes of one decoded page into `codes` (the whole volume's, x fastest), read through a
 * 2D canvas: for volumes that are box-filtered before upload, and a segmentation's label pages. The bitmaps were decoded without
 * colour conversion, and PNG pages carry no colour profile, so the bytes are the page's own.
 */
export function decodePageIn2d(
  manifest: Pick<MontageManifest, 'dims' | 'pages'> & { encoding: { kind: string } },
  index: number,
  bitmap: ImageBitmap,
  codes: Uint8Array | Uint16Array,
): void {
  const [nx, ny] = manifest.dims;
  const page = manifest.pages[index]!;
  // 16-bit codes, of a grey montage or of a segmentation's labels: high byte in R, low in G.
  const sixteen = manifest.encoding.kind === 'gray16' || manifest.encoding.kind === 'label16';
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext('2d', { willReadFrequently: true });
  if (!context) throw new Error('no 2D canvas to decode the pages');
  context.drawImage(bitmap, 0, 0);
  const data = context.getImageData(0, 0, bitmap.width, bitmap.height).data;
  const width = bitmap.width;
  for (let k = 0; k < page.sliceCount; k++) {
    const { x: x0, y: y0 } = tileOrigin(page, k, nx, ny);
    const z = page.firstSlice + k;
    for (let y = 0; y < ny; y++)
      for (let x = 0; x < nx; x++) {
        const o = ((y0 + y) * width + x0 + x) * 4;
        codes[x + nx * (y + ny * z)] = sixteen ? (data[o]! << 8) | data[o + 1]! : data[o]!;
      }
  }
}
