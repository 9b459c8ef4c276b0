#version 300 es
// A slice view resampled from the raycaster's own volume texture (no second copy): a plane through
// the crosshair at square millimetre pixels, or (MONTAGE) every stored slice tiled. Codes are
// recombined exactly as the raycaster does, then mapped through the window (normalised sample
// values drawn black and white). The switches are compile-time, as in the raycaster.
#ifndef MONTAGE
#define MONTAGE false       // the all-slices montage, else a plane (vTexture)
#endif
#ifndef SIXTEEN_BIT
#define SIXTEEN_BIT false   // RG8 texels holding the high and low bytes of 16-bit codes
#endif
#ifndef NEAREST
#define NEAREST false       // the nearest voxel's exact code, else trilinear
#endif
#ifndef RAW
#define RAW false           // write the code itself (R high byte, G low byte) instead of grey: tests
#endif
#ifndef THICK
#define THICK 0             // a thick slice: 1 maximum, 2 minimum, 3 mean of the samples along the normal
#endif
#ifndef LABELS
#define LABELS false        // a segmentation over the grey (uLabels, uLabelColours)
#endif
#ifndef LABEL_OUTLINE
#define LABEL_OUTLINE false // only each segment's edge in the view, else filled
#endif
precision highp float;
precision highp sampler3D;

#include "volume.glsl"
#include "labels.glsl"
uniform vec2 uWindow;           // normalised sample values drawn black and white
uniform ivec3 uMontage;         // columns, rows, slices
uniform vec2 uFlip;             // montage: 1 mirrors a tile's x or y
uniform vec3 uThickStep;        // thick slice: one sample step along the plane's normal, in texture space
uniform int uThickHalf;         // thick slice: samples each side of the plane
uniform float uLabelOpacity;    // how much a shown segment's colour covers the grey
in vec3 vTexture;
in vec2 vClip;
out vec4 outColor;

vec2 texel(vec3 t) {
  return NEAREST ? volumeTexelNearest(t).rg : volumeTexel(t).rg;
}

float sampleValue(vec2 c) {
  return SIXTEEN_BIT ? dot(c, CODE_OF_BYTES / 65535.0) : c.r;
}

bool outside(vec3 t) {
  return any(lessThan(t, vec3(0.0))) || any(greaterThan(t, vec3(1.0)));
}

// The samples of a thick slice through t (those inside the volume), combined as THICK says.
float thickValue(vec3 t) {
  float best = THICK == 2 ? 2.0 : -1.0;
  float sum = 0.0;
  float n = 0.0;
  for (int k = -uThickHalf; k <= uThickHalf; k++) {
    vec3 tk = t + float(k) * uThickStep;
    if (outside(tk)) continue;
    float v = sampleValue(texel(tk));
    best = THICK == 2 ? min(best, v) : max(best, v);
    sum += v;
    n += 1.0;
  }
  return THICK == 3 ? sum / max(n, 1.0) : best;
}

// The segment code of the voxel holding t (0 outside the volume: no segment).
int labelAt(vec3 t) {
  return outside(t) ? 0 : labelCode(t);
}

// The grey with the segment at t over it: filled, or (outline) only where a neighbouring pixel of
// the view (dx, dy: one pixel's step in texture space) holds another code.
vec3 withLabels(vec3 grey, vec3 t, vec3 dx, vec3 dy) {
  int code = labelAt(t);
  if (code == 0) return grey;
  vec4 c = labelColour(code);
  if (LABEL_OUTLINE) {
    bool edge = labelAt(t + dx) != code || labelAt(t - dx) != code || labelAt(t + dy) != code || labelAt(t - dy) != code;
    if (!edge) return grey;
  }
  return mix(grey, c.rgb, c.a * uLabelOpacity);
}

void main() {
  vec3 t = vTexture;
  if (MONTAGE) {
    vec2 grid = (vClip * 0.5 + 0.5) * vec2(uMontage.xy);
    int column = min(int(grid.x), uMontage.x - 1);
    int row = uMontage.y - 1 - min(int(grid.y), uMontage.y - 1);
    int k = row * uMontage.x + column;
    if (k >= uMontage.z) {
      outColor = vec4(0.0, 0.0, 0.0, 1.0);
      return;
    }
    vec2 local = fract(grid);
    t = vec3(mix(local, 1.0 - local, uFlip), (float(k) + 0.5) / float(uMontage.z));
  }
  // One pixel's step in texture space, for outlines (taken before any branch, where derivatives are defined).
  vec3 dx = LABEL_OUTLINE ? dFdx(t) : vec3(0.0);
  vec3 dy = LABEL_OUTLINE ? dFdy(t) : vec3(0.0);
  if (outside(t)) {
    outColor = vec4(0.0, 0.0, 0.0, 1.0);
    return;
  }
  if (THICK != 0) {
    float v = thickValue(t);
    if (RAW) {
      // The combined value as a code again (exact for the maximum and minimum of nearest codes).
      float code = floor(v * (SIXTEEN_BIT ? 65535.0 : 255.0) + 0.5);
      outColor = SIXTEEN_BIT ? vec4(floor(code / 256.0) / 255.0, mod(code, 256.0) / 255.0, 0.0, 1.0) : vec4(code / 255.0, 0.0, 0.0, 1.0);
      return;
    }
    float g = clamp((v - uWindow.x) / max(uWindow.y - uWindow.x, 1e-9), 0.0, 1.0);
    outColor = vec4(LABELS ? withLabels(vec3(g), t, dx, dy) : vec3(g), 1.0);
    return;
  }
  vec2 c = texel(t);
  if (RAW) {
    if (!SIXTEEN_BIT || NEAREST) {
      // The code's bytes, high in R and low in G (the texel holds them the other way round).
      outColor = vec4(SIXTEEN_BIT ? c.gr : c, 0.0, 1.0);
    } else {
      // A filtered 16-bit code split into bytes again (to within the filter's precision).
      float code = floor(dot(c, CODE_OF_BYTES) + 0.5);
      outColor = vec4(floor(code / 256.0) / 255.0, mod(code, 256.0) / 255.0, 0.0, 1.0);
    }
    return;
  }
  float s = sampleValue(c);
  float grey = clamp((s - uWindow.x) / max(uWindow.y - uWindow.x, 1e-9), 0.0, 1.0);
  outColor = vec4(LABELS ? withLabels(vec3(grey), t, dx, dy) : vec3(grey), 1.0);
}
