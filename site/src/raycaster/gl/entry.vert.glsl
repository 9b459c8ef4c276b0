#version 300 es
// The faces between occupied and empty bricks (occupancy.ts occupiedFaces), in texture space.
in vec3 aPositionTS;
uniform mat4 uObjectToClip;
uniform vec3 uExtentOS;

void main() {
  gl_Position = uObjectToClip * vec4(aPositionTS * uExtentOS, 1.0);
}
