import type { UniformValue } from '../frame-plan';
import type { Rect } from '../slice-plan';
import { createProgram, uniformLocations } from './program';
import { applyUniforms } from './uniforms';
import vertexSource from './slice.vert.glsl?raw';
import fragmentSource from './slice.frag.glsl?raw';

/** The slice views' program: one draw per view into its rectangle of the drawing buffer. */
export interface SlicePass {
  /** Clears `view` to black, then draws the slice into `rect` (inside it) from `volume`. */
  draw(volume: WebGLTexture, uniforms: Record<string, UniformValue>, view: Rect, rect: Rect): void;
  dispose(): void;
}

export function createSlicePass(gl: WebGL2RenderingContext): SlicePass {
  const program = createProgram(gl, vertexSource, fragmentSource);
  const locations = uniformLocations(gl, program);
  const vao = gl.createVertexArray();
  return {
    draw(volume, uniforms, view, rect) {
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.enable(gl.SCISSOR_TEST);
      gl.scissor(view.x, view.y, view.width, view.height);
      gl.clearColor(0, 0, 0, 1);
      gl.clear(gl.COLOR_BUFFER_BIT);
      gl.disable(gl.SCISSOR_TEST);
      gl.viewport(rect.x, rect.y, rect.width, rect.height);
      gl.useProgram(program);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_3D, volume);
      const sampler = locations.get('uVolume');
      if (sampler) gl.uniform1i(sampler, 0);
      applyUniforms(gl, locations, uniforms);
      gl.bindVertexArray(vao);
      gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
      gl.bindVertexArray(null);
    },
    dispose() {
      gl.deleteProgram(program);
      gl.deleteVertexArray(vao);
    },
  };
}
