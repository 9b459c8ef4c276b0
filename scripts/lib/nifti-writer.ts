/**
 * A NIfTI-1 or NIfTI-2 writer for voxels held in memory (x fastest): the converter's tests make
 * their inputs with it, and the render benchmark hands NiiVue the same voxels Tessera renders.
 */
export interface NiftiSpec {
  dims: number[];
  datatype: number;
  bitpix?: number;
  data: ArrayBufferView;
  pixdim?: number[];
  version?: 1 | 2;
  littleEndian?: boolean;
  slope?: number;
  inter?: number;
  /** Defaults to an identity qform; null writes none. */
  qform?: { b: number; c: number; d: number; offset: number[]; qfac?: number } | null;
  sform?: number[][];
  voxOffset?: number;
  descrip?: string;
  xyztUnits?: number;
  /** Header extensions (code and content), each padded to a multiple of 16 bytes after the header; the voxels follow. */
  extensions?: Array<{ code: number; data: Uint8Array }>;
}

/** A NIfTI file (NIfTI-1 by default) with the given header fields and voxels. */
export function niftiBytes(spec: NiftiSpec): Uint8Array {
  spec = { ...spec, qform: spec.qform === undefined ? { b: 0, c: 0, d: 0, offset: [0, 0, 0] } : spec.qform };
  const v2 = spec.version === 2;
  const hdr = v2 ? 540 : 348;
  const sizes = (spec.extensions ?? []).map((e) => Math.ceil((e.data.length + 8) / 16) * 16);
  const voxOffset = spec.voxOffset ?? (v2 ? 544 : 352) + sizes.reduce((a, b) => a + b, 0);
  const data = new Uint8Array(spec.data.buffer, spec.data.byteOffset, spec.data.byteLength);
  const out = new Uint8Array(Math.max(voxOffset, hdr + 4) + data.byteLength);
  const view = new DataView(out.buffer);
  const le = spec.littleEndian ?? true;
  if (spec.extensions?.length) {
    out[hdr] = 1;
    let at = hdr + 4;
    spec.extensions.forEach((e, k) => {
      view.setInt32(at, sizes[k]!, le);
      view.setInt32(at + 4, e.code, le);
      out.set(e.data, at + 8);
      at += sizes[k]!;
    });
  }
  const dims = [spec.dims.length, ...spec.dims, ...Array(7 - spec.dims.length).fill(1)];
  const pixdim = [spec.qform?.qfac ?? 1, ...(spec.pixdim ?? [1, 1, 1]), ...Array(7 - (spec.pixdim ?? [1, 1, 1]).length).fill(1)];
  const bitpix = spec.bitpix ?? { 2: 8, 4: 16, 8: 32, 16: 32, 64: 64, 256: 8, 512: 16, 768: 32, 128: 24 }[spec.datatype] ?? 8;
  const descrip = new TextEncoder().encode(spec.descrip ?? '');
  const qcode = spec.qform ? 1 : 0;
  const scode = spec.sform ? 2 : 0;
  if (!v2) {
    view.setInt32(0, 348, le);
    dims.forEach((d, i) => view.setInt16(40 + 2 * i, d, le));
    view.setInt16(70, spec.datatype, le);
    view.setInt16(72, bitpix, le);
    pixdim.forEach((p, i) => view.setFloat32(76 + 4 * i, p, le));
    view.setFloat32(108, voxOffset, le);
    view.setFloat32(112, spec.slope ?? 1, le);
    view.setFloat32(116, spec.inter ?? 0, le);
    out[123] = spec.xyztUnits ?? 2;
    out.set(descrip.subarray(0, 79), 148);
    view.setInt16(252, qcode, le);
    view.setInt16(254, scode, le);
    if (spec.qform) {
      [spec.qform.b, spec.qform.c, spec.qform.d, ...spec.qform.offset].forEach((q, i) => view.setFloat32(256 + 4 * i, q, le));
    }
    spec.sform?.forEach((row, r) => row.forEach((val, c) => view.setFloat32(280 + 16 * r + 4 * c, val, le)));
    out.set(new TextEncoder().encode('n+1\0'), 344);
  } else {
    view.setInt32(0, 540, le);
    out.set(new TextEncoder().encode('n+2\0\r\n\x1a\n'), 4);
    view.setInt16(12, spec.datatype, le);
    view.setInt16(14, bitpix, le);
    dims.forEach((d, i) => view.setBigInt64(16 + 8 * i, BigInt(d), le));
    pixdim.forEach((p, i) => view.setFloat64(104 + 8 * i, p, le));
    view.setBigInt64(168, BigInt(voxOffset), le);
    view.setFloat64(176, spec.slope ?? 1, le);
    view.setFloat64(184, spec.inter ?? 0, le);
    out.set(descrip.subarray(0, 79), 240);
    view.setInt32(344, qcode, le);
    view.setInt32(348, scode, le);
    if (spec.qform) [spec.qform.b, spec.qform.c, spec.qform.d, ...spec.qform.offset].forEach((q, i) => view.setFloat64(352 + 8 * i, q, le));
    spec.sform?.forEach((row, r) => row.forEach((val, c) => view.setFloat64(400 + 32 * r + 8 * c, val, le)));
    view.setInt32(500, spec.xyztUnits ?? 2, le);
  }
  const bytes = data.slice();
  if (!le) {
    const size = bitpix / 8;
    for (let i = 0; i + size <= bytes.length; i += size) bytes.subarray(i, i + size).reverse();
  }
  out.set(bytes, voxOffset);
  return out;
}
