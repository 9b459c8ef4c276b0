// The volume's texels, for the raycaster and the slice views alike (program.ts puts this where a
// shader says #include "volume.glsl"). A volume is one 3D texture, or SLABS of them along z that
// share one slice at each border (limits.ts planSlabs): a trilinear fetch near a border then reads
// the same two slices, with the same weights, as it would from one texture, so no seam shows.
#ifndef SLABS
#define SLABS 1
#endif
uniform sampler3D uVolume;      // R8 (8-bit codes) or RG8 (16-bit codes: low byte in R, high in G); slab 0
#if SLABS > 1
uniform sampler3D uVolume1;
#endif
#if SLABS > 2
uniform sampler3D uVolume2;
#endif
#if SLABS > 3
uniform sampler3D uVolume3;
#endif
uniform vec4 uSlabFirst;        // each slab's first slice (slab k's last is slab k + 1's first)
uniform vec4 uSlabCount;        // each slab's slices
uniform ivec3 uVolumeDims;      // the whole volume's voxels

// A 16-bit code from its texel's bytes: the low byte in R, the high one in G, as the codes' own
// (little-endian) bytes are uploaded, with no conversion (gl/textures.ts uploadCodes).
const vec2 CODE_OF_BYTES = vec2(255.0, 65280.0);

// The texel at texture coordinates t of the whole volume (0..1 per axis), trilinear, clamped to the
// edge as one texture would be.
vec4 volumeTexel(vec3 t) {
#if SLABS == 1
  return textureLod(uVolume, t, 0.0);
#else
  // Voxel-centre coordinate along z, clamped as CLAMP_TO_EDGE does.
  float w = clamp(t.z * float(uVolumeDims.z) - 0.5, 0.0, float(uVolumeDims.z - 1));
  vec4 local = (w - uSlabFirst + 0.5) / uSlabCount;
  if (w <= uSlabFirst.y) return textureLod(uVolume, vec3(t.xy, local.x), 0.0);
#if SLABS == 2
  return textureLod(uVolume1, vec3(t.xy, local.y), 0.0);
#else
  if (w <= uSlabFirst.z) return textureLod(uVolume1, vec3(t.xy, local.y), 0.0);
#if SLABS == 3
  return textureLod(uVolume2, vec3(t.xy, local.z), 0.0);
#else
  if (w <= uSlabFirst.w) return textureLod(uVolume2, vec3(t.xy, local.z), 0.0);
  return textureLod(uVolume3, vec3(t.xy, local.w), 0.0);
#endif
#endif
#endif
}

// The texel of the voxel holding texture coordinates t (no filtering).
vec4 volumeTexelNearest(vec3 t) {
  ivec3 v = clamp(ivec3(t * vec3(uVolumeDims)), ivec3(0), uVolumeDims - 1);
#if SLABS == 1
  return texelFetch(uVolume, v, 0);
#else
  ivec4 first = ivec4(uSlabFirst);
  if (v.z <= first.y) return texelFetch(uVolume, v, 0);
#if SLABS == 2
  return texelFetch(uVolume1, ivec3(v.xy, v.z - first.y), 0);
#else
  if (v.z <= first.z) return texelFetch(uVolume1, ivec3(v.xy, v.z - first.y), 0);
#if SLABS == 3
  return texelFetch(uVolume2, ivec3(v.xy, v.z - first.z), 0);
#else
  if (v.z <= first.w) return texelFetch(uVolume2, ivec3(v.xy, v.z - first.z), 0);
  return texelFetch(uVolume3, ivec3(v.xy, v.z - first.w), 0);
#endif
#endif
#endif
}
