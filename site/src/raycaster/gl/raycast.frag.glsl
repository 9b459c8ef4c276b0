#version 300 es
// Single-pass raycaster over a 3D texture. Spaces: OS = object space in mm (box 0..uExtentOS
// along the voxel axes); TS = texture space (0..1). Colours are premultiplied by opacity.
//
// The switches the sample loop branches on are compile-time constants (program.ts compiles one
// variant per combination), so each variant's loop holds only its own work. These defaults are
// what a variant without its own line gets.
#ifndef MODE
#define MODE 0              // 0 composite, 1 MIP, 2 MinIP, 3 average
#endif
#ifndef PREINTEGRATED
#define PREINTEGRATED true  // pre-integrated classification, else post-classification
#endif
#ifndef SIXTEEN_BIT
#define SIXTEEN_BIT false   // RG8 texels holding the low and high bytes of 16-bit codes
#endif
#ifndef LIGHTING
#define LIGHTING false
#endif
#ifndef SKIPPING
#define SKIPPING false      // empty-space skipping over the brick grid
#endif
#ifndef SHININESS
#define SHININESS 0         // a whole specular exponent compiled in (0: pow with uLight.w)
#endif
#ifndef ENTRY
#define ENTRY false         // rays start at the nearest occupied brick (uEntry), composite only
#endif
#ifndef LABELS
#define LABELS false        // a segmentation classifies the samples it covers (composite only)
#endif
#ifndef GRADIENT_TEXTURE
#define GRADIENT_TEXTURE true // lighting gradients precomputed (uGradients), else central differences here
#endif
precision highp float;
precision highp sampler3D;

#include "volume.glsl"
#include "labels.glsl"
uniform sampler2D uPreint;      // TABLE x TABLE pre-integrated segments, x = front, y = back sample
uniform sampler2D uPost;        // TABLE x 1 post-classification (opacity-corrected for the step)
uniform sampler3D uGradients;   // RGBA8: unit gradient (xyz, 0..1 for -1..1) and relative magnitude
uniform vec3 uVoxelTS;          // one voxel along each axis, in texture space (central differences)
uniform vec3 uGradientScale;    // 1 / (2 * spacing in mm): central differences to physical gradients
uniform float uFlatGradient;    // a gradient shorter than this (per mm) counts as none
uniform sampler3D uBricks;      // per brick: 0 if it can show something, else bricks to the nearest such (/255)
uniform mat4 uClipToObject;
uniform vec3 uExtentOS;
uniform vec3 uClipMin;
uniform vec3 uClipMax;
uniform vec4 uPlaneTS;          // keep dot(normal, p_ts) <= distance; xyz = normal, w = distance
uniform bool uPlaneOn;
uniform float uStepMm;
uniform int uMaxSteps;
uniform bool uJitter;
uniform vec4 uLight;            // ambient, diffuse, specular, shininess
uniform float uEarlyTermination;
uniform vec2 uWindow;
uniform vec3 uBrickMm;         // brick size in mm
uniform vec3 uBrickScale;      // texture space to the brick texture's (the grid may overhang the volume)
uniform float uTableSize;
uniform vec2 uVisible;          // normalised values outside which the TF is fully transparent
uniform vec3 uOccupiedMin;      // texture-space box around every brick that can show something
uniform vec3 uOccupiedMax;      // (the whole volume when skipping is off)
uniform highp sampler2D uEntry; // per pixel, the depth of the nearest occupied brick face (1: none)
uniform float uEntryMarginMm;   // how far before that face the ray starts
uniform float uLabelAlpha;      // a shown segment's opacity per step
uniform float uLabelContext;    // how much of the transfer function's opacity stays elsewhere

uniform vec2 uViewport;         // the render target's size in pixels
uniform vec2 uOrigin;           // its lower-left corner in window pixels (a view inside a larger canvas)
out vec4 outColor;

// Set once per fragment, so samples multiply instead of divide, and copies of the uniforms the
// sample loop reads: SwiftShader (the CPU renderer of headless Chromium) loads a uniform again at
// every use, which cost about a tenth of a lit frame.
float tableScale;   // normalised value to table texture coordinate: s * scale + bias
float tableBias;
vec4 light;         // uLight
vec3 brickScale;    // uBrickScale
vec3 perBrickMm;    // 1 / uBrickMm
vec3 brickMm;       // uBrickMm

// Every fetch names level 0: the textures have one level, and implicit derivatives are undefined
// inside the loop's non-uniform control flow.
float sampleTS(vec3 posTS) {
  // Linear filtering is linear in each byte, so high and low recombine into the filtered code.
  if (SIXTEEN_BIT) return dot(volumeTexel(posTS).rg, CODE_OF_BYTES / 65535.0);
  return volumeTexel(posTS).r;
}

vec4 preintegrated(float front, float back) {
  return textureLod(uPreint, vec2(front, back) * tableScale + tableBias, 0.0);
}

vec4 postClassified(float s) {
  return textureLod(uPost, vec2(s * tableScale + tableBias, 0.5), 0.0);
}

// cosine^shininess. A whole exponent known at compile time becomes repeated squaring: its binary
// digits are constants, so the compiler folds the branches and keeps a few multiplications, where
// pow costs about a tenth of a lit frame in SwiftShader. (Written out: a loop, even of constant
// length, is not unrolled there and costs more than pow.)
float specularPower(float cosine) {
  if (SHININESS == 0) return pow(cosine, light.w);
  float result = 1.0;
  float power = cosine;
  if ((SHININESS & 1) != 0) result *= power;
  if (SHININESS >= 2) power *= power;
  if ((SHININESS & 2) != 0) result *= power;
  if (SHININESS >= 4) power *= power;
  if ((SHININESS & 4) != 0) result *= power;
  if (SHININESS >= 8) power *= power;
  if ((SHININESS & 8) != 0) result *= power;
  if (SHININESS >= 16) power *= power;
  if ((SHININESS & 16) != 0) result *= power;
  if (SHININESS >= 32) power *= power;
  if ((SHININESS & 32) != 0) result *= power;
  if (SHININESS >= 64) power *= power;
  if ((SHININESS & 64) != 0) result *= power;
  if (SHININESS >= 128) power *= power;
  if ((SHININESS & 128) != 0) result *= power;
  if (SHININESS >= 256) power *= power;
  if ((SHININESS & 256) != 0) result *= power;
  if (SHININESS >= 512) power *= power;
  if ((SHININESS & 512) != 0) result *= power;
  return result;
}

// Blinn-Phong with a headlight (light and view along the ray), from physical-space central
// differences: precomputed (gradients.ts), or taken here from six more samples of the codes, which
// costs no memory (trilinear interpolation is linear, so the differences of interpolated samples
// one voxel apart equal the interpolated differences at the voxels). Selects rather than an early
// return, which give the same result and cost less in SwiftShader.
vec4 shade(vec4 colour, vec3 posTS, vec3 rayDirOS) {
  vec3 normalOS;
  bool flatHere;
  if (GRADIENT_TEXTURE) {
    vec4 g = textureLod(uGradients, posTS, 0.0);
    normalOS = g.xyz * 2.0 - 1.0;
    // No gradient: ambient and full diffuse, no specular.
    flatHere = g.w < 0.5 / 255.0 || dot(normalOS, normalOS) < 1e-6;
  } else {
    vec3 d = uVoxelTS;
    normalOS = vec3(
      sampleTS(posTS + vec3(d.x, 0.0, 0.0)) - sampleTS(posTS - vec3(d.x, 0.0, 0.0)),
      sampleTS(posTS + vec3(0.0, d.y, 0.0)) - sampleTS(posTS - vec3(0.0, d.y, 0.0)),
      sampleTS(posTS + vec3(0.0, 0.0, d.z)) - sampleTS(posTS - vec3(0.0, 0.0, d.z))) * uGradientScale;
    flatHere = dot(normalOS, normalOS) < uFlatGradient * uFlatGradient;
  }
  float len2 = dot(normalOS, normalOS);
  float cosine = flatHere ? 1.0 : abs(dot(normalOS, rayDirOS)) * inversesqrt(max(len2, 1e-20));
  float specular = flatHere ? 0.0 : light.z * specularPower(cosine) * colour.a;
  return vec4(colour.rgb * (light.x + light.y * cosine) + specular, colour.a);
}

// The shown segment at a sample, premultiplied with its opacity per step (transparent where none is).
vec4 segmentAt(vec3 posTS) {
  int code = labelCode(posTS);
  vec4 colour = code == 0 ? vec4(0.0) : labelColour(code);
  return colour.a > 0.5 ? vec4(colour.rgb * uLabelAlpha, uLabelAlpha) : vec4(0.0);
}

// Entry and exit parameters of the ray through an object-space box.
vec2 slab(vec3 lo, vec3 hi, vec3 originOS, vec3 dirOS) {
  vec3 inv = 1.0 / dirOS;
  vec3 t0 = (lo - originOS) * inv;
  vec3 t1 = (hi - originOS) * inv;
  vec3 tMin = min(t0, t1);
  vec3 tMax = max(t0, t1);
  return vec2(max(max(tMin.x, tMin.y), max(tMin.z, 0.0)), min(min(tMax.x, tMax.y), tMax.z));
}

// Entry and exit along the ray within the box, the clip box and the clip plane.
bool clippedRange(vec3 originOS, vec3 dirOS, out float tNear, out float tFar) {
  vec2 range = slab(uClipMin * uExtentOS, uClipMax * uExtentOS, originOS, dirOS);
  tNear = range.x;
  tFar = range.y;
  if (uPlaneOn) {
    vec3 n = uPlaneTS.xyz / uExtentOS;
    float nd = dot(n, dirOS);
    float no = dot(n, originOS) - uPlaneTS.w;
    if (abs(nd) < 1e-12) {
      if (no > 0.0) return false;
    } else {
      float t = -no / nd;
      if (nd > 0.0) tFar = min(tFar, t); else tNear = max(tNear, t);
    }
  }
  return tNear < tFar;
}

// Bricks from posTS's brick to the nearest one that can show something (0: this one can).
float emptyBricks(vec3 posTS) {
  return floor(textureLod(uBricks, posTS * brickScale, 0.0).r * 255.0 + 0.5);
}

// Parameter where the ray leaves the cube of `reach` bricks on each side of posOS's brick.
float emptyExit(vec3 posOS, vec3 originOS, vec3 dirOS, vec3 perDirOS, float reach) {
  vec3 brick = floor(posOS * perBrickMm);
  vec3 lo = (brick - reach) * brickMm;
  vec3 far = lo + step(0.0, dirOS) * (2.0 * reach + 1.0) * brickMm;
  vec3 t = (far - originOS) * perDirOS;
  return min(min(t.x, t.y), t.z);
}

void main() {
  vec2 vNdc = (gl_FragCoord.xy - uOrigin) / uViewport * 2.0 - 1.0;
  vec3 toTS = 1.0 / uExtentOS;
  tableScale = (uTableSize - 1.0) / uTableSize;
  tableBias = 0.5 / uTableSize;
  light = uLight;
  brickScale = uBrickScale;
  brickMm = uBrickMm;
  perBrickMm = 1.0 / uBrickMm;
  vec4 nearOS = uClipToObject * vec4(vNdc, -1.0, 1.0);
  vec4 farOS = uClipToObject * vec4(vNdc, 1.0, 1.0);
  vec3 originOS = nearOS.xyz / nearOS.w;
  vec3 rayDirOS = normalize(farOS.xyz / farOS.w - originOS);
  // Samples are taken in texture space: position = originTS + t * dirTS, t in mm along the ray.
  vec3 originTS = originOS * toTS;
  vec3 dirTS = rayDirOS * toTS;
  float tNear;
  float tFar;
  if (!clippedRange(originOS, rayDirOS, tNear, tFar)) {
    outColor = vec4(0.0);
    return;
  }
  float jitter = uJitter ? fract(sin(dot(gl_FragCoord.xy, vec2(12.9898, 78.233))) * 43758.5453) : 0.0;
  float t = tNear + jitter * uStepMm;

  if (MODE != 0) {
    float acc = MODE == 2 ? 1e9 : (MODE == 1 ? -1e9 : 0.0);
    float count = 0.0;
    for (int i = 0; i < uMaxSteps && t <= tFar; i++, t += uStepMm) {
      float s = sampleTS(originTS + t * dirTS);
      acc = MODE == 1 ? max(acc, s) : (MODE == 2 ? min(acc, s) : acc + s);
      count += 1.0;
    }
    if (MODE == 3) acc /= max(count, 1.0);
    float grey = clamp((acc - uWindow.x) / (uWindow.y - uWindow.x), 0.0, 1.0);
    outColor = vec4(vec3(grey), 1.0);
    return;
  }

  // The uniforms the composite loop reads, as locals (see the globals above).
  float stepMm = uStepMm;
  float perStepMm = 1.0 / uStepMm;
  float earlyTermination = uEarlyTermination;
  vec2 visible = uVisible;
  int maxSteps = uMaxSteps;
  vec3 perDirOS = 1.0 / rayDirOS;

  // Nothing outside the occupied box can show: a ray that misses it is done, and one that hits it
  // starts at the last sample position before it and stops at the first one after it (the same
  // positions as without the box, so no pixel changes).
  vec2 occupied = slab(uOccupiedMin * uExtentOS, uOccupiedMax * uExtentOS, originOS, rayDirOS);
  // The nearest occupied brick along this pixel's ray, rasterised (gl/entry-pass.ts): a ray that
  // meets none is done, and one that does starts just before it (a margin for the rasteriser's
  // precision; half a voxel inside a face adjoining an empty brick nothing can show anyway).
  if (ENTRY) {
    float depth = texelFetch(uEntry, ivec2(gl_FragCoord.xy - uOrigin), 0).r;
    vec4 entryOS = uClipToObject * vec4(vNdc, depth * 2.0 - 1.0, 1.0);
    occupied.x = depth >= 1.0 ? tFar + 1.0 : max(occupied.x, dot(entryOS.xyz / entryOS.w - originOS, rayDirOS) - uEntryMarginMm);
  }
  if (occupied.x >= occupied.y || occupied.x > tFar || occupied.y < tNear) {
    outColor = vec4(0.0);
    return;
  }
  if (occupied.x > t) t += floor((occupied.x - t) / stepMm) * stepMm;
  tFar = min(tFar, occupied.y + stepMm);

  // Front-to-back compositing (the paper's Eq. 6) with early ray termination.
  vec4 acc = vec4(0.0);
  float occupiedUntil = -1.0;   // the ray is inside a brick known to be occupied until here
  float sPrev = sampleTS(originTS + t * dirTS);
  if (!PREINTEGRATED) {
    vec4 c = postClassified(sPrev);
    if (LABELS) {
      vec4 segment = segmentAt(originTS + t * dirTS);
      c = segment.a > 0.0 ? segment : c * uLabelContext;
    }
    if (c.a > 0.0 && LIGHTING) c = shade(c, originTS + t * dirTS, rayDirOS);
    acc = c;
  }
  // (Opacity only grows at a visible sample, so that is where early termination is checked.)
  // Samples left before tFar: the loop's one exit test (a jump below takes its samples off).
  int left = acc.a >= earlyTermination ? 0 : min(maxSteps, int(floor((tFar - t) * perStepMm)));
  for (; left > 0; left--) {
    float tNext = t + stepMm;
    vec3 pos = originTS + tNext * dirTS;
    float s = sampleTS(pos);
    // A segment entirely outside the visible range is transparent: no table fetch needed. (Real
    // branches, not selects: a GPU, or SwiftShader's lanes, then skip the fetches they guard.)
    bool hidden = PREINTEGRATED ? max(sPrev, s) < visible.x || min(sPrev, s) > visible.y : s < visible.x || s > visible.y;
    vec4 c = vec4(0.0);
    if (LABELS) {
      // A shown segment takes its own colour whatever its values; elsewhere the transfer
      // function's classification, faded to the context (premultiplied: both channels scale).
      vec4 segment = segmentAt(pos);
      if (segment.a > 0.0) c = segment;
      else if (!hidden && uLabelContext > 0.0) c = (PREINTEGRATED ? preintegrated(sPrev, s) : postClassified(s)) * uLabelContext;
      hidden = c.a == 0.0;
    }
    if (!hidden) {
      if (!LABELS) c = PREINTEGRATED ? preintegrated(sPrev, s) : postClassified(s);
      // (A segment of zero opacity has zero colour too: shading and blending it change nothing,
      // and doing so costs less than another branch.)
      if (LIGHTING) c = shade(c, pos, rayDirOS);
      acc += (1.0 - acc.a) * c;
      if (acc.a >= earlyTermination) break;
    }
    sPrev = s;
    t = tNext;
    // Empty-space skipping: no value is visible within `empty - 1` bricks around this one, so jump
    // to the last sample inside that cube and resume there; the segment leaving it is integrated.
    // Only a transparent segment can lie in an empty brick, so visible ones skip the lookup, and
    // inside a brick already found occupied the lookup waits until the ray leaves it.
    if (SKIPPING && c.a == 0.0 && t >= occupiedUntil) {
      // One exit computation for both cases: the cube's when empty, else this brick's.
      float empty = emptyBricks(pos);
      float exitT = emptyExit(originOS + t * rayDirOS, originOS, rayDirOS, perDirOS, max(empty - 1.0, 0.0));
      float k = empty >= 1.0 ? floor((exitT - t) * perStepMm) : 0.0;
      occupiedUntil = empty >= 1.0 ? occupiedUntil : exitT;
      if (k >= 1.0) {
        t += k * stepMm;
        left -= int(k);
        sPrev = sampleTS(originTS + t * dirTS);
      }
    }
  }
  outColor = acc;
}
