#version 300 es
// A quad over the part of the view the volume can cover (uRect: x0, y0, x1, y1 in the view's clip
// space), and each corner's texture coordinate: the map is affine, so interpolating it is exact
// and no fragment multiplies a matrix.
uniform vec4 uRect;
uniform mat4 uClipToTexture;
out vec3 vTexture;
out vec2 vClip;

void main() {
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));
  vClip = mix(uRect.xy, uRect.zw, corner);
  vTexture = (uClipToTexture * vec4(vClip, 0.0, 1.0)).xyz;
  gl_Position = vec4(vClip, 0.0, 1.0);
}
