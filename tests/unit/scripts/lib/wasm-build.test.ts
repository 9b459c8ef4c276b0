import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { fromRoot } from '../../../../scripts/lib/paths';
import { assembleWat, WASM_MODULES, wasmModuleText } from '../../../../scripts/lib/wasm-build';

describe('the site’s WebAssembly', () => {
  for (const { wat, module, name } of WASM_MODULES)
    it(`${module} holds what ${wat} assembles to now (npm run build:wasm after an edit)`, async () => {
      const bytes = await assembleWat(wat);
      expect(WebAssembly.validate(bytes)).toBe(true);
      expect(readFileSync(fromRoot(module), 'utf8')).toBe(wasmModuleText(bytes, wat, name));
    });

  it('refuses text that does not assemble, naming the file and line', async () => {
    await expect(assembleWat('tests/unit/scripts/lib/fixtures/broken.wat')).rejects.toThrow(/broken\.wat:2/);
  });
});
