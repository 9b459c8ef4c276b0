import type { TransferFunction } from './transfer-function';

/**
 * The standard volume-rendering presets of 3D Slicer (shared/docs/presets.md), scalar positions in
 * physical units (HU for CT). MR intensities have no absolute scale, so the MR preset is authored
 * on 0..1024 and placed relative to the volume's own range (placeRelative).
 */
export interface Preset {
  name: string;
  tf: TransferFunction;
  lighting: { enabled: boolean; ambient: number; diffuse: number; specular: number; shininess: number };
  /** True when the positions are relative (MR): see placeRelative. */
  relative?: boolean;
}

const points = (opacity: Array<[number, number]>, colour: Array<[number, number, number, number]>): TransferFunction => {
  const values = [...new Set([...opacity.map(([v]) => v), ...colour.map(([v]) => v)])].sort((a, b) => a - b);
  const lerp = (table: number[][], v: number, channels: number[]) => {
    const i = table.findIndex((row) => row[0]! >= v);
    if (i <= 0) return channels.map((c) => table[i === 0 ? 0 : table.length - 1]![c]!);
    const a = table[i - 1]!;
    const b = table[i]!;
    const f = (v - a[0]!) / (b[0]! - a[0]!);
    return channels.map((c) => a[c]! + (b[c]! - a[c]!) * f);
  };
  return values.map((v) => {
    const [a] = lerp(opacity, v, [1]);
    const [r, g, b] = lerp(colour, v, [1, 2, 3]);
    return { value: v, r: r!, g: g!, b: b!, a: a! };
  });
};

const CT_LIGHT = { enabled: true, ambient: 0.1, diffuse: 0.9, specular: 0.2, shininess: 10 };

export const PRESETS: Preset[] = [
  {
    name: 'CT-AAA',
    tf: points(
      [
        [-3024, 0],
        [143.556, 0],
        [166.222, 0.686275],
        [214.389, 0.696078],
        [419.736, 0.833333],
        [3071, 0.803922],
      ],
      [
        [-3024, 0, 0, 0],
        [143.556, 0.615686, 0.356863, 0.184314],
        [166.222, 0.882353, 0.603922, 0.290196],
        [214.389, 1, 1, 1],
        [419.736, 1, 0.937033, 0.954531],
        [3071, 0.827451, 0.658824, 1],
      ],
    ),
    lighting: CT_LIGHT,
  },
  {
    name: 'CT-Bone',
    tf: points(
      [
        [-3024, 0],
        [-16.4458, 0],
        [641.385, 0.715686],
        [3071, 0.705882],
      ],
      [
        [-3024, 0, 0, 0],
        [-16.4458, 0.729412, 0.254902, 0.301961],
        [641.385, 0.905882, 0.815686, 0.552941],
        [3071, 1, 1, 1],
      ],
    ),
    lighting: CT_LIGHT,
  },
  {
    name: 'CT-Muscle',
    tf: points(
      [
        [-3024, 0],
        [-155.407, 0],
        [217.641, 0.676471],
        [419.736, 0.833333],
        [3071, 0.803922],
      ],
      [
        [-3024, 0, 0, 0],
        [-155.407, 0.54902, 0.25098, 0.14902],
        [217.641, 0.882353, 0.603922, 0.290196],
        [419.736, 1, 0.937033, 0.954531],
        [3071, 0.827451, 0.658824, 1],
      ],
    ),
    lighting: CT_LIGHT,
  },
  {
    name: 'CT-Soft-Tissue',
    tf: points(
      [
        [-2048, 0],
        [-167.01, 0],
        [-160, 1],
        [240, 1],
        [3661, 1],
      ],
      [
        [-2048, 0, 0, 0],
        [-167.01, 0, 0, 0],
        [-160, 0.0556356, 0.0556356, 0.0556356],
        [240, 1, 1, 1],
        [3661, 1, 1, 1],
      ],
    ),
    lighting: { enabled: false, ambient: 0.2, diffuse: 1, specular: 0, shininess: 1 },
  },
  {
    name: 'MR-Default',
    tf: points(
      [
        [0, 0],
        [20, 0],
        [40, 0.15],
        [120, 0.3],
        [220, 0.375],
        [1024, 0.5],
      ],
      [
        [0, 0, 0, 0],
        [20, 0.168627, 0, 0],
        [40, 0.403922, 0.145098, 0.0784314],
        [120, 0.780392, 0.607843, 0.380392],
        [220, 0.847059, 0.835294, 0.788235],
        [1024, 1, 1, 1],
      ],
    ),
    lighting: { enabled: true, ambient: 0.2, diffuse: 1, specular: 0, shininess: 1 },
    relative: true,
  },
];

/**
 * Places a relative (MR) preset on a volume: its 0..1024 axis is stretched over the volume's
 * range from the 1st to the 99.5th percentile of the histogram.
 */
export function placeRelative(tf: TransferFunction, histogram: { min: number; max: number; counts: number[] }): TransferFunction {
  const total = histogram.counts.reduce((a, b) => a + b, 0);
  const width = (histogram.max - histogram.min) / histogram.counts.length;
  const at = (fraction: number) => {
    let seen = 0;
    for (const [bin, count] of histogram.counts.entries()) {
      seen += count;
      if (seen >= fraction * total) return histogram.min + (bin + 1) * width;
    }
    return histogram.max;
  };
  const lo = at(0.01);
  const hi = at(0.995);
  return tf.map((p) => ({ ...p, value: lo + ((hi - lo) * p.value) / 1024 }));
}
