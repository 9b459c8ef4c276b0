import { describe, expect, it } from 'vitest';
import { orbit, standardView } from '../../../site/src/raycaster/camera';
import { PRESETS } from '../../../site/src/raycaster/presets';
import {
  decodeViewState,
  encodeViewState,
  MAX_TF_POINTS,
  tryDecodeViewState,
  ViewStateError,
  type ViewState,
} from '../../../contracts/view-state';

const base: ViewState = {
  camera: orbit(standardView('anterior'), 0.37, -0.21),
  tf: PRESETS[0]!.tf,
  mode: 'composite',
  lighting: { enabled: true, ambient: 0.1, diffuse: 0.9, specular: 0.2, shininess: 10 },
  clip: { min: [0.1, 0, 0.25], max: [1, 0.8, 1], plane: { normal: [0.3, -0.5, 0.81], distance: 0.42 } },
  stepVoxels: 0.5,
  window: [0.05, 0.9],
};

describe('view state', () => {
  it('round-trips every field exactly, including rotations with long decimals', () => {
    const text = encodeViewState(base);
    expect(decodeViewState(text)).toEqual(base);
    expect(decodeViewState(`#${text}`)).toEqual(base);
    const other: ViewState = {
      ...base,
      mode: 'minip',
      clip: { ...base.clip, plane: null },
      camera: { ...standardView('left', 'orthographic'), zoom: 2.5, pan: [0.1, -0.3] },
      lighting: { ...base.lighting, enabled: false },
    };
    expect(decodeViewState(encodeViewState(other))).toEqual(other);
  });

  it('is compact and needs no escaping in a URL fragment', () => {
    const text = encodeViewState(base);
    expect(text).toMatch(/^[A-Za-z0-9=&,;.\-]+$/);
    expect(encodeURIComponent(text).length).toBeLessThan(text.length * 1.6);
    expect(text.length).toBeLessThan(700);
  });

  it('changes when any part of the view changes', () => {
    const text = encodeViewState(base);
    const variants: ViewState[] = [
      { ...base, mode: 'mip' },
      { ...base, stepVoxels: 1 },
      { ...base, window: [0, 1] },
      { ...base, camera: { ...base.camera, zoom: base.camera.zoom * 1.0000001 } },
      { ...base, tf: base.tf.map((p, i) => (i === 2 ? { ...p, a: p.a / 2 } : p)) },
      { ...base, lighting: { ...base.lighting, shininess: 11 } },
      { ...base, clip: { ...base.clip, min: [0.1, 0, 0.3] } },
    ];
    for (const v of variants) expect(encodeViewState(v)).not.toBe(text);
  });

  it('refuses malformed, forged or out-of-range text with a plain reason', () => {
    const good = encodeViewState(base);
    const swap = (key: string, value: string) => good.replace(new RegExp(`(^|&)${key}=[^&]*`), `$1${key}=${value}`);
    const bad = [
      '',
      'hello',
      swap('v', '2'),
      good.replace('&m=c', ''),
      `${good}&m=c`,
      `${good}&zz=1`,
      swap('m', 'q'),
      swap('c', '1,0,0,0,1,0,0,x'),
      swap('c', '2,0,0,0,1,0,0,p'),
      swap('c', '1,0,0,0,0,0,0,p'),
      swap('c', '1,0,0,0,1,0,0,0,p'),
      swap('c', '1,0,0,0,1e999,0,0,p'),
      swap('c', '1,0,0,0,NaN,0,0,p'),
      swap('c', '1,0,0,0,0x10,0,0,p'),
      swap('t', '0,1,1,1,1'),
      swap('t', '1,1,1,1,1;0,1,1,1,1'),
      swap('t', '0,1,1,1,1;1,2,1,1,1'),
      swap('t', Array.from({ length: MAX_TF_POINTS + 1 }, (_, i) => `${i},0,0,0,0`).join(';')),
      swap('l', '2,0.1,0.9,0.2,10'),
      swap('l', '1,1.5,0.9,0.2,10'),
      swap('k', '0.5,0,0,0.4,1,1'),
      swap('k', '0,0,0,1,1,1,0,0,0,0.5'),
      swap('k', '-0.1,0,0,1,1,1'),
      swap('s', '0'),
      swap('w', '0.5,0.5'),
      'v=1&'.padEnd(5000, 'x'),
    ];
    for (const text of bad) {
      expect(() => decodeViewState(text), text.slice(0, 80)).toThrow(ViewStateError);
      expect(tryDecodeViewState(text)).toBeNull();
    }
  });

  it('will not encode what it could not decode', () => {
    expect(() => encodeViewState({ ...base, stepVoxels: Number.NaN })).toThrow(ViewStateError);
    expect(() =>
      encodeViewState({
        ...base,
        tf: Array.from({ length: 400 }, (_, i) => ({
          value: i * 1.234567891234,
          r: 0.123456789,
          g: 0.987654321,
          b: 0.5555555555,
          a: 0.3333333333,
        })),
      }),
    ).toThrow(ViewStateError);
  });
});

describe('view state version 2: the reading workspace', () => {
  const workspace: NonNullable<ViewState['workspace']> = {
    layout: '1+3',
    main: 'coronal',
    maximised: null,
    crosshair: [12.5, -30.125, 7.000001],
    windows: { axial: [-160, 240], coronal: [-1350, 150], sagittal: [-500, 1300], slices: [0.25, 812.5] },
    nearest: true,
  };

  it('round-trips the layout, the crosshair and every 2D view’s window exactly', () => {
    const state: ViewState = { ...base, workspace };
    const text = encodeViewState(state);
    expect(text).toMatch(/^v=2&/);
    expect(decodeViewState(text)).toEqual(state);
    const maximised: ViewState = {
      ...base,
      workspace: { ...workspace, layout: 'single', main: 'slices', maximised: 'axial', nearest: false },
    };
    expect(decodeViewState(encodeViewState(maximised))).toEqual(maximised);
  });

  it('still writes and reads version 1 texts exactly as before when there is no workspace', () => {
    const text = encodeViewState(base);
    expect(text).toMatch(/^v=1&/);
    expect(decodeViewState(text)).toEqual(base);
    expect(decodeViewState(text).workspace).toBeUndefined();
  });

  it('refuses a broken workspace with a plain reason, and version 2 parts in a version 1 text', () => {
    const good = encodeViewState({ ...base, workspace });
    const cases: Array<[string, RegExp]> = [
      [good.replace('g=1+3,coronal,-', 'g=3x3,coronal,-'), /layout is unknown/],
      [good.replace('g=1+3,coronal,-', 'g=1+3,oblique,-'), /view of the layout/],
      [good.replace(/x=[^&]+/, 'x=1,2'), /crosshair has 2 values/],
      [good.replace(/x=[^&]+/, 'x=1,2,1e9'), /crosshair is out of range/],
      [good.replace(/y=[^&]+/, 'y=1,0,0,1,0,1,0,1'), /slice window is empty/],
      [good.replace('n=1', 'n=yes'), /sampling switch/],
      [good.replace('&n=1', ''), /no sampling/],
      [encodeViewState(base) + '&g=2x2,3d,-', /unknown part g/],
    ];
    for (const [text, reason] of cases) expect(() => decodeViewState(text), text).toThrow(reason);
  });
});

describe('view state version 3: the segmentation layer', () => {
  const workspace: NonNullable<ViewState['workspace']> = {
    layout: '2x2',
    main: 'axial',
    maximised: null,
    crosshair: [1, 2, 3],
    windows: { axial: [-160, 240], coronal: [-160, 240], sagittal: [-160, 240], slices: [0, 1] },
    nearest: false,
  };
  const segmentation: NonNullable<ViewState['segmentation']> = {
    id: '0123456789abcdef01234567',
    opacity: 0.35,
    outline: true,
    in3d: 'only',
    hidden: [-2, 1, 2, 3, 4, 7, 65536],
    colours: [
      { value: 2, colour: [255, 0, 16] },
      { value: 40, colour: [0, 170, 255] },
    ],
  };

  it('round-trips the segmentation, its opacity, drawing, 3D choice, hidden segments and changed colours exactly', () => {
    const state: ViewState = { ...base, workspace, segmentation };
    const text = encodeViewState(state);
    expect(text).toMatch(/^v=3&/);
    // Hidden values as runs; colours as value:rrggbb; nothing that needs escaping in a fragment (RFC 3986 pchar).
    expect(text).toContain('&z=0123456789abcdef01234567,0.35,o,s&h=-2,1:4,7,65536&q=2:ff0010,40:00aaff');
    expect(text).toMatch(/^[A-Za-z0-9=&,;.:+\-]+$/);
    expect(decodeViewState(text)).toEqual(state);
    const plain: ViewState = {
      ...base,
      workspace,
      segmentation: { ...segmentation, outline: false, in3d: 'faint', hidden: [], colours: [] },
    };
    const short = encodeViewState(plain);
    expect(short).not.toMatch(/&h=|&q=/);
    expect(decodeViewState(short)).toEqual(plain);
  });

  it('keeps each plane’s thick slab (mm and MIP, MinIP or average) in version 3, and a view of one-voxel planes as version 2', () => {
    const thick = { axial: { mm: 20, mode: 'mip' }, coronal: { mm: 0, mode: 'mip' }, sagittal: { mm: 7.5, mode: 'average' } } as const;
    const state: ViewState = { ...base, workspace: { ...workspace, thick } };
    const text = encodeViewState(state);
    expect(text).toMatch(/^v=3&.*&u=20,x,0,x,7\.5,a$/);
    expect(decodeViewState(text)).toEqual(state);
    const flat = { ...thick, axial: { mm: 0, mode: 'minip' }, sagittal: { mm: 0, mode: 'average' } } as const;
    expect(encodeViewState({ ...base, workspace: { ...workspace, thick: flat } })).toMatch(/^v=2&/);
    const both = encodeViewState({ ...state, segmentation });
    expect(decodeViewState(both)).toEqual({ ...state, segmentation });
    for (const [bad, reason] of [
      [text.replace('u=20,x', 'u=600,x'), /slab thickness is out of range/],
      [text.replace('u=20,x', 'u=20,m'), /slab mode is not x, n or a/],
      [text.replace('u=20,x,', 'u='), /thick slabs have 4 values/],
      [text.replace('v=3', 'v=2'), /unknown part u/],
    ] as const)
      expect(() => decodeViewState(bad), bad).toThrow(reason);
  });

  it('keeps the planes’ rotation (oblique reading) bit for bit in version 3, and refuses one that is not a rotation', () => {
    const half = Math.SQRT1_2 * Math.sin(Math.PI / 12);
    const rotation: [number, number, number, number] = [half, -half, 0.1234567890123, 0];
    rotation[3] = Math.sqrt(1 - rotation[0] ** 2 - rotation[1] ** 2 - rotation[2] ** 2);
    const state: ViewState = { ...base, workspace: { ...workspace, rotation } };
    const text = encodeViewState(state);
    expect(text).toMatch(/^v=3&.*&r=[-\d.e,]+$/);
    expect(decodeViewState(text)).toEqual(state);
    // The standard planes are no rotation: written as version 2, as before.
    expect(encodeViewState({ ...base, workspace: { ...workspace, rotation: [0, 0, 0, 1] } })).toMatch(/^v=2&(?!.*&r=)/);
    const r = text.slice(text.indexOf('&r=') + 3);
    for (const [bad, reason] of [
      [text.replace(r, '0.5,0.5,0.5,0.1'), /plane rotation is not a rotation/],
      [text.replace(r, '0,0,1'), /plane rotation has 3 values/],
      [text.replace(r, '0,0,2,1'), /plane rotation is out of range/],
      [text.replace(r, '0,0,x,1'), /plane rotation is not a number/],
      [text.replace('v=3', 'v=2'), /unknown part r/],
    ] as const)
      expect(() => decodeViewState(bad), bad).toThrow(reason);
  });

  it('keeps the prior beside (dataset, plane, offset, window) in version 3, and refuses a malformed one', () => {
    const prior = { datasetId: 'a1b2c3-prior', plane: 'coronal', offset: [1.5, -2.25, 0], window: [-160, 240] } as const;
    const state: ViewState = {
      ...base,
      workspace: { ...workspace, prior: { ...prior, offset: [...prior.offset], window: [...prior.window] } },
    };
    const text = encodeViewState(state);
    expect(text).toMatch(/^v=3&.*&p=a1b2c3-prior,c,1\.5,-2\.25,0,-160,240$/);
    expect(decodeViewState(text)).toEqual(state);
    const p = text.slice(text.indexOf('&p=') + 3);
    for (const [bad, reason] of [
      [text.replace(p, 'x y,c,0,0,0,0,1'), /prior of the view is not an id/],
      [text.replace(p, 'abc,q,0,0,0,0,1'), /plane is not a, c, s or x/],
      [text.replace(p, 'abc,a,0,0,0,1'), /offset and window has 4 values/],
      [text.replace(p, 'abc,a,5000,0,0,0,1'), /offset is out of range/],
      [text.replace(p, 'abc,a,0,0,0,1,1'), /window is empty/],
      [text.replace('v=3', 'v=2'), /unknown part p/],
    ] as const)
      expect(() => decodeViewState(bad), bad).toThrow(reason);
  });

  it('writes a view without a segmentation as version 2, as before', () => {
    const text = encodeViewState({ ...base, workspace });
    expect(text).toMatch(/^v=2&/);
    expect(decodeViewState(text.replace(/^v=2/, 'v=3'))).toEqual({ ...base, workspace });
  });

  it('keeps every segment of a large segmentation hidden but one within the length limit', () => {
    const hidden = Array.from({ length: 10000 }, (_, i) => i + 1).filter((v) => v !== 5000);
    const state: ViewState = { ...base, workspace, segmentation: { ...segmentation, hidden, colours: [] } };
    const text = encodeViewState(state);
    expect(text).toContain('&h=1:4999,5001:10000');
    expect(decodeViewState(text).segmentation!.hidden).toEqual(hidden);
  });

  it('refuses a broken segmentation layer with a plain reason, and version 3 parts in a version 2 text', () => {
    const good = encodeViewState({ ...base, workspace, segmentation });
    const cases: Array<[string, RegExp]> = [
      [good.replace(/z=[^,]+/, 'z=../x'), /not an id/],
      [good.replace(',0.35,', ',1.5,'), /segmentation opacity is out of range/],
      [good.replace(',o,s', ',x,s'), /drawing is not f or o/],
      [good.replace(',o,s', ',o,q'), /3D view is unknown/],
      [good.replace('h=-2,1:4', 'h=1:4,-2'), /not in increasing runs/],
      [good.replace('h=-2,1:4', 'h=4:1'), /not in increasing runs/],
      [good.replace('h=-2,1:4', 'h=0:4294967295'), /not in increasing runs/],
      [good.replace('h=-2,1:4', 'h=1.5'), /not an integer/],
      [good.replace('h=-2,1:4', 'h=1:2:3'), /not a:b/],
      [good.replace('q=2:ff0010', 'q=2:red'), /not value:rrggbb/],
      [good.replace('q=2:ff0010,40:00aaff', 'q=40:00aaff,2:ff0010'), /colours are not in increasing order/],
      [good.replace(/&z=[^&]+/, ''), /hides or colours segments of no segmentation/],
      [good.replace(/^v=3/, 'v=2'), /unknown part z/],
    ];
    for (const [text, reason] of cases) expect(() => decodeViewState(text), text).toThrow(reason);
  });
});

describe('keys chosen by user text', () => {
  it('refuses a mode named after an Object.prototype property (m=constructor, m=toString, m=__proto__)', () => {
    const text = encodeViewState(base);
    for (const mode of ['constructor', 'toString', '__proto__', 'hasOwnProperty']) {
      expect(() => decodeViewState(text.replace('&m=c&', `&m=${mode}&`)), mode).toThrow(/view mode is unknown/);
    }
  });
});
