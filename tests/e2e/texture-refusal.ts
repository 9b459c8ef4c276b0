import type { Page } from '@playwright/test';

/** What the page's WebGL was asked for: the depths of the 3D textures refused and of those granted. */
export interface TextureAsks {
  refused: number[];
  granted: number[];
}

/**
 * Makes the page's WebGL refuse, as a device out of memory does (no storage, then OUT_OF_MEMORY
 * from getError), the first 3D texture `depth` slices deep; every other texture is granted.
 */
export async function refuseFirstVolumeTexture(page: Page, depth: number): Promise<void> {
  await page.addInitScript((refusedDepth) => {
    const proto = WebGL2RenderingContext.prototype;
    const storage = proto.texStorage3D;
    const getError = proto.getError;
    const asks: TextureAsks = { refused: [], granted: [] };
    (window as unknown as { textureAsks: TextureAsks }).textureAsks = asks;
    const pending = new WeakSet<WebGL2RenderingContext>();
    proto.texStorage3D = function (this: WebGL2RenderingContext, target, levels, format, width, height, d) {
      if (d === refusedDepth && asks.refused.length === 0) {
        asks.refused.push(d);
        pending.add(this);
        return;
      }
      asks.granted.push(d);
      storage.call(this, target, levels, format, width, height, d);
    };
    proto.getError = function (this: WebGL2RenderingContext) {
      if (!pending.has(this)) return getError.call(this);
      pending.delete(this);
      return this.OUT_OF_MEMORY;
    };
  }, depth);
}

/** The page's record of them (refuseFirstVolumeTexture). */
export function textureAsks(page: Page): Promise<TextureAsks> {
  return page.evaluate(() => (window as unknown as { textureAsks: TextureAsks }).textureAsks);
}
