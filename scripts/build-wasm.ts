// `npm run build:wasm`: assembles the site's WebAssembly text (.wat) into the generated modules beside it.
import { writeFileSync } from 'node:fs';
import { defineCli, runCli } from './lib/cli';
import { fromRoot } from './lib/paths';
import { assembleWat, WASM_MODULES, wasmModuleText } from './lib/wasm-build';

const spec = defineCli({
  name: 'build:wasm',
  usage: 'usage: npm run build:wasm\n  writes each .wasm.ts from its .wat (scripts/lib/wasm-build.ts)',
  options: {},
});

runCli(spec, async () => {
  for (const { wat, module, name } of WASM_MODULES) {
    const bytes = await assembleWat(wat);
    writeFileSync(fromRoot(module), wasmModuleText(bytes, wat, name));
    console.log(`${module}: ${bytes.length} bytes from ${wat}`);
  }
});
