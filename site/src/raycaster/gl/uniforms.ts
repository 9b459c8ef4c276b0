import type { UniformValue } from '../shader-inputs';

/** Sets every uniform a frame plan names that the program has (the others it optimised away). */
export function applyUniforms(
  gl: WebGL2RenderingContext,
  locations: Map<string, WebGLUniformLocation>,
  uniforms: Record<string, UniformValue>,
): void {
  for (const [name, u] of Object.entries(uniforms)) {
    const l = locations.get(name);
    if (!l) continue;
    switch (u.kind) {
      case '1i':
        gl.uniform1i(l, u.value);
        break;
      case '1f':
        gl.uniform1f(l, u.value);
        break;
      case '2f':
        gl.uniform2f(l, u.value[0], u.value[1]);
        break;
      case '3f':
        gl.uniform3f(l, u.value[0], u.value[1], u.value[2]);
        break;
      case '4f':
        gl.uniform4f(l, u.value[0], u.value[1], u.value[2], u.value[3]);
        break;
      case '3i':
        gl.uniform3i(l, u.value[0], u.value[1], u.value[2]);
        break;
      case 'mat4':
        gl.uniformMatrix4fv(l, false, u.value);
        break;
    }
  }
}
