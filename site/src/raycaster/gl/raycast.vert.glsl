#version 300 es
// A quad over the screen rectangle the volume can cover (uRect: x0, y0, x1, y1 in NDC; the whole
// viewport when unbounded). Pixels outside stay cleared; each fragment inside builds its own ray
// from its window position, so the rectangle never changes a ray.
uniform vec4 uRect;

void main() {
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));
  gl_Position = vec4(mix(uRect.xy, uRect.zw, corner), 0.0, 1.0);
}
