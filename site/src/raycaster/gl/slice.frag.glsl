#version 300 es
// A slice view resampled from the raycaster's own volume texture (no second copy): each pixel's
// texture coordinate comes from uClipToTexture (a plane through the crosshair, square millimetre
// pixels), or, for the all-slices montage, from its tile. Codes are recombined exactly as the
// raycaster does, then mapped through the window (normalised sample values for black and white).
precision highp float;
precision highp sampler3D;

uniform sampler3D uVolume;      // R8 (8-bit codes) or RG8 (16-bit codes as high, low bytes)
uniform bool uSixteenBit;
uniform bool uNearest;          // the nearest voxel's exact code, else trilinear
uniform mat4 uClipToTexture;
uniform vec2 uWindow;           // normalised sample values drawn black and white
uniform vec2 uOrigin;           // the view's lower-left corner in window pixels
uniform vec2 uViewport;         // the view's size in pixels
uniform ivec3 uMontage;         // columns, rows, slices (slices 0: a plane, not the montage)
uniform vec2 uFlip;             // montage: 1 mirrors a tile's x or y
uniform bool uRaw;              // write the code itself (R high byte, G low byte) instead of grey
out vec4 outColor;

vec2 texel(vec3 t) {
  if (uNearest) {
    ivec3 size = textureSize(uVolume, 0);
    return texelFetch(uVolume, clamp(ivec3(floor(t * vec3(size))), ivec3(0), size - 1), 0).rg;
  }
  return textureLod(uVolume, t, 0.0).rg;
}

void main() {
  vec2 uv = (gl_FragCoord.xy - uOrigin) / uViewport;
  vec3 t;
  if (uMontage.z > 0) {
    vec2 grid = uv * vec2(uMontage.xy);
    int column = min(int(grid.x), uMontage.x - 1);
    int row = uMontage.y - 1 - min(int(grid.y), uMontage.y - 1);
    int k = row * uMontage.x + column;
    if (k >= uMontage.z) {
      outColor = vec4(0.0, 0.0, 0.0, 1.0);
      return;
    }
    vec2 local = fract(grid);
    t = vec3(mix(local, 1.0 - local, uFlip), (float(k) + 0.5) / float(uMontage.z));
  } else {
    t = (uClipToTexture * vec4(uv * 2.0 - 1.0, 0.0, 1.0)).xyz;
  }
  if (any(lessThan(t, vec3(0.0))) || any(greaterThan(t, vec3(1.0)))) {
    outColor = vec4(0.0, 0.0, 0.0, 1.0);
    return;
  }
  vec2 c = texel(t);
  if (uRaw) {
    if (!uSixteenBit || uNearest) {
      outColor = vec4(c, 0.0, 1.0);
      return;
    }
    // A filtered 16-bit code split into bytes again (to within the filter's precision).
    float code = floor(dot(c, vec2(65280.0, 255.0)) + 0.5);
    outColor = vec4(floor(code / 256.0) / 255.0, mod(code, 256.0) / 255.0, 0.0, 1.0);
    return;
  }
  float s = uSixteenBit ? dot(c, vec2(65280.0, 255.0) / 65535.0) : c.r;
  float grey = clamp((s - uWindow.x) / max(uWindow.y - uWindow.x, 1e-9), 0.0, 1.0);
  outColor = vec4(grey, grey, grey, 1.0);
}
