import type { ThickSlice } from '../raycaster/thick-slice';
// What the benchmark page and its peers share: options, subjects, coverage.
import type { MontageManifest } from '../../../contracts/montage';
import type { Vec3 } from '../../../contracts/montage';
import type { Projection, StandardView } from '../raycaster/camera';
import { stepMm, type Mode } from '../raycaster/render-params';
import type { SlicePlane } from '../raycaster/slice-geometry';

export type Peer = 'niivue' | 'vtk';

export interface BenchOptions {
  width: number;
  height: number;
  frames: number;
  mode: Mode;
  view: StandardView;
  projection: Projection;
  /** Lighting on or off, in every renderer alike. */
  lighting: boolean;
  /** The peers timed beside Tessera. */
  peers: Peer[];
  /** Also time a slice view of this plane (through `position`, RAS mm; the volume's centre by default). */
  mpr?: SlicePlane;
  position?: Vec3;
  /** With `mpr`: also time that view as a thick slice (MIP, MinIP or mean through `mm`), beside the one-voxel slice. */
  thick?: ThickSlice;
  /** With `mpr`: the planes turned by `degrees` about a patient axis through the position (an oblique plane), timed beside the standard one. */
  rotate?: { axis: Vec3; degrees: number };
  /** Also time the 2×2 workspace: the 3D view and three slice views in the quarters of the canvas. */
  layout?: '2x2';
  /** Time the montage's first segmentation (labels/1/), when it has one: frames and a slice with and without it. */
  labels?: boolean;
}

/** The share of non-black pixels of what is on the canvas now. */
export function coverage(gl: WebGL2RenderingContext): number {
  const w = gl.drawingBufferWidth;
  const h = gl.drawingBufferHeight;
  const data = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, data);
  let n = 0;
  for (let i = 0; i < data.length; i += 4) if (data[i]! + data[i + 1]! + data[i + 2]! > 15) n++;
  return n / (w * h);
}

export interface Subject {
  gl: WebGL2RenderingContext;
  draw: () => void;
  /** From the volume's request to its first frame, the graphics context made before it (contextMs). */
  firstFrameMs: number;
  contextMs: number;
}

/** Throws when a peer drew nothing: its context lost (out of graphics memory, most often) or an empty canvas. */
export function checkDrawn(name: string, gl: WebGL2RenderingContext): void {
  if (gl.isContextLost()) throw new Error(`${name} lost its WebGL context (out of graphics memory?)`);
  if (coverage(gl) === 0) throw new Error(`${name} drew nothing`);
}

/**
 * Zooms a peer (`scale(f)` multiplies its zoom, then it draws) until its picture covers the same
 * share of the canvas as Tessera's, so every renderer casts rays through the same number of pixels.
 */
export function matchCoverage(gl: WebGL2RenderingContext, target: number, scale: (factor: number) => void): void {
  for (let i = 0; i < 4 && target > 0; i++) {
    const now = coverage(gl);
    if (now <= 0 || Math.abs(now / target - 1) < 0.03) break;
    scale(Math.sqrt(target / now));
  }
}

/** The step a peer takes: one sample per voxel crossed, as Tessera's benchmark settings. */
export const peerStepMm = (manifest: MontageManifest) => stepMm({ stepVoxels: 1 }, manifest.spacing);
