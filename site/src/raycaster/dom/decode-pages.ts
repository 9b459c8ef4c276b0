import { locateSlice, type MontageManifest } from '../../../../contracts/montage';

/**
 * The codes of decoded pages, read through a 2D canvas (for volumes too large to upload whole;
 * the bitmaps were decoded without colour conversion, and PNG pages carry no colour profile).
 */
export function decodePagesIn2d(manifest: MontageManifest, pages: ImageBitmap[]): Uint8Array | Uint16Array {
  const [nx, ny, nz] = manifest.dims;
  const sixteen = manifest.encoding.kind === 'gray16';
  const codes = sixteen ? new Uint16Array(nx * ny * nz) : new Uint8Array(nx * ny * nz);
  const pixels = pages.map((bitmap) => {
    const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
    const context = canvas.getContext('2d', { willReadFrequently: true });
    if (!context) throw new Error('no 2D canvas to decode the pages');
    context.drawImage(bitmap, 0, 0);
    return context.getImageData(0, 0, bitmap.width, bitmap.height).data;
  });
  for (let z = 0; z < nz; z++) {
    const { page, x: x0, y: y0 } = locateSlice(manifest, z);
    const data = pixels[page]!;
    const width = pages[page]!.width;
    for (let y = 0; y < ny; y++)
      for (let x = 0; x < nx; x++) {
        const o = ((y0 + y) * width + x0 + x) * 4;
        codes[x + nx * (y + ny * z)] = sixteen ? (data[o]! << 8) | data[o + 1]! : data[o]!;
      }
  }
  return codes;
}
