// npm run dataset:add -- <input> --title T [--description D] [--bits 8|16] [--max-dim N] [--remote] [--env E]
// npm run dataset:remove -- <id> [--remote] [--env E]
// npm run dataset:list -- [--remote] [--env E]
import { parseArgs } from 'node:util';
import { InputError } from '../make-montage/errors';
import { localStore, remoteStore, type Store } from '../lib/store';
import { addDataset, listDatasets, removeDataset } from './ingest';

async function main(): Promise<void> {
  const [command, ...argv] = process.argv.slice(2);
  const { values, positionals } = parseArgs({
    args: argv,
    allowPositionals: true,
    options: {
      title: { type: 'string' },
      description: { type: 'string' },
      bits: { type: 'string' },
      'max-dim': { type: 'string' },
      modality: { type: 'string' },
      remote: { type: 'boolean', default: false },
      env: { type: 'string' },
    },
  });
  const store: Store = values.remote ? remoteStore(values.env ?? 'production') : localStore();
  try {
    if (command === 'add') {
      if (positionals.length !== 1 || !values.title) throw new InputError('usage: dataset:add -- <input> --title T [--description D] [--remote]');
      const bits = values.bits === undefined ? undefined : values.bits === '8' ? 8 : values.bits === '16' ? 16 : NaN;
      if (Number.isNaN(bits)) throw new InputError('--bits must be 8 or 16');
      const maxDim = values['max-dim'] === undefined ? undefined : Number(values['max-dim']);
      const added = await addDataset(
        store,
        positionals[0]!,
        { title: values.title, ...(values.description !== undefined ? { description: values.description } : {}) },
        { ...(bits ? { bits: bits as 8 | 16 } : {}), ...(maxDim !== undefined ? { maxDim } : {}), ...(values.modality ? { modality: values.modality } : {}) },
      );
      for (const note of added.notes) console.log(`note: ${note}`);
      console.log(`added dataset ${added.id} (${added.manifest.dims.join('×')}, ${added.manifest.pages.length} page(s)) to ${store.where}`);
    } else if (command === 'remove') {
      if (positionals.length !== 1) throw new InputError('usage: dataset:remove -- <id> [--remote]');
      const { objects } = await removeDataset(store, positionals[0]!);
      console.log(`removed dataset ${positionals[0]} and its ${objects} objects from ${store.where}`);
    } else if (command === 'list') {
      for (const d of await listDatasets(store)) console.log(`${d.id}  ${d.modality.padEnd(3)}  ${d.title}`);
    } else {
      throw new InputError('usage: dataset <add|remove|list> ...');
    }
  } finally {
    await store.close();
  }
}

main().catch((err: unknown) => {
  console.error(`dataset: ${err instanceof InputError ? err.message : (err as Error).message.split('\n')[0]}`);
  process.exit(1);
});
