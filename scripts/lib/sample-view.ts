import { encodeViewState } from '../../contracts/view-state';
import { standardView } from '../../site/src/raycaster/camera';

/** A valid serialised view (the anterior view of a simple CT ramp), for feedback that scripts and tests make in bulk. */
export const SAMPLE_VIEW = encodeViewState({
  camera: standardView('anterior'),
  tf: [
    { value: -1000, r: 0, g: 0, b: 0, a: 0 },
    { value: 300, r: 0.9, g: 0.8, b: 0.7, a: 0.6 },
  ],
  mode: 'composite',
  lighting: { enabled: true, ambient: 0.2, diffuse: 0.8, specular: 0.2, shininess: 20 },
  clip: { min: [0, 0, 0], max: [1, 1, 1], plane: null },
  stepVoxels: 1,
  window: [0, 1],
});
