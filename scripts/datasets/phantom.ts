import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { niftiBytes } from '../lib/nifti-writer';

/** The phantom's segmentation: its regions' label values by their HU (the ventricles split at the midline). */
const PHANTOM_LABEL: Record<number, number> = { 6: 1, 320: 3, 2500: 4 };
const PHANTOM_LABEL_LEFT_VENTRICLE = 2;

/** Names and colours of the phantom's labels (a names file as `--label-names` takes it). */
export const PHANTOM_LABEL_NAMES = {
  1: { name: 'Right lateral ventricle', colour: '#3a7bd5' },
  2: { name: 'Left lateral ventricle', colour: '#e0a030' },
  3: { name: 'Midline vessel', colour: '#d03040' },
  4: { name: 'Right-anterior-superior bead', colour: '#30c060' },
};

/**
 * A head-like CT phantom in Hounsfield units, in RAS voxel order (x fastest): air, skin and soft
 * tissue, a skull shell, brain with two ventricles, and a contrast-filled vessel. A dense bead sits
 * at the patient's right, anterior and superior, so orientation can be checked by eye. Plain
 * square roots over precomputed axis terms: a 512×512×2048 CT is made in seconds, not minutes.
 * With `labels`, its regions' label values are written there too (PHANTOM_LABEL_NAMES).
 */
export function ctPhantomData(dims: [number, number, number], seed = 1, labels?: Uint8Array): Int16Array {
  const [nx, ny, nz] = dims;
  const data = new Int16Array(nx * ny * nz);
  let state = seed >>> 0;
  const noise = () => {
    state = (Math.imul(state, 1664525) + 1013904223) >>> 0;
    return (state / 4294967296 - 0.5) * 24;
  };
  // Normalised coordinates in -1..1, the head an ellipsoid a little longer front to back.
  const axis = (n: number) => Float64Array.from({ length: n }, (_, i) => (2 * i) / Math.max(1, n - 1) - 1);
  const us = axis(nx);
  const vs = axis(ny);
  const ws = axis(nz);
  let i = 0;
  for (let z = 0; z < nz; z++) {
    const w = ws[z]!;
    const rw = (w / 0.85) ** 2;
    const vw = ((w - 0.1) / 0.22) ** 2;
    const bw = (w - 0.45) ** 2;
    for (let y = 0; y < ny; y++) {
      const v = vs[y]!;
      const rv = rw + (v / 0.9) ** 2;
      const vv = vw + ((v + 0.05) / 0.3) ** 2;
      const bv = bw + (v - 0.55) ** 2;
      const vessel = (v + 0.2) ** 2;
      for (let x = 0; x < nx; x++, i++) {
        const u = us[x]!;
        const r = Math.sqrt(rv + (u / 0.78) ** 2);
        let hu = -1000;
        if (r < 1) hu = 40; // skin and soft tissue
        if (r < 0.93) hu = 900 + 500 * Math.max(0, 1 - Math.abs(r - 0.885) / 0.045); // skull: dense cortex
        if (r < 0.84) hu = 32; // brain
        if (vv + ((Math.abs(u) - 0.12) / 0.07) ** 2 < 1) hu = 6; // ventricles
        if (r < 0.84 && u * u + vessel < 0.035 * 0.035 && w < 0.7) hu = 320; // a vessel running up the midline
        if (bv + (u - 0.45) ** 2 < 0.07 * 0.07) hu = 2500; // right-anterior-superior bead
        data[i] = Math.round(hu + (hu > -900 ? noise() : noise() / 6));
        if (labels) labels[i] = PHANTOM_LABEL[hu] === undefined ? 0 : u > 0 || hu !== 6 ? PHANTOM_LABEL[hu]! : PHANTOM_LABEL_LEFT_VENTRICLE;
      }
    }
  }
  return data;
}

/** The phantom as an NRRD file (gzip-encoded unless `raw`: faster to write and read for large ones). */
export function ctPhantom(
  dims: [number, number, number] = [160, 160, 120],
  spacing: [number, number, number] = [1.2, 1.2, 1.5],
  seed = 1,
  encoding: 'gzip' | 'raw' = 'gzip',
): Uint8Array {
  const [nx, ny, nz] = dims;
  const data = ctPhantomData(dims, seed);
  const header = [
    'NRRD0004',
    'type: int16',
    'dimension: 3',
    `sizes: ${nx} ${ny} ${nz}`,
    'endian: little',
    `encoding: ${encoding}`,
    'space: right-anterior-superior',
    `space directions: (${spacing[0]},0,0) (0,${spacing[1]},0) (0,0,${spacing[2]})`,
    `space origin: (${(-(nx - 1) * spacing[0]) / 2},${(-(ny - 1) * spacing[1]) / 2},${(-(nz - 1) * spacing[2]) / 2})`,
    '',
    '',
  ].join('\n');
  const raw = new Uint8Array(data.buffer);
  return nrrdFile(header, encoding === 'gzip' ? gzipSync(raw) : raw);
}

/** The label value of each of the phantom's voxels (PHANTOM_LABEL_NAMES; 0 outside its regions). */
function phantomLabelValues(dims: [number, number, number], seed: number): Uint8Array {
  const labels = new Uint8Array(dims[0] * dims[1] * dims[2]);
  ctPhantomData(dims, seed, labels);
  return labels;
}

/** The sform rows of ctPhantom's grid (RAS, centred on the origin). */
function centredSform(dims: [number, number, number], spacing: [number, number, number]): number[][] {
  return [0, 1, 2].map((a) => [...[0, 1, 2].map((c) => (c === a ? spacing[a]! : 0)), (-(dims[a]! - 1) * spacing[a]!) / 2]);
}

/** A NRRD file: its header's text, then its data. */
function nrrdFile(header: string, body: Uint8Array): Uint8Array {
  const head = new TextEncoder().encode(header);
  const out = new Uint8Array(head.length + body.length);
  out.set(head);
  out.set(body, head.length);
  return out;
}

/**
 * The phantom's label map as NIfTI-1 (uint8) on the same grid as ctPhantom's NRRD (RAS, centred),
 * with the regions of PHANTOM_LABEL_NAMES.
 */
export function ctPhantomLabels(
  dims: [number, number, number] = [160, 160, 120],
  spacing: [number, number, number] = [1.2, 1.2, 1.5],
  seed = 1,
): Uint8Array {
  return niftiBytes({ dims, datatype: 2, data: phantomLabelValues(dims, seed), qform: null, sform: centredSform(dims, spacing) });
}

/**
 * The phantom, its label map and its names file written into `dir` (the study, label map and names
 * a test or a sample converts together), as `<name>.nrrd`, `<name>-labels.nii` and `<name>-names.json`.
 */
export function writePhantomWithRegions(
  dir: string,
  dims: [number, number, number],
  name = 'phantom',
): { study: string; labels: string; names: string } {
  const files = { study: join(dir, `${name}.nrrd`), labels: join(dir, `${name}-labels.nii`), names: join(dir, `${name}-names.json`) };
  writeFileSync(files.study, ctPhantom(dims));
  writeFileSync(files.labels, ctPhantomLabels(dims));
  writeFileSync(files.names, JSON.stringify(PHANTOM_LABEL_NAMES));
  return files;
}

/** What each of the phantom's regions is, as a terminology type (PHANTOM_LABEL_NAMES' values). */
const PHANTOM_TYPES: Record<number, string> = { 1: 'Lateral ventricle', 2: 'Lateral ventricle', 3: 'Blood vessel', 4: 'Marker' };

/**
 * The phantom's regions as 3D Slicer writes a segmentation (.seg.nrrd): one layer on ctPhantom's
 * grid (LPS, as Slicer's files are), its segments named and coloured in the header's key/value pairs
 * (PHANTOM_LABEL_NAMES, colours as three numbers 0..1) and no names file.
 */
export function ctPhantomSlicerSegmentation(
  dims: [number, number, number] = [160, 160, 120],
  spacing: [number, number, number] = [1.2, 1.2, 1.5],
  seed = 1,
): Uint8Array {
  const labels = phantomLabelValues(dims, seed);
  // RAS x and y are LPS's negated: the same voxels, the directions and origin stated in LPS.
  const origin = dims.map((n, a) => ((a < 2 ? 1 : -1) * (n - 1) * spacing[a]!) / 2);
  const segments = Object.entries(PHANTOM_LABEL_NAMES).flatMap(([value, { name, colour }], n) => {
    const rgb = [1, 3, 5].map((i) => (Number.parseInt(colour.slice(i, i + 2), 16) / 255).toFixed(6)).join(' ');
    return [
      `Segment${n}_Color:=${rgb}`,
      `Segment${n}_ID:=Segment_${value}`,
      `Segment${n}_LabelValue:=${value}`,
      `Segment${n}_Layer:=0`,
      `Segment${n}_Name:=${name}`,
      // Slicer's terminology: what each region is (the type's meaning, third in the entry).
      `Segment${n}_Tags:=TerminologyEntry:Segmentation category and type - 3D Slicer General Anatomy list~SCT^123037004^Anatomical Structure~SCT^0^${PHANTOM_TYPES[Number(value)]}~^^~Anatomic codes - DICOM master list~^^~^^|`,
    ];
  });
  const header = [
    'NRRD0004',
    'type: unsigned char',
    'dimension: 3',
    'space: left-posterior-superior',
    `sizes: ${dims.join(' ')}`,
    `space directions: (${-spacing[0]},0,0) (0,${-spacing[1]},0) (0,0,${spacing[2]})`,
    'kinds: domain domain domain',
    'encoding: gzip',
    `space origin: (${origin.join(',')})`,
    ...segments,
    'Segmentation_MasterRepresentation:=Binary labelmap',
    '',
    '',
  ].join('\n');
  return nrrdFile(header, gzipSync(labels));
}

/**
 * The phantom's regions as a folder of masks, as TotalSegmentator writes a segmentation: one binary
 * NIfTI (gzipped) a region, on ctPhantom's grid, named by the region (spaces as underscores). The files' paths.
 */
export function writePhantomMasks(
  dir: string,
  dims: [number, number, number],
  spacing: [number, number, number] = [1.2, 1.2, 1.5],
): string[] {
  const labels = phantomLabelValues(dims, 1);
  return Object.entries(PHANTOM_LABEL_NAMES).map(([value, { name }]) => {
    const path = join(dir, `${name.toLowerCase().replace(/[^a-z0-9]+/g, '_')}.nii.gz`);
    const mask = Uint8Array.from(labels, (v) => (v === Number(value) ? 1 : 0));
    writeFileSync(path, gzipSync(niftiBytes({ dims, datatype: 2, data: mask, qform: null, sform: centredSform(dims, spacing) })));
    return path;
  });
}
