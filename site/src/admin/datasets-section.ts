import { api } from '../ui/api';
import { ask } from '../ui/ask';
import type { AdminContext, AdminDataset } from './context';
import { button, byId, cell, el } from '../ui/dom';
import { bytes } from './format';

function study(d: AdminDataset): string {
  const dims = d.dims ? `${d.dims.join(' × ')} voxels` : '';
  const spacing = d.spacing ? `${d.spacing.map((s) => s.toFixed(2)).join(' × ')} mm` : '';
  return [d.modality, dims, spacing, d.encoding === 'gray16' ? '16-bit' : d.encoding === 'gray8' ? '8-bit' : '']
    .filter(Boolean)
    .join(' · ');
}

function row(ctx: AdminContext, d: AdminDataset): HTMLTableRowElement {
  const path = `/api/admin/datasets/${encodeURIComponent(d.id)}`;
  const title = el('input', { value: d.title, maxLength: 200, required: true }, { 'aria-label': `Title of ${d.title}` });
  const description = el('textarea', { value: d.description, maxLength: 10000, rows: 2 }, { 'aria-label': `Description of ${d.title}` });
  const save = button('Save', `Save ${d.title}`, () =>
    ctx.act(
      async () => (
        await api('PATCH', path, { title: title.value.trim(), description: description.value }),
        await ctx.reload(),
        `${title.value.trim()} is saved.`
      ),
    ),
  );
  const remove = button('Remove', `Remove ${d.title}`, async () => {
    const typed = await ask({
      title: 'Remove this dataset',
      text: `${d.title}, its montage (${d.pages} page${d.pages === 1 ? '' : 's'}, ${bytes(d.bytes)}), its grants and all its feedback go for good. Type its title to confirm.`,
      label: 'Title of the dataset to remove',
      action: 'Remove the dataset',
      check: (value) => (value.trim() === d.title ? null : 'Type the title exactly as it is written.'),
    });
    if (typed === null) return;
    await ctx.act(async () => (await api('DELETE', path), await ctx.reload(), `${d.title} is removed.`));
  });
  const links = el(
    'p',
    {},
    {},
    el('a', { href: `/viewer/?id=${encodeURIComponent(d.id)}`, textContent: 'Open' }, { 'aria-label': `Open ${d.title}` }),
    ' · ',
    el(
      'a',
      { href: `/feedback/?id=${encodeURIComponent(d.id)}`, textContent: 'Feedback' },
      { 'aria-label': `Feedback of ${d.title} (moderate)` },
    ),
  );
  return el(
    'tr',
    {},
    { 'data-dataset': d.id },
    cell(title, description),
    cell(study(d)),
    cell(`${d.pages} page${d.pages === 1 ? '' : 's'}, ${bytes(d.bytes)}`),
    cell(el('div', { className: 'actions' }, {}, save, remove), links),
  );
}

/** The datasets table: edit title and description, open, moderate feedback, remove after typing the title. */
export function mountDatasets(ctx: AdminContext): () => void {
  const body = byId('datasets-table').querySelector('tbody')!;
  return () =>
    body.replaceChildren(...(ctx.datasets.length ? ctx.datasets.map((d) => row(ctx, d)) : [el('tr', {}, {}, cell('No datasets yet.'))]));
}
