// npm run dataset:add -- <input> --title T [--description D] [--series N|UID] [--bits 8|16] [--max-dim N] [--modality M] [--remote] [--env E] [--as NAME]
// npm run dataset:remove -- <id> [--remote] [--env E]
// npm run dataset:list -- [--remote] [--env E]
import { defineCli, integerOption, parseCommandLine, runCli, UsageError } from '../lib/cli';
import { localStore, operatorOf, remoteStore, type Store } from '../lib/store';
import { addDataset, listDatasets, removeDataset } from './ingest';

const DATASET = defineCli({
  name: 'dataset',
  usage: `usage: dataset:add -- <input> --title T [--description D] [--series N|UID] [--bits 8|16] [--max-dim N] [--modality M] [--remote] [--env E]
       dataset:remove -- <id> [--remote] [--env E]
       dataset:list -- [--remote] [--env E]
  add converts a study (as make-montage does), uploads its objects under a random key, then registers it
  --remote works on the Cloudflare account through wrangler (CLOUDFLARE_API_TOKEN set); --env picks the environment (production)`,
  options: {
    title: { type: 'string' },
    description: { type: 'string' },
    bits: { type: 'string' },
    'max-dim': { type: 'string' },
    modality: { type: 'string' },
    series: { type: 'string' },
    remote: { type: 'boolean', default: false },
    env: { type: 'string' },
    // Who runs this: the audit rows' actor (default: the operating-system user at this host).
    as: { type: 'string' },
  },
});

async function main(args: string[]): Promise<void> {
  const [command, ...argv] = args;
  const { values, positionals } = parseCommandLine(DATASET, argv);
  if (command !== 'add' && command !== 'remove' && command !== 'list') throw new UsageError('name a command: add, remove or list');
  const store: Store = values.remote
    ? remoteStore(values.env ?? 'production', operatorOf(values.as))
    : localStore(undefined, operatorOf(values.as));
  try {
    if (command === 'add') {
      if (positionals.length !== 1 || !values.title) throw new UsageError('add needs one input and --title');
      if (values.bits !== undefined && values.bits !== '8' && values.bits !== '16') throw new UsageError('--bits must be 8 or 16');
      const maxDim = integerOption('max-dim', values['max-dim'], 1);
      const added = await addDataset(
        store,
        positionals[0]!,
        { title: values.title, ...(values.description !== undefined ? { description: values.description } : {}) },
        {
          ...(values.bits ? { bits: values.bits === '8' ? 8 : 16 } : {}),
          ...(maxDim !== undefined ? { maxDim } : {}),
          ...(values.modality ? { modality: values.modality } : {}),
          ...(values.series ? { series: values.series } : {}),
        },
      );
      for (const note of added.notes) console.log(`note: ${note}`);
      console.log(`added dataset ${added.id} (${added.manifest.dims.join('×')}, ${added.manifest.pages.length} page(s)) to ${store.where}`);
    } else if (command === 'remove') {
      if (positionals.length !== 1) throw new UsageError('remove needs one dataset id');
      const { objects } = await removeDataset(store, positionals[0]!);
      console.log(`removed dataset ${positionals[0]} and its ${objects} objects from ${store.where}`);
    } else {
      for (const d of await listDatasets(store)) console.log(`${d.id}  ${d.modality.padEnd(3)}  ${d.title}`);
    }
  } finally {
    await store.close();
  }
}

runCli(DATASET, main);
