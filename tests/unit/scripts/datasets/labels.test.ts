import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { addDataset, removeDataset } from '../../../../scripts/datasets/ingest';
import { addLabels, listLabels, removeLabels } from '../../../../scripts/datasets/labels';
import { ctPhantom } from '../../../../scripts/datasets/phantom';
import { readSegmentationManifest } from '../../../../contracts/segmentation-schema';
import { niftiBytes } from '../../converter/fixtures';
import { useLocalStore } from '../local-store';

const local = useLocalStore('labels');
const dims: [number, number, number] = [24, 24, 16];
const spacing: [number, number, number] = [1.2, 1.2, 1.5];

/** A study (the CT phantom as NRRD) and a label map on its grid (a sphere and a slab). */
function inputs(name: string) {
  const study = join(local.folder, `${name}.nrrd`);
  writeFileSync(study, ctPhantom(dims, spacing));
  const data = Uint8Array.from({ length: 24 * 24 * 16 }, (_, n) => {
    const [x, y, z] = [n % 24, Math.floor(n / 24) % 24, Math.floor(n / 576)];
    return (x - 12) ** 2 + (y - 12) ** 2 + (z - 8) ** 2 < 25 ? 2 : z === 0 ? 9 : 0;
  });
  const labels = join(local.folder, `${name}-labels.nii`);
  // The phantom's grid: centred on the origin, RAS axes.
  const row = (a: number) => [...[0, 1, 2].map((c) => (c === a ? spacing[a]! : 0)), (-(dims[a]! - 1) * spacing[a]!) / 2];
  writeFileSync(labels, niftiBytes({ dims, datatype: 2, data, qform: null, sform: [row(0), row(1), row(2)] }));
  return { study, labels, sphere: data.filter((v) => v === 2).length };
}

const objectsUnder = async (prefix: string, files: string[]) =>
  Promise.all(files.map(async (f) => (await local.store().getObject(`${prefix}/${f}`)) !== null));

describe('segmentations from the command line', () => {
  it('dataset:add --labels stores the study with its segmentation; removing the dataset removes both', async () => {
    const { study, labels, sphere } = inputs('a');
    const added = await addDataset(local.store(), study, { title: 'With labels' }, { modality: 'CT' }, [{ labels, title: 'AI model v1' }]);
    const [listed] = await listLabels(local.store(), added.id);
    expect(listed).toMatchObject({ title: 'AI model v1', segments: 2 });
    const [row] = await local.store().query<{ manifest: string }>('SELECT manifest FROM segmentations WHERE id = ?', [listed!.id]);
    const manifest = readSegmentationManifest(JSON.parse(row!.manifest), added.manifest.dims);
    expect(manifest.notes).toEqual([]);
    expect(manifest.segments.find((s) => s.value === 2)).toMatchObject({
      voxels: sphere,
      volumeMl: expect.closeTo((sphere * 1.2 * 1.2 * 1.5) / 1000, 9),
    });
    const folder = `${added.objectPrefix}/labels/${listed!.id}`;
    expect(await objectsUnder(folder, ['page-000.png', 'manifest.json'])).toEqual([true, true]);
    const removed = await removeDataset(local.store(), added.id);
    expect(removed.objects).toBe(added.manifest.pages.length + 2 + 2);
    expect(await objectsUnder(folder, ['page-000.png', 'manifest.json'])).toEqual([false, false]);
    expect(await local.store().query('SELECT 1 FROM segmentations WHERE dataset_id = ?', [added.id])).toEqual([]);
  });

  it('dataset:labels add puts a further segmentation on a stored dataset, reduced as the dataset was; list and remove', async () => {
    const { study, labels } = inputs('b');
    const added = await addDataset(local.store(), study, { title: 'Reduced' }, { maxDim: 12 });
    expect(added.manifest.dims).toEqual([12, 12, 8]);
    const v1 = await addLabels(local.store(), added.id, { labels }, study, 'manual');
    expect(v1.manifest.dims).toEqual([12, 12, 8]);
    expect(v1.manifest.notes).toEqual(['labels reduced to 12×12×8 by the most frequent label']);
    await expect(addLabels(local.store(), added.id, { labels }, study, 'manual')).rejects.toThrow(
      /already has a segmentation called "manual"/,
    );
    const v2 = await addLabels(local.store(), added.id, { labels }, study, 'AI model v2');
    expect((await listLabels(local.store(), added.id)).map((s) => s.title)).toEqual(['manual', 'AI model v2']);
    const { objects } = await removeLabels(local.store(), added.id, v1.id);
    expect(objects).toBe(2);
    expect(await objectsUnder(`${added.objectPrefix}/labels/${v1.id}`, ['page-000.png', 'manifest.json'])).toEqual([false, false]);
    expect(await objectsUnder(`${added.objectPrefix}/labels/${v2.id}`, ['page-000.png', 'manifest.json'])).toEqual([true, true]);
    const actions = await local.store().query<{ action: string }>('SELECT action FROM audit_log WHERE target = ? ORDER BY seq', [added.id]);
    expect(actions.map((a) => a.action)).toEqual(['dataset.add', 'segmentation.add', 'segmentation.add', 'segmentation.remove']);
  });

  it('refuses a study that is not the stored one, and stores nothing', async () => {
    const { study, labels } = inputs('c');
    const added = await addDataset(local.store(), study, { title: 'Checked' });
    const other = join(local.folder, 'other.nrrd');
    writeFileSync(other, ctPhantom(dims, [1.0, 1.2, 1.5]));
    await expect(addLabels(local.store(), added.id, { labels }, other, 'wrong')).rejects.toThrow(/is not the stored dataset's/);
    const smaller = join(local.folder, 'smaller.nrrd');
    writeFileSync(smaller, ctPhantom([20, 24, 16], spacing));
    await expect(addLabels(local.store(), added.id, { labels }, smaller, 'wrong')).rejects.toThrow(/was not made from it/);
    expect(await listLabels(local.store(), added.id)).toEqual([]);
    await expect(removeLabels(local.store(), added.id, 'f'.repeat(24))).rejects.toThrow(/has no segmentation/);
    await expect(listLabels(local.store(), 'no-such-dataset')).rejects.toThrow(/no dataset with id/);
  });
});
