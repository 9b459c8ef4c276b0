// npm run dataset:add -- <input> --title T [--description D] [--series N|UID] [--bits 8|16] [--max-dim N] [--modality M] [--remote] [--env E] [--as NAME]
// npm run dataset:add -- --dicomweb URL --study UID [--series N|UID] --title T [...]
// npm run dataset:remove -- <id> [--remote] [--env E]
// npm run dataset:list -- [--remote] [--env E]
// npm run dataset:labels -- add <dataset-id> <labels> --grid STUDY --title T [--label-names F] | list <dataset-id> | remove <dataset-id> <segmentation-id>
import { defineCli, integerOption, parseCommandLine, runCli, UsageError } from '../lib/cli';
import { localStore, operatorOf, remoteStore, type Store } from '../lib/store';
import { addDataset, listDatasets, removeDataset } from './ingest';
import { addLabels, listLabels, removeLabels } from './labels';
import { dicomWebSource } from '../../converter/dicomweb/series';
import { dicomWebAuthFromEnv } from '../make-montage/node/credentials';

const DATASET = defineCli({
  name: 'dataset',
  usage: `usage: dataset:add -- <input> --title T [--description D] [--labels FILE [--label-names F] [--labels-title T]] [--series N|UID] [--bits 8|16] [--max-dim N] [--modality M] [--remote] [--env E]
       dataset:add -- --dicomweb URL --study UID [--series N|UID] --title T [options as above]   (credentials from DICOMWEB_TOKEN, or DICOMWEB_USER and DICOMWEB_PASSWORD)
       dataset:remove -- <id> [--remote] [--env E]
       dataset:list -- [--remote] [--env E]
       dataset:labels -- add <dataset-id> <labels> --grid STUDY --title T [--label-names F] [--remote] [--env E]
       dataset:labels -- list <dataset-id> | remove <dataset-id> <segmentation-id> [--remote] [--env E]
  add converts a study (as make-montage does), uploads its objects under a random key, then registers it;
      with --labels, a label map or DICOM SEG converted onto it as its first segmentation (titled --labels-title, default "Segmentation")
  labels add converts a label map or DICOM SEG for a stored dataset: STUDY is its source study again (the dataset keeps no UID),
      whose geometry must be the stored one; labels list and remove show and delete a dataset's segmentations
  --remote works on the Cloudflare account through wrangler (CLOUDFLARE_API_TOKEN set); --env picks the environment (production)`,
  options: {
    title: { type: 'string' },
    description: { type: 'string' },
    bits: { type: 'string' },
    'max-dim': { type: 'string' },
    modality: { type: 'string' },
    series: { type: 'string' },
    labels: { type: 'string' },
    'label-names': { type: 'string' },
    'labels-title': { type: 'string' },
    grid: { type: 'string' },
    dicomweb: { type: 'string' },
    study: { type: 'string' },
    remote: { type: 'boolean', default: false },
    env: { type: 'string' },
    // Who runs this: the audit rows' actor (default: the operating-system user at this host).
    as: { type: 'string' },
  },
});

async function main(args: string[]): Promise<void> {
  const [command, ...argv] = args;
  const { values, positionals } = parseCommandLine(DATASET, argv);
  if (command !== 'add' && command !== 'remove' && command !== 'list' && command !== 'labels')
    throw new UsageError('name a command: add, remove, list or labels');
  const names = values['label-names'];
  if (command !== 'labels' && values.grid !== undefined) throw new UsageError('--grid goes with dataset:labels add');
  if (names !== undefined && values.labels === undefined && command !== 'labels') throw new UsageError('--label-names goes with --labels');
  const store: Store = values.remote
    ? remoteStore(values.env ?? 'production', operatorOf(values.as))
    : localStore(undefined, operatorOf(values.as));
  try {
    if (command === 'add') {
      const remoteStudy = values.dicomweb !== undefined || values.study !== undefined;
      if (positionals.length !== (remoteStudy ? 0 : 1) || !values.title)
        throw new UsageError('add needs one input (or --dicomweb and --study) and --title');
      if (remoteStudy && (!values.dicomweb || !values.study || !/^[0-9]+(\.[0-9]+)+$/.test(values.study)))
        throw new UsageError('--dicomweb URL goes with --study UID (a study instance UID)');
      if (values.bits !== undefined && values.bits !== '8' && values.bits !== '16') throw new UsageError('--bits must be 8 or 16');
      const maxDim = integerOption('max-dim', values['max-dim'], 1);
      const remote = remoteStudy
        ? await dicomWebSource(
            { url: values.dicomweb!, study: values.study!, ...(values.series ? { series: values.series } : {}) },
            dicomWebAuthFromEnv(),
          )
        : null;
      const added = await addDataset(
        store,
        remote ? remote.source : positionals[0]!,
        { title: values.title, ...(values.description !== undefined ? { description: values.description } : {}) },
        {
          ...(values.bits ? { bits: values.bits === '8' ? 8 : 16 } : {}),
          ...(maxDim !== undefined ? { maxDim } : {}),
          ...(values.modality ? { modality: values.modality } : {}),
          ...(values.series && !remote ? { series: values.series } : {}),
        },
        values.labels !== undefined
          ? [{ labels: values.labels, title: values['labels-title'] ?? 'Segmentation', ...(names !== undefined ? { names } : {}) }]
          : [],
      );
      for (const note of [...(remote?.notes ?? []), ...added.notes]) console.log(`note: ${note}`);
      console.log(`added dataset ${added.id} (${added.manifest.dims.join('×')}, ${added.manifest.pages.length} page(s)) to ${store.where}`);
    } else if (command === 'remove') {
      if (positionals.length !== 1) throw new UsageError('remove needs one dataset id');
      const { objects } = await removeDataset(store, positionals[0]!);
      console.log(`removed dataset ${positionals[0]} and its ${objects} objects from ${store.where}`);
    } else if (command === 'labels') {
      await labelsCommand(store, positionals, values);
    } else {
      for (const d of await listDatasets(store)) console.log(`${d.id}  ${d.modality.padEnd(3)}  ${d.title}`);
    }
  } finally {
    await store.close();
  }
}

/** `dataset:labels -- add | list | remove`. */
async function labelsCommand(
  store: Store,
  positionals: string[],
  values: { grid?: string; title?: string; 'label-names'?: string },
): Promise<void> {
  const [sub, datasetId, third] = positionals;
  if (sub === 'add') {
    if (positionals.length !== 3 || !values.grid || !values.title)
      throw new UsageError('labels add needs <dataset-id> <labels>, --grid STUDY and --title T');
    const names = values['label-names'];
    const { id, manifest } = await addLabels(
      store,
      datasetId!,
      { labels: third!, ...(names !== undefined ? { names } : {}) },
      values.grid,
      values.title,
    );
    for (const note of manifest.notes) console.log(`note: ${note}`);
    console.log(`added segmentation ${id} (${manifest.segments.length} segment(s)) to dataset ${datasetId} in ${store.where}`);
  } else if (sub === 'list') {
    if (positionals.length !== 2) throw new UsageError('labels list needs one dataset id');
    for (const s of await listLabels(store, datasetId!)) console.log(`${s.id}  ${String(s.segments).padStart(5)} segment(s)  ${s.title}`);
  } else if (sub === 'remove') {
    if (positionals.length !== 3) throw new UsageError('labels remove needs a dataset id and a segmentation id');
    const { objects } = await removeLabels(store, datasetId!, third!);
    console.log(`removed segmentation ${third} and its ${objects} objects from ${store.where}`);
  } else throw new UsageError('name a labels command: add, list or remove');
}

runCli(DATASET, main);
