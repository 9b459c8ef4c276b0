// A segmentation's codes and colours, for the slice views and the raycaster alike (program.ts puts
// this where a shader says #include "labels.glsl"). The codes lie on the volume's grid (one
// texture, uVolumeDims, folded along y by uLabelFold) and are never filtered; code c's colour is at
// (c mod 256, c / 256).
#ifndef LABEL16
#define LABEL16 false       // the codes are 16-bit (RG8 texels: high, low byte)
#endif
uniform highp sampler3D uLabels;
uniform highp sampler2D uLabelColours; // sRGB, alpha 1 when the segment is shown
uniform int uLabelFold;                 // slabs of z laid along y (label-fold.ts): 1 on the codes' own grid

// The code of the voxel holding texture coordinates t (inside the volume).
int labelCode(vec3 t) {
  ivec3 v = clamp(ivec3(t * vec3(uVolumeDims)), ivec3(0), uVolumeDims - 1);
  v = ivec3(v.x, v.y + uVolumeDims.y * (v.z % uLabelFold), v.z / uLabelFold);
  vec4 c = texelFetch(uLabels, v, 0);
  return LABEL16 ? int(c.r * 255.0 + 0.5) * 256 + int(c.g * 255.0 + 0.5) : int(c.r * 255.0 + 0.5);
}

vec4 labelColour(int code) {
  return texelFetch(uLabelColours, ivec2(code % 256, code / 256), 0);
}
