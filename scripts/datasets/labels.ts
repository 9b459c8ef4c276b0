/**
 * A dataset's segmentations from the command line: stored beside its montage (R2 under
 * `<prefix>/labels/<id>/`, a row in D1 with its audit row), listed, and removed (objects first).
 */
import { randomBytes } from 'node:crypto';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { MontageManifest } from '../../contracts/montage';
import { segmentationFiles, segmentationPrefix, SEGMENTATION_ID, type SegmentationManifest } from '../../contracts/segmentation';
import { InputError } from '../../converter/errors';
import { auditStatement, type Statement, type Store } from '../lib/store';
import { convertLabelsFor, type LabelFiles } from '../make-montage/convert';

/** A segmentation as listed. */
export interface StoredSegmentation {
  id: string;
  title: string;
  segments: number;
  created_at: number;
}

/** Checks a segmentation's title as the table's CHECK constraint will. */
export function checkLabelTitle(title: string): string {
  const trimmed = title.trim();
  if (!trimmed || trimmed.length > 200) throw new InputError('a segmentation title must be 1 to 200 characters');
  return trimmed;
}

/** A new segmentation id (24 hex digits: its folder's name too). */
export const newSegmentationId = (): string => randomBytes(12).toString('hex');

/**
 * Puts a segmentation folder's files (pages and manifest.json) under the dataset's prefix, and
 * returns the statements that register it (the row, its audit row): run them in the batch that
 * registers anything else, so that no row points at missing pages. Returns the keys it uploaded,
 * to remove again should the batch fail.
 */
export async function uploadSegmentation(
  store: Store,
  dataset: { id: string; object_prefix: string },
  folder: string,
  manifest: SegmentationManifest,
  title: string,
  uploaded: string[],
): Promise<Statement[]> {
  const id = newSegmentationId();
  const prefix = segmentationPrefix(dataset.object_prefix, id);
  for (const file of segmentationFiles(manifest)) {
    const key = `${prefix}/${file}`;
    await store.putObject(key, readFileSync(join(folder, file)), file.endsWith('.png') ? 'image/png' : 'application/json');
    uploaded.push(key);
  }
  return [
    [
      'INSERT INTO segmentations (id, dataset_id, title, manifest, created_at) VALUES (?, ?, ?, ?, ?)',
      [id, dataset.id, title, JSON.stringify(manifest), Date.now()],
    ],
    auditStatement(store, 'segmentation.add', dataset.id, { segmentation: id, title, segments: manifest.segments.length }, 'cli'),
  ];
}

async function datasetRow(store: Store, id: string): Promise<{ id: string; object_prefix: string; manifest: string }> {
  const [row] = await store.query<{ id: string; object_prefix: string; manifest: string }>(
    'SELECT id, object_prefix, manifest FROM datasets WHERE id = ?',
    [id],
  );
  if (!row) throw new InputError(`no dataset with id ${id}`);
  return row;
}

/**
 * Adds a segmentation to a stored dataset: the label map converted against the study given again
 * (its geometry must be the stored one), uploaded, then registered. A title the dataset already
 * has is refused before anything is uploaded.
 */
export async function addLabels(
  store: Store,
  datasetId: string,
  labels: LabelFiles,
  grid: string,
  title: string,
): Promise<{ id: string; manifest: SegmentationManifest }> {
  const name = checkLabelTitle(title);
  const row = await datasetRow(store, datasetId);
  const taken = await store.query('SELECT 1 FROM segmentations WHERE dataset_id = ? AND title = ?', [datasetId, name]);
  if (taken.length) throw new InputError(`the dataset already has a segmentation called ${JSON.stringify(name)}`);
  const work = mkdtempSync(join(tmpdir(), 'tessera-labels-'));
  const uploaded: string[] = [];
  try {
    const manifest = await convertLabelsFor(JSON.parse(row.manifest) as MontageManifest, labels, grid, work);
    const statements = await uploadSegmentation(store, row, work, manifest, name, uploaded);
    await store.batch(statements);
    return { id: (statements[0]![1] as string[])[0]!, manifest };
  } catch (err) {
    await store.deleteObjects(uploaded).catch(() => undefined);
    throw err;
  } finally {
    rmSync(work, { recursive: true, force: true });
  }
}

/** A dataset's segmentations, oldest first. */
export async function listLabels(store: Store, datasetId: string): Promise<StoredSegmentation[]> {
  await datasetRow(store, datasetId);
  const rows = await store.query<{ id: string; title: string; manifest: string; created_at: number }>(
    'SELECT id, title, manifest, created_at FROM segmentations WHERE dataset_id = ? ORDER BY created_at, id',
    [datasetId],
  );
  return rows.map((r) => ({
    id: r.id,
    title: r.title,
    segments: (JSON.parse(r.manifest) as SegmentationManifest).segments.length,
    created_at: r.created_at,
  }));
}

/** The R2 keys of every segmentation of a dataset (what removing the dataset deletes with it). */
export async function segmentationKeys(store: Store, dataset: { id: string; object_prefix: string }): Promise<string[]> {
  const rows = await store.query<{ id: string; manifest: string }>('SELECT id, manifest FROM segmentations WHERE dataset_id = ?', [
    dataset.id,
  ]);
  return rows.flatMap((r) =>
    segmentationFiles(JSON.parse(r.manifest) as SegmentationManifest).map((f) => `${segmentationPrefix(dataset.object_prefix, r.id)}/${f}`),
  );
}

/** Removes one segmentation: its objects first, then its row with an audit row. */
export async function removeLabels(store: Store, datasetId: string, segmentationId: string): Promise<{ objects: number }> {
  if (!SEGMENTATION_ID.test(segmentationId)) throw new InputError(`${segmentationId} is not a segmentation id (24 hex digits)`);
  const row = await datasetRow(store, datasetId);
  const [seg] = await store.query<{ title: string; manifest: string }>(
    'SELECT title, manifest FROM segmentations WHERE dataset_id = ? AND id = ?',
    [datasetId, segmentationId],
  );
  if (!seg) throw new InputError(`dataset ${datasetId} has no segmentation ${segmentationId}`);
  const prefix = segmentationPrefix(row.object_prefix, segmentationId);
  const keys = segmentationFiles(JSON.parse(seg.manifest) as SegmentationManifest).map((f) => `${prefix}/${f}`);
  await store.deleteObjects(keys);
  await store.batch([
    ['DELETE FROM segmentations WHERE id = ?', [segmentationId]],
    auditStatement(store, 'segmentation.remove', datasetId, { segmentation: segmentationId, title: seg.title }, 'cli'),
  ]);
  return { objects: keys.length };
}
