import type { Defines, UniformValue } from '../shader-inputs';
import type { Rect } from '../slice-plan';
import { withIncludes } from './program';
import { createProgramCache } from './program-cache';
import { applyUniforms } from './uniforms';
import vertexSource from './slice.vert.glsl?raw';
import sliceSource from './slice.frag.glsl?raw';
import volumeSource from './volume.glsl?raw';
import labelsSource from './labels.glsl?raw';

const fragmentSource = withIncludes(sliceSource, { 'volume.glsl': volumeSource, 'labels.glsl': labelsSource });

/** The slice views' programs (one per variant): one draw per view into its rectangle of the drawing buffer. */
export interface SlicePass {
  /** Clears `view` to black, then draws the slice variant `defines` into `rect` (inside it); `bindVolume` binds the volume's textures from a unit on and sets the uniforms that say how it is held. */
  draw(
    bindVolume: (uniforms: Map<string, WebGLUniformLocation>, firstUnit: number) => void,
    defines: Defines,
    uniforms: Record<string, UniformValue>,
    view: Rect,
    rect: Rect,
  ): void;
  dispose(): void;
}

/** Variants kept compiled at most (montage or plane, 8- or 16-bit, nearest or trilinear, the tests' raw output, and the thick slices' three modes). */
const MAX_VARIANTS = 32;

export function createSlicePass(gl: WebGL2RenderingContext): SlicePass {
  const programs = createProgramCache(gl, vertexSource, fragmentSource, MAX_VARIANTS);
  const vao = gl.createVertexArray();
  return {
    draw(bindVolume, defines, uniforms, view, rect) {
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.enable(gl.SCISSOR_TEST);
      gl.scissor(view.x, view.y, view.width, view.height);
      gl.clearColor(0, 0, 0, 1);
      gl.clear(gl.COLOR_BUFFER_BIT);
      gl.disable(gl.SCISSOR_TEST);
      gl.viewport(rect.x, rect.y, rect.width, rect.height);
      const program = programs.get(defines);
      gl.useProgram(program.program);
      bindVolume(program.uniforms, 0);
      applyUniforms(gl, program.uniforms, uniforms);
      gl.bindVertexArray(vao);
      gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
      gl.bindVertexArray(null);
    },
    dispose() {
      programs.dispose();
      gl.deleteVertexArray(vao);
    },
  };
}
