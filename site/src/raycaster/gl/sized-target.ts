/** A framebuffer rendering into one texture, remade whenever a different size is asked for. */
export interface SizedTarget {
  /** The framebuffer and its texture at this size (the same ones while the size stays). */
  at(width: number, height: number): { framebuffer: WebGLFramebuffer; texture: WebGLTexture };
  bytes(): number;
  dispose(): void;
}

/**
 * `colour`: an RGBA8 texture (the reduced-resolution frames); `depth`: a DEPTH_COMPONENT32F one
 * with no colour buffer (the entry pass). Both are sampled NEAREST, 4 bytes a pixel.
 */
export function createSizedTarget(gl: WebGL2RenderingContext, kind: 'colour' | 'depth'): SizedTarget {
  let current: { framebuffer: WebGLFramebuffer; texture: WebGLTexture; width: number; height: number } | null = null;
  const release = () => {
    if (!current) return;
    gl.deleteFramebuffer(current.framebuffer);
    gl.deleteTexture(current.texture);
    current = null;
  };
  return {
    at(width, height) {
      if (current && current.width === width && current.height === height) return current;
      release();
      const texture = gl.createTexture();
      const framebuffer = gl.createFramebuffer();
      if (!texture || !framebuffer) throw new Error('could not create a render target (context lost?)');
      gl.bindTexture(gl.TEXTURE_2D, texture);
      gl.texStorage2D(gl.TEXTURE_2D, 1, kind === 'depth' ? gl.DEPTH_COMPONENT32F : gl.RGBA8, width, height);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, kind === 'depth' ? gl.DEPTH_ATTACHMENT : gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, texture, 0);
      if (kind === 'depth') {
        gl.drawBuffers([gl.NONE]);
        gl.readBuffer(gl.NONE);
      }
      current = { framebuffer, texture, width, height };
      return current;
    },
    bytes: () => (current ? current.width * current.height * 4 : 0),
    dispose: release,
  };
}
