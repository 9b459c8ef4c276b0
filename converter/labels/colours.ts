/**
 * Segment colours: a default palette of distinct colours, and DICOM's CIELab display colours
 * (PS3.3 C.10.7.1.1: L*, a*, b* scaled to 0..65535) converted to sRGB.
 */
export type Rgb = [number, number, number];

/** sRGB's transfer function, linear 0..1 to 0..255. */
const encode = (linear: number) => {
  const v = linear <= 0.0031308 ? 12.92 * linear : 1.055 * linear ** (1 / 2.4) - 0.055;
  return Math.round(Math.min(1, Math.max(0, v)) * 255);
};

/** CIE L*a*b* (D65 white, as DICOM states it) to sRGB bytes, out-of-gamut values clipped. */
export function labToRgb(l: number, a: number, b: number): Rgb {
  const fy = (l + 16) / 116;
  const fx = fy + a / 500;
  const fz = fy - b / 200;
  const inverse = (t: number) => (t > 6 / 29 ? t ** 3 : 3 * (6 / 29) ** 2 * (t - 4 / 29));
  // D65 reference white (CIE 1931 2°).
  const x = 0.95047 * inverse(fx);
  const y = 1.0 * inverse(fy);
  const z = 1.08883 * inverse(fz);
  return [
    encode(3.2404542 * x - 1.5371385 * y - 0.4985314 * z),
    encode(-0.969266 * x + 1.8760108 * y + 0.041556 * z),
    encode(0.0556434 * x - 0.2040259 * y + 1.0572252 * z),
  ];
}

/** A DICOM RecommendedDisplayCIELabValue (three unsigned 16-bit numbers) to sRGB bytes. */
export function dicomLabToRgb(value: readonly number[]): Rgb {
  const [l, a, b] = value as [number, number, number];
  return labToRgb((l / 65535) * 100, (a / 65535) * 255 - 128, (b / 65535) * 255 - 128);
}

/** HSV (hue in degrees) to sRGB bytes. */
function hsv(h: number, s: number, v: number): Rgb {
  const f = (n: number) => {
    const k = (n + h / 60) % 6;
    return Math.round((v - v * s * Math.max(0, Math.min(k, 4 - k, 1))) * 255);
  };
  return [f(5), f(3), f(1)];
}

/**
 * The default colour of the k-th segment (0-based): hues a golden angle apart, so neighbouring
 * codes differ strongly, cycling through three saturation and value levels.
 */
export function paletteColour(k: number): Rgb {
  const hue = (k * 137.508) % 360;
  const level = Math.floor(k / 12) % 3;
  return hsv(hue, [0.75, 0.55, 0.9][level]!, [0.95, 0.8, 0.7][level]!);
}
