import { describe, expect, it } from 'vitest';
import { clipToObject, standardView } from '../../../site/src/raycaster/camera';
import { planFrame, switches, type FrameInputs } from '../../../site/src/raycaster/frame-plan';
import { DEFAULT_PARAMS, SETTLE_FRAMES, type RenderParams } from '../../../site/src/raycaster/render-params';

const volume = {
  dims: [128, 96, 64] as [number, number, number],
  spacing: [0.5, 0.5, 2] as [number, number, number],
  axes: [
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
  ] as FrameInputs['volume']['axes'],
  sixteenBit: true,
};

function inputs(over: Partial<FrameInputs> = {}, params: Partial<RenderParams> = {}): FrameInputs {
  return {
    volume,
    params: { ...DEFAULT_PARAMS, ...params, lighting: { ...DEFAULT_PARAMS.lighting, ...params.lighting } },
    camera: standardView('anterior'),
    canvas: { width: 640, height: 480 },
    scale: 1,
    bricks: { size: 4, counts: [32, 24, 16] },
    occupied: { min: [0.25, 0.25, 0.25], max: [0.75, 0.75, 0.75] },
    entryTriangles: 1200,
    visible: [0.1, 0.9],
    shininessRun: { value: NaN, frames: 0 },
    ...over,
  };
}

describe('the frame plan', () => {
  it('with a segmentation in the 3D view: the label variant, skipping as before (its bricks are in the occupancy), the segment opacity corrected for the step', () => {
    const plan = planFrame(inputs({ labels: { opacity: 0.5, context: 0.15 } }));
    expect(plan.defines).toMatchObject({ LABELS: true, SKIPPING: true, ENTRY: true });
    expect(plan.uniforms['uOccupiedMin']!.value).toEqual([0.25, 0.25, 0.25]);
    // A step of 0.5 mm on a 0.5 mm finest spacing: one voxel's opacity; while dragging (twice the step) more.
    expect(plan.uniforms['uLabelAlpha']!.value).toBeCloseTo(0.5, 12);
    expect(planFrame(inputs({ labels: { opacity: 0.5, context: 0 }, scale: 0.5 })).uniforms['uLabelAlpha']!.value).toBeCloseTo(0.75, 12);
    expect(plan.uniforms['uLabelContext']!.value).toBe(0.15);
    // Not in MIP, and without one, as before.
    expect(planFrame(inputs({ labels: { opacity: 0.5, context: 0 } }, { mode: 'mip' })).defines).not.toHaveProperty('LABELS');
    expect(planFrame(inputs()).defines).not.toHaveProperty('LABELS');
  });

  it('draws at full resolution with one step of the finest spacing, and sets the camera from the state', () => {
    const plan = planFrame(inputs());
    expect(plan).toMatchObject({ viewport: { width: 640, height: 480 }, reduced: false, empty: false, entryPass: true });
    expect(plan.uniforms['uStepMm']).toEqual({ kind: '1f', value: 0.5 });
    expect(plan.uniforms['uViewport']).toEqual({ kind: '2f', value: [640, 480] });
    expect(Array.from(plan.uniforms['uClipToObject']!.value as Float32Array)).toEqual(
      Array.from(clipToObject(standardView('anterior'), volume, 640 / 480) as Float32Array),
    );
    expect(plan.defines).toEqual(switches(inputs().params, true, true, true));
    expect(plan.extentMm).toEqual([64, 48, 128]);
  });

  it('while dragging draws at a fraction of the resolution with twice the step (and fewer steps)', () => {
    const full = planFrame(inputs());
    const plan = planFrame(inputs({ scale: 0.5, canvas: { width: 641, height: 3 } }));
    expect(plan).toMatchObject({ viewport: { width: 321, height: 2 }, reduced: true });
    expect(plan.uniforms['uStepMm']).toEqual({ kind: '1f', value: 1 });
    expect(plan.uniforms['uMaxSteps']!.value).toBeLessThan(full.uniforms['uMaxSteps']!.value as number);
  });

  it('skips the entry pass without faces, outside composite, without skipping, or with the eye inside the occupied box', () => {
    expect(planFrame(inputs({ entryTriangles: 0 })).entryPass).toBe(false);
    const mip = planFrame(inputs({}, { mode: 'mip' }));
    expect(mip.entryPass).toBe(false);
    expect(mip.defines).toEqual({ MODE: 1, SIXTEEN_BIT: true });
    const noSkipping = planFrame(inputs({}, { emptySpaceSkipping: false }));
    expect(noSkipping).toMatchObject({ entryPass: false, defines: { SKIPPING: false, ENTRY: false } });
    expect(noSkipping.uniforms['uOccupiedMin']).toEqual({ kind: '3f', value: [0, 0, 0] });
    expect(planFrame(inputs({ bricks: null })).defines).toMatchObject({ SKIPPING: false });
    // Zoom 20 puts the eye 0.19 bounding radii (about 14 mm) from the centre, inside the occupied box.
    const inside = planFrame(inputs({ camera: { ...standardView('anterior'), zoom: 20 }, occupied: { min: [0, 0, 0], max: [1, 1, 1] } }));
    expect(
      planFrame(inputs({ camera: { ...standardView('anterior'), zoom: 2 }, occupied: { min: [0, 0, 0], max: [1, 1, 1] } })).entryPass,
    ).toBe(true);
    expect(inside).toMatchObject({ entryPass: false, defines: { ENTRY: false }, empty: false });
  });

  it('draws nothing when the transfer function leaves no brick visible or the clip box is empty', () => {
    expect(planFrame(inputs({ occupied: null })).empty).toBe(true);
    expect(planFrame(inputs({ occupied: null }, { mode: 'mip' })).empty).toBe(false);
    expect(planFrame(inputs({}, { clip: { min: [0.5, 0, 0], max: [0.5, 1, 1], plane: null } })).empty).toBe(true);
  });

  it('limits the shaded rectangle to the part of the screen the occupied box covers', () => {
    const [x0, y0, x1, y1] = planFrame(inputs()).uniforms['uRect']!.value as number[];
    const [wx0, wy0, wx1, wy1] = planFrame(inputs({ occupied: { min: [0, 0, 0], max: [1, 1, 1] } })).uniforms['uRect']!.value as number[];
    expect(x1! - x0!).toBeLessThan(wx1! - wx0!);
    expect(y1! - y0!).toBeLessThan(wy1! - wy0!);
  });

  it('asks for a compiled-in shininess once a whole value has settled over full-quality frames', () => {
    let run = { value: NaN, frames: 0 };
    const preferred = [];
    for (let i = 0; i <= SETTLE_FRAMES; i++) {
      const plan = planFrame(inputs({ shininessRun: run }, { lighting: { ...DEFAULT_PARAMS.lighting, shininess: 37 } }));
      run = plan.shininessRun;
      preferred.push(plan.preferredDefines);
    }
    expect(preferred.slice(0, SETTLE_FRAMES)).toEqual(Array(SETTLE_FRAMES).fill(null));
    expect(preferred[SETTLE_FRAMES]).toMatchObject({ LIGHTING: true, SHININESS: 37 });
    const dragging = planFrame(inputs({ shininessRun: run, scale: 0.5 }, { lighting: { ...DEFAULT_PARAMS.lighting, shininess: 37 } }));
    expect(dragging.preferredDefines).toBeNull();
    expect(dragging.shininessRun).toEqual(run);
  });

  it('passes the clip plane, the lighting and the visible range through', () => {
    const plan = planFrame(
      inputs({ visible: [0.2, 0.4] }, { clip: { min: [0, 0, 0], max: [1, 1, 1], plane: { normal: [1, 0, 0], distance: 0.5 } } }),
    );
    expect(plan.uniforms['uPlaneOn']).toEqual({ kind: '1i', value: 1 });
    expect(plan.uniforms['uPlaneTS']).toEqual({ kind: '4f', value: [1, 0, 0, 0.5] });
    expect(plan.uniforms['uVisible']).toEqual({ kind: '2f', value: [0.2, 0.4] });
    expect(plan.uniforms['uLight']).toEqual({ kind: '4f', value: [0.2, 0.8, 0.2, 20] });
    expect(plan.uniforms['uBrickMm']).toEqual({ kind: '3f', value: [2, 2, 8] });
  });
});
