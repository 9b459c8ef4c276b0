import { mat4 } from 'gl-matrix';
import { createProgram, uniformLocations } from './program';
import { createSizedTarget } from './sized-target';
import vertexSource from './entry.vert.glsl?raw';
import fragmentSource from './entry.frag.glsl?raw';

/**
 * The depth of the nearest occupied brick per pixel: the faces between occupied and empty bricks
 * rasterised into a depth texture, which the raycaster reads to start each ray there (and to
 * leave rays that meet no occupied brick at once). Rasterisation finds that entry exactly and
 * cheaply, where the ray would otherwise step through the air before it.
 */
export interface EntryPass {
  /** The faces as texture-space triangles (occupancy.ts occupiedFaces). */
  setFaces(triangles: Float32Array): void;
  readonly triangles: number;
  /** Draws the faces for this camera into a width×height depth texture (1 where no face) and returns it. */
  draw(objectToClip: mat4, extentOS: number[], width: number, height: number): WebGLTexture;
  bytes(): number;
  dispose(): void;
}

export function createEntryPass(gl: WebGL2RenderingContext): EntryPass {
  const program = createProgram(gl, vertexSource, fragmentSource);
  const uniforms = uniformLocations(gl, program);
  const vao = gl.createVertexArray();
  const buffer = gl.createBuffer();
  gl.bindVertexArray(vao);
  gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
  const position = gl.getAttribLocation(program, 'aPositionTS');
  gl.enableVertexAttribArray(position);
  gl.vertexAttribPointer(position, 3, gl.FLOAT, false, 0, 0);
  gl.bindVertexArray(null);
  let vertices = 0;
  const target = createSizedTarget(gl, 'depth');

  return {
    get triangles() {
      return vertices / 3;
    },
    setFaces(triangles) {
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
      gl.bufferData(gl.ARRAY_BUFFER, triangles, gl.STATIC_DRAW);
      vertices = triangles.length / 3;
    },
    draw(objectToClip, extentOS, width, height) {
      const t = target.at(width, height);
      gl.bindFramebuffer(gl.FRAMEBUFFER, t.framebuffer);
      gl.viewport(0, 0, width, height);
      gl.clearDepth(1);
      gl.clear(gl.DEPTH_BUFFER_BIT);
      gl.useProgram(program);
      gl.uniformMatrix4fv(uniforms.get('uObjectToClip')!, false, objectToClip as Float32Array);
      gl.uniform3fv(uniforms.get('uExtentOS')!, extentOS);
      gl.enable(gl.DEPTH_TEST);
      gl.depthFunc(gl.LESS);
      // Only the faces turned towards the eye can be nearest. Their winding is counter-clockwise
      // from outside in object space; a transform that mirrors space reverses it on screen.
      gl.enable(gl.CULL_FACE);
      gl.cullFace(gl.BACK);
      gl.frontFace(mat4.determinant(objectToClip) < 0 ? gl.CCW : gl.CW);
      gl.bindVertexArray(vao);
      gl.drawArrays(gl.TRIANGLES, 0, vertices);
      gl.bindVertexArray(null);
      gl.disable(gl.CULL_FACE);
      gl.disable(gl.DEPTH_TEST);
      return t.texture;
    },
    bytes: () => target.bytes() + vertices * 12,
    dispose() {
      target.dispose();
      gl.deleteBuffer(buffer);
      gl.deleteVertexArray(vao);
      gl.deleteProgram(program);
    },
  };
}
