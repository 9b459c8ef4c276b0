import type { Vec3 } from '../../../contracts/montage';
import { extentMm, fitToBox, type CameraState } from './camera';
import type { Renderer } from './renderer';

/**
 * The renderer's camera turned to frame what the transfer function leaves visible (the occupied
 * bricks, else the whole box) in a view of width × height: the workspace's fit, and the frame a
 * benchmark times, as a user sees it. Null without a volume.
 */
export function fitOccupied(
  renderer: Pick<Renderer, 'volume' | 'occupiedBox' | 'camera'>,
  width: number,
  height: number,
): CameraState | null {
  const v = renderer.volume;
  if (!v) return null;
  const box = renderer.occupiedBox();
  const e = extentMm(v);
  const lo = (box ? box.min : [0, 0, 0]).map((t, i) => t * e[i]!) as Vec3;
  const hi = (box ? box.max : [1, 1, 1]).map((t, i) => t * e[i]!) as Vec3;
  return fitToBox(renderer.camera, v, lo, hi, width, height);
}
