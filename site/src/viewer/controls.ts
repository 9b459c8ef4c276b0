import type { Projection } from '../raycaster/camera';
import type { Clip, Lighting, Mode } from '../raycaster/render-params';
import { controlsFromPlane, planeFromControls } from './clip-plane';

/** What the viewer's form controls (not the editor, not the camera gestures) decide. */
export interface ControlValues {
  mode: Mode;
  projection: Projection;
  lighting: Lighting;
  clip: Clip;
  stepVoxels: number;
}

const input = (id: string) => document.getElementById(id) as HTMLInputElement;
const select = (id: string) => document.getElementById(id) as HTMLSelectElement;
const LIGHTING = ['ambient', 'diffuse', 'specular', 'shininess'] as const;
const BOX = ['clip-x0', 'clip-y0', 'clip-z0', 'clip-x1', 'clip-y1', 'clip-z1'] as const;
const PLANE = ['plane-azimuth', 'plane-elevation', 'plane-depth'] as const;

/**
 * The mode, projection, lighting, quality and clip controls of the viewer page: `read` gives their
 * values, `write` shows a state (a restored link, a preset), and `onInput` hears every change the
 * user makes, with what changed.
 */
export function bindControls(onInput: (values: Partial<ControlValues>) => void) {
  const lighting = (): Lighting => ({
    enabled: input('lighting').checked,
    ambient: Number(input('ambient').value),
    diffuse: Number(input('diffuse').value),
    specular: Number(input('specular').value),
    shininess: Number(input('shininess').value),
  });
  const clip = (): Clip => {
    const v = BOX.map((id) => Number(input(id).value) / 100);
    const min = [0, 1, 2].map((i) => Math.min(v[i]!, v[i + 3]!)) as Clip['min'];
    const max = [0, 1, 2].map((i) => Math.max(v[i]!, v[i + 3]!)) as Clip['max'];
    const plane = input('plane').checked
      ? planeFromControls({
          azimuth: Number(input('plane-azimuth').value),
          elevation: Number(input('plane-elevation').value),
          depth: Number(input('plane-depth').value) / 100,
        })
      : null;
    return { min, max, plane };
  };
  const read = (): ControlValues => ({
    mode: select('mode').value as Mode,
    projection: select('projection').value as Projection,
    lighting: lighting(),
    clip: clip(),
    stepVoxels: 1 / Number(input('samples').value),
  });
  const syncPlane = () => {
    for (const id of PLANE) input(id).disabled = !input('plane').checked;
  };

  for (const id of ['lighting', ...LIGHTING]) input(id).addEventListener('input', () => onInput({ lighting: lighting() }));
  input('samples').addEventListener('input', () => onInput({ stepVoxels: 1 / Number(input('samples').value) }));
  for (const id of [...BOX, 'plane', ...PLANE])
    input(id).addEventListener('input', () => {
      syncPlane();
      onInput({ clip: clip() });
    });
  select('mode').addEventListener('change', () => onInput({ mode: select('mode').value as Mode }));
  select('projection').addEventListener('change', () => onInput({ projection: select('projection').value as Projection }));

  const write = (values: Partial<ControlValues>) => {
    if (values.mode) select('mode').value = values.mode;
    if (values.projection) select('projection').value = values.projection;
    if (values.lighting) {
      input('lighting').checked = values.lighting.enabled;
      for (const key of LIGHTING) input(key).value = String(values.lighting[key]);
    }
    if (values.stepVoxels) input('samples').value = String(1 / values.stepVoxels);
    if (values.clip) {
      const { min, max, plane } = values.clip;
      [...min, ...max].forEach((v, i) => (input(BOX[i]!).value = String(v * 100)));
      input('plane').checked = plane !== null;
      if (plane) {
        const c = controlsFromPlane(plane);
        input('plane-azimuth').value = String(c.azimuth);
        input('plane-elevation').value = String(c.elevation);
        input('plane-depth').value = String(c.depth * 100);
      }
      syncPlane();
    }
  };
  syncPlane();
  return { read, write };
}
