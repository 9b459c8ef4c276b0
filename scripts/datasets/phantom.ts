import { gzipSync } from 'node:zlib';

/**
 * A head-like CT phantom in Hounsfield units, written as a gzip NRRD in RAS: air, skin and soft
 * tissue, a skull shell, brain with two ventricles, and a contrast-filled vessel. A dense bead sits
 * at the patient's right, anterior and superior, so orientation can be checked by eye.
 */
export function ctPhantom(dims: [number, number, number] = [160, 160, 120], spacing: [number, number, number] = [1.2, 1.2, 1.5], seed = 1): Uint8Array {
  const [nx, ny, nz] = dims;
  const data = new Int16Array(nx * ny * nz);
  let state = seed >>> 0;
  const noise = () => {
    state = (Math.imul(state, 1664525) + 1013904223) >>> 0;
    return (state / 4294967296 - 0.5) * 24;
  };
  for (let z = 0; z < nz; z++) {
    for (let y = 0; y < ny; y++) {
      for (let x = 0; x < nx; x++) {
        // Normalised coordinates in -1..1, the head an ellipsoid a little longer front to back.
        const u = (2 * x) / (nx - 1) - 1;
        const v = (2 * y) / (ny - 1) - 1;
        const w = (2 * z) / (nz - 1) - 1;
        const r = Math.hypot(u / 0.78, v / 0.9, w / 0.85);
        let hu = -1000;
        if (r < 1) hu = 40; // skin and soft tissue
        if (r < 0.93) hu = 900 + 500 * Math.max(0, 1 - Math.abs(r - 0.885) / 0.045); // skull: dense cortex
        if (r < 0.84) hu = 32; // brain
        const ventricle = Math.hypot((Math.abs(u) - 0.12) / 0.07, (v + 0.05) / 0.3, (w - 0.1) / 0.22);
        if (ventricle < 1) hu = 6;
        if (r < 0.84 && Math.hypot(u, v + 0.2) < 0.035 && w < 0.7) hu = 320; // a vessel running up the midline
        if (Math.hypot(u - 0.45, v - 0.55, w - 0.45) < 0.07) hu = 2500; // right-anterior-superior bead
        data[x + nx * (y + ny * z)] = Math.round(hu + (hu > -900 ? noise() : noise() / 6));
      }
    }
  }
  const header = [
    'NRRD0004',
    'type: int16',
    'dimension: 3',
    `sizes: ${nx} ${ny} ${nz}`,
    'endian: little',
    'encoding: gzip',
    'space: right-anterior-superior',
    `space directions: (${spacing[0]},0,0) (0,${spacing[1]},0) (0,0,${spacing[2]})`,
    `space origin: (${(-(nx - 1) * spacing[0]) / 2},${(-(ny - 1) * spacing[1]) / 2},${(-(nz - 1) * spacing[2]) / 2})`,
    '',
    '',
  ].join('\n');
  const body = gzipSync(new Uint8Array(data.buffer));
  const out = new Uint8Array(header.length + body.length);
  out.set(new TextEncoder().encode(header));
  out.set(body, header.length);
  return out;
}
