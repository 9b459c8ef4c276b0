import { writeFile } from 'node:fs/promises';
import type { AstroIntegration } from 'astro';
import { defineConfig } from 'astro/config';
import { staticHeadersFile } from '../contracts/security-headers';

/** Writes `_headers` into the build, from the same table the Worker uses, so static pages get them too. */
function securityHeadersFile(): AstroIntegration {
  return {
    name: 'tessera-security-headers',
    hooks: {
      'astro:build:done': async ({ dir }) => {
        await writeFile(new URL('_headers', dir), staticHeadersFile());
      },
    },
  };
}

// Static output only; nothing is inlined, so the strict CSP (no inline script or style) holds.
export default defineConfig({
  output: 'static',
  outDir: './dist',
  build: { inlineStylesheets: 'never', assets: '_astro' },
  integrations: [securityHeadersFile()],
  devToolbar: { enabled: false },
  // Module workers (the converter worker loads its codecs on demand, which needs code splitting).
  vite: { build: { assetsInlineLimit: 0 }, worker: { format: 'es' } },
});
