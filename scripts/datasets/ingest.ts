import { randomBytes, randomUUID } from 'node:crypto';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { montageFiles, type MontageManifest } from '../../contracts/montage';
import { convert, type ConvertOptions, type LabelFiles } from '../make-montage/convert';
import { labelFolder } from '../../converter/core';
import { checkLabelTitle, segmentationKeys, uploadSegmentation } from './labels';
import { InputError } from '../../converter/errors';
import type { InputSource } from '../../converter/source';
import { auditStatement, type Statement, type Store } from '../lib/store';

export interface DatasetInfo {
  title: string;
  description?: string;
}

export interface AddedDataset {
  id: string;
  objectPrefix: string;
  manifest: MontageManifest;
  notes: string[];
}

/** Checks the title and description as the schema's CHECK constraints will. */
function checkInfo(info: DatasetInfo): void {
  if (!info.title.trim() || info.title.length > 200) throw new InputError('--title must be 1 to 200 characters');
  if ((info.description ?? '').length > 10000) throw new InputError('--description must be at most 10,000 characters');
}

/**
 * Converts an input, puts its pages and manifest in R2 under a random prefix (no name from the
 * input), then registers the dataset in D1. The row comes last, so a failed upload leaves no dataset
 * pointing at missing pages; the objects already uploaded are removed again.
 */
export async function addDataset(
  store: Store,
  input: string | InputSource,
  info: DatasetInfo,
  options: ConvertOptions = {},
  labels: Array<LabelFiles & { title: string }> = [],
): Promise<AddedDataset> {
  checkInfo(info);
  const titles = labels.map((l) => checkLabelTitle(l.title));
  if (new Set(titles).size !== titles.length) throw new InputError('two segmentations of one dataset need two titles');
  const work = mkdtempSync(join(tmpdir(), 'tessera-ingest-'));
  const uploaded: string[] = [];
  try {
    const out = join(work, 'montage');
    const { manifest, segmentations, notes } = await convert(input, out, options, labels);
    const id = randomUUID();
    const objectPrefix = `datasets/${randomBytes(12).toString('hex')}`;
    for (const name of montageFiles(manifest)) {
      const key = `${objectPrefix}/${name}`;
      await store.putObject(key, readFileSync(join(out, name)), name.endsWith('.png') ? 'image/png' : 'application/json');
      uploaded.push(key);
    }
    const layers: Statement[] = [];
    for (const [k, segmentation] of segmentations.entries()) {
      const folder = join(out, labelFolder(k));
      layers.push(...(await uploadSegmentation(store, { id, object_prefix: objectPrefix }, folder, segmentation, titles[k]!, uploaded)));
    }
    const now = Date.now();
    await store.batch([
      [
        'INSERT INTO datasets (id, title, description, modality, object_prefix, manifest, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?)',
        [id, info.title.trim(), info.description ?? '', manifest.modality, objectPrefix, JSON.stringify(manifest), now, now],
      ],
      auditStatement(store, 'dataset.add', id, { title: info.title.trim(), pages: manifest.pages.length }, 'cli'),
      ...layers,
    ]);
    return { id, objectPrefix, manifest, notes };
  } catch (err) {
    await store.deleteObjects(uploaded).catch(() => undefined);
    throw err;
  } finally {
    rmSync(work, { recursive: true, force: true });
  }
}

/**
 * Deletes a dataset: its objects first (in R2's chunks), then the row (feedback and grants cascade)
 * with its audit row, so a failure part-way leaves the row to remove again, never objects no row names.
 */
export async function removeDataset(store: Store, id: string): Promise<{ objects: number }> {
  const [row] = await store.query<{ object_prefix: string; manifest: string }>(
    'SELECT object_prefix, manifest FROM datasets WHERE id = ?',
    [id],
  );
  if (!row) throw new InputError(`no dataset with id ${id}`);
  const manifest = JSON.parse(row.manifest) as MontageManifest;
  const keys = [
    ...montageFiles(manifest).map((file) => `${row.object_prefix}/${file}`),
    ...(await segmentationKeys(store, { id, object_prefix: row.object_prefix })),
  ];
  await store.deleteObjects(keys);
  await store.batch([
    ['DELETE FROM datasets WHERE id = ?', [id]],
    auditStatement(store, 'dataset.remove', id, { objects: keys.length }, 'cli'),
  ]);
  return { objects: keys.length };
}

/** The datasets registered, oldest first. */
export function listDatasets(store: Store): Promise<Array<{ id: string; title: string; modality: string; created_at: number }>> {
  return store.query('SELECT id, title, modality, created_at FROM datasets ORDER BY created_at, id');
}
