/**
 * A module of the site's WebAssembly (a .wasm.ts module's base64, scripts/lib/wasm-build.ts),
 * compiled synchronously the first time it is asked for (each is a few KB: Chromium allows 4 KB on
 * a main thread) and kept; null where this browser cannot run it (no WebAssembly, or not the
 * features it uses, or a policy that forbids compiling), so the caller decodes in JavaScript.
 */
export function wasmModule(base64: string): () => WebAssembly.Module | null {
  let compiled: WebAssembly.Module | null | undefined;
  return () => {
    if (compiled !== undefined) return compiled;
    try {
      const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
      compiled = typeof WebAssembly === 'object' && WebAssembly.validate(bytes) ? new WebAssembly.Module(bytes) : null;
    } catch {
      compiled = null;
    }
    return compiled;
  };
}
