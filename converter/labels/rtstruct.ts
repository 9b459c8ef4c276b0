/**
 * A DICOM RT Structure Set (PS3.3 A.19), as radiotherapy planning keeps a CT's contoured
 * structures, read onto the grid of the study it was drawn on. Each structure (ROI: number, name,
 * display colour, interpreted type) is a set of closed planar contours in patient mm (LPS); each
 * contour lies in one of the study's planes, and is filled there by the even-odd rule, pixel
 * centres inside; contours of one structure in one plane are combined by the same rule, so an
 * inner contour is a hole. The result is a label map on the study's grid (values = ROI numbers),
 * handed on as any label map is (segmentation.ts).
 *
 * Structures overlap by design (the body holds every organ, a target its margins), and a
 * segmentation holds one segment a voxel: where they overlap, the smaller structure shows, so no
 * organ disappears inside the body, with a note. Nothing of the header but the structure table goes on.
 */
import { InputError } from '../errors';
import { groupBy } from '../group';
import { itemsOf, textOf, type DataSet } from '../readers/dicom-geometry';
import { parseDicomBytes } from '../readers/dicom-pixels';
import { isDicomOfClass } from '../readers/dicom-series';
import { RTSTRUCT_SOP_CLASS, TAG } from '../readers/dicom-tags';
import type { Limits, Volume } from '../volume';
import type { Rgb } from './colours';
import type { ColourTable } from './colour-table';
import { invertAffine, throughAffine } from './grid';

const WHAT = 'the RT structure set';
const MAX_NAME = 120;
/** How far (in voxels) a contour's points may sit off the study plane they lie in. */
const ON_PLANE_VOXELS = 0.1;

/** Whether a file's first bytes are an RT structure set's (its meta group's SOP class). */
export const isRtStruct = (head: Uint8Array): boolean => isDicomOfClass(head, RTSTRUCT_SOP_CLASS);

interface Structure {
  number: number;
  name: string;
  colour?: Rgb;
  property?: string;
  /** Its closed planar contours, each as points in the study's voxel coordinates. */
  contours: number[][][];
}

/** The structures: the ROI table joined to their contours, colours and interpreted types. */
function structuresOf(ds: DataSet, toVoxel: (lps: number[]) => number[], notes: string[]): Structure[] {
  const byNumber = new Map<number, Structure>();
  for (const roi of itemsOf(ds, TAG.StructureSetROISequence)) {
    const number = Number(textOf(roi, TAG.ROINumber));
    if (!Number.isInteger(number) || number < 1 || number > 65535)
      throw new InputError(`${WHAT} has an ROI numbered ${JSON.stringify(textOf(roi, TAG.ROINumber))}`);
    const name = (textOf(roi, TAG.ROIName) || `ROI ${number}`).slice(0, MAX_NAME);
    byNumber.set(number, { number, name, contours: [] });
  }
  for (const obs of itemsOf(ds, TAG.RTROIObservationsSequence)) {
    const s = byNumber.get(Number(textOf(obs, TAG.ReferencedROINumber)));
    const type = textOf(obs, TAG.RTROIInterpretedType);
    if (s && type) s.property = type.slice(0, MAX_NAME);
  }
  let skipped = 0;
  for (const contoured of itemsOf(ds, TAG.ROIContourSequence)) {
    const s = byNumber.get(Number(textOf(contoured, TAG.ReferencedROINumber)));
    if (!s) throw new InputError(`${WHAT} has contours for ROI ${textOf(contoured, TAG.ReferencedROINumber)}, which its ROI table lacks`);
    const rgb = textOf(contoured, TAG.ROIDisplayColor).split('\\').map(Number);
    if (rgb.length === 3 && rgb.every((v) => Number.isInteger(v) && v >= 0 && v <= 255)) s.colour = rgb as Rgb;
    for (const contour of itemsOf(contoured, TAG.ContourSequence)) {
      if (textOf(contour, TAG.ContourGeometricType).toUpperCase() !== 'CLOSED_PLANAR') {
        skipped++;
        continue;
      }
      const values = textOf(contour, TAG.ContourData).split('\\').map(Number);
      if (values.length < 9 || values.length % 3 !== 0 || !values.every(Number.isFinite))
        throw new InputError(`${WHAT}'s contour of "${s.name}" has no usable ContourData`);
      const points: number[][] = [];
      for (let p = 0; p < values.length; p += 3) points.push(toVoxel(values.slice(p, p + 3)));
      s.contours.push(points);
    }
  }
  if (skipped) notes.push(`${skipped} contour(s) that are no closed plane (points, open lines) were left out`);
  return [...byNumber.values()];
}

/** The plane a contour lies in: the voxel axis whose coordinate all its points share, and that coordinate; null when none. */
function planeOf(points: number[][]): { axis: number; index: number } | null {
  for (let axis = 2; axis >= 0; axis--) {
    const index = Math.round(points[0]![axis]!);
    if (points.every((p) => Math.abs(p[axis]! - index) <= ON_PLANE_VOXELS)) return { axis, index };
  }
  return null;
}

/** A plane's filled pixels: within its box (columns u0.., rows v0.., `width` × `height`), u fastest. */
interface FilledPlane {
  axis: number;
  index: number;
  u: number;
  v: number;
  u0: number;
  v0: number;
  width: number;
  height: number;
  mask: Uint8Array;
  voxels: number;
}

/**
 * Each of a structure's planes filled: its contours there by the even-odd rule and combined by it,
 * pixel centres inside, in a mask over the box the contours span; with the contours that lie in
 * none of the study's planes or outside it counted.
 */
function planesOf(s: Structure, dims: readonly number[]): { planes: FilledPlane[]; offPlane: number; outside: number } {
  const placed: Array<{ axis: number; index: number; points: number[][] }> = [];
  let offPlane = 0;
  let outside = 0;
  for (const points of s.contours) {
    const plane = planeOf(points);
    if (!plane) offPlane++;
    else if (plane.index < 0 || plane.index >= dims[plane.axis]!) outside++;
    else placed.push({ ...plane, points });
  }
  const planes: FilledPlane[] = [];
  for (const group of groupBy(placed, (c) => `${c.axis}:${c.index}`)) {
    const { axis, index } = group[0]!;
    const contours = group.map((c) => c.points);
    const [u, v] = [0, 1, 2].filter((a) => a !== axis) as [number, number];
    let [minU, maxU, minV, maxV] = [Infinity, -Infinity, Infinity, -Infinity];
    for (const points of contours)
      for (const p of points) {
        minU = Math.min(minU, p[u]!);
        maxU = Math.max(maxU, p[u]!);
        minV = Math.min(minV, p[v]!);
        maxV = Math.max(maxV, p[v]!);
      }
    const u0 = Math.max(0, Math.ceil(minU));
    const v0 = Math.max(0, Math.ceil(minV));
    const width = Math.min(dims[u]! - 1, Math.floor(maxU)) - u0 + 1;
    const height = Math.min(dims[v]! - 1, Math.floor(maxV)) - v0 + 1;
    if (width < 1 || height < 1) continue;
    const mask = new Uint8Array(width * height);
    let voxels = 0;
    for (const points of contours) {
      // Where the outline crosses each row of pixel centres, edge by edge (half-open: an edge
      // holds the rows from its lower end up to, not including, its upper one, so a vertex counts once).
      const crossings: number[][] = Array.from({ length: height }, () => []);
      for (let p = 0; p < points.length; p++) {
        const a = points[p]!;
        const b = points[(p + 1) % points.length]!;
        if (a[v] === b[v]) continue;
        const [lo, hi] = a[v]! < b[v]! ? [a[v]!, b[v]!] : [b[v]!, a[v]!];
        const slope = (b[u]! - a[u]!) / (b[v]! - a[v]!);
        for (let y = Math.max(Math.ceil(lo), v0); y < hi && y < v0 + height; y++) crossings[y - v0]!.push(a[u]! + (y - a[v]!) * slope);
      }
      for (let row = 0; row < height; row++) {
        const xs = crossings[row]!.sort((x1, x2) => x1 - x2);
        for (let k = 0; k + 1 < xs.length; k += 2) {
          const start = Math.max(0, Math.ceil(xs[k]!) - u0);
          const end = Math.min(width - 1, Math.floor(xs[k + 1]!) - u0);
          for (let col = start; col <= end; col++) {
            const q = row * width + col;
            mask[q] = mask[q]! ^ 1;
            voxels += mask[q] ? 1 : -1;
          }
        }
      }
    }
    planes.push({ axis, index, u, v, u0, v0, width, height, mask, voxels });
  }
  return { planes, offPlane, outside };
}

/** An RT structure set placed on `study` (canonical, full resolution): a label map of ROI numbers. */
export function readRtStruct(
  bytes: Uint8Array,
  study: Volume | null,
  limits: Limits,
): { volume: Volume; table: ColourTable; notes: string[] } {
  if (!study) throw new InputError(`${WHAT} is placed on the study it was drawn on: give that study too (--grid STUDY)`);
  const ds = parseDicomBytes(bytes, WHAT, limits.maxInflatedBytes);
  const notes: string[] = [];
  const own = itemsOf(ds, TAG.ReferencedFrameOfReferenceSequence)
    .map((f) => textOf(f, TAG.FrameOfReferenceUID))
    .filter(Boolean);
  const studies = study.reference?.frameOfReference ?? '';
  if (own.length && studies && !own.includes(studies))
    throw new InputError(`${WHAT}'s frame of reference is not the study's: it was drawn on another scan (give the study it was drawn on)`);
  if (!own.length || !studies)
    notes.push(
      `${!studies ? 'the study states' : 'the structure set states'} no frame of reference: the contours are placed by their patient coordinates alone`,
    );
  const inverse = invertAffine(study.affine);
  // Patient LPS mm to RAS, then to the study's voxel coordinates.
  const toVoxel = (lps: number[]) => throughAffine(inverse, [-lps[0]!, -lps[1]!, lps[2]!]);
  const structures = structuresOf(ds, toVoxel, notes);
  if (!structures.length) throw new InputError(`${WHAT} describes no structure`);
  const [nx, ny] = study.dims;
  const count = study.dims[0] * study.dims[1] * study.dims[2];
  const strides = [1, nx, nx * ny];
  // Each structure filled twice, one at a time, so no more than one structure's planes are held:
  // first to know its size, then to paint it, larger structures first so a smaller one inside
  // paints over them.
  const sized = structures.map((s) => {
    const { planes, offPlane, outside } = planesOf(s, study.dims);
    return { s, offPlane, outside, voxels: planes.reduce((n, p) => n + p.voxels, 0) };
  });
  const order = [...sized].sort((a, b) => b.voxels - a.voxels || a.s.number - b.s.number);
  const largest = Math.max(...structures.map((s) => s.number));
  const data = largest <= 255 ? new Uint8Array(count) : new Uint16Array(count);
  let overlaps = 0;
  for (const { s } of order) {
    for (const { axis, index, mask, u, v, u0, v0, width, height } of planesOf(s, study.dims).planes) {
      const base = index * strides[axis]! + u0 * strides[u]! + v0 * strides[v]!;
      for (let row = 0, q = 0; row < height; row++) {
        const rowBase = base + row * strides[v]!;
        for (let col = 0; col < width; col++, q++) {
          if (!mask[q]) continue;
          const i = rowBase + col * strides[u]!;
          if (data[i]) overlaps++;
          data[i] = s.number;
        }
      }
    }
  }
  const offPlane = sized.reduce((n, f) => n + f.offPlane, 0);
  const outside = sized.reduce((n, f) => n + f.outside, 0);
  notes.unshift(`an RT structure set of ${structures.length} structure(s), filled from their contours`);
  if (overlaps) notes.push(`${overlaps} voxel(s) lie in more than one structure: each shows the smallest one there`);
  if (offPlane) notes.push(`${offPlane} contour(s) lie in none of the study's planes and were left out`);
  if (outside) notes.push(`${outside} contour(s) lie outside the study and were left out`);
  const table: ColourTable = new Map(
    structures.map((s) => [
      s.number,
      { name: s.name, ...(s.colour ? { colour: s.colour } : {}), ...(s.property ? { property: s.property } : {}) },
    ]),
  );
  return {
    volume: { dims: study.dims, data, affine: study.affine, slope: 1, intercept: 0, unit: '', modality: 'RTSTRUCT', notes: [] },
    table,
    notes,
  };
}
