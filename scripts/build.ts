// `npm run build`: the static site into site/dist and the Worker's Env type, as deploys need them.
import { buildSite, generateWorkerTypes } from './lib/local-setup';

await buildSite();
await generateWorkerTypes();
console.log('[tessera] built site/dist and worker/worker-configuration.d.ts');
