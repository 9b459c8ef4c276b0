import { describe, expect, it } from 'vitest';
import { INFLATE_WASM } from '../../../site/src/raycaster/inflate.wasm';
import { wasmModule } from '../../../site/src/raycaster/wasm-module';

describe('wasmModule (the site’s WebAssembly, compiled once)', () => {
  it('compiles a module the first time it is asked for, and gives the same one after', () => {
    const module = wasmModule(INFLATE_WASM);
    const first = module();
    expect(first).toBeInstanceOf(WebAssembly.Module);
    expect(module()).toBe(first);
    expect(WebAssembly.Module.exports(first!).map((e) => e.name)).toContain('run');
  });

  it('is null for bytes that are no module, and for text that is no base64', () => {
    expect(wasmModule(btoa('not a module'))()).toBeNull();
    expect(wasmModule('%%% not base64 %%%')()).toBeNull();
  });
});
