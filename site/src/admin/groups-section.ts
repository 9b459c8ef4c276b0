import type { GroupsAnswer, PatientGroup } from '../../../contracts/api/groups';
import type { z } from 'zod';
import { api } from '../ui/api';
import { byId, cell, el } from '../ui/dom';
import type { AdminContext } from './context';

/** The most members the form offers (the contract's limit). */
const MAX_MEMBERS = 20;

/**
 * Patient groups: datasets the admin links as one patient's, each with the admin's label and
 * study date (the converter keeps nothing identifying, so the link is the admin's statement).
 * The list with a way to end a group, and a form of member rows (dataset, label, date).
 */
export function mountGroups(ctx: AdminContext): () => void {
  const table = byId('groups-table');
  const form = byId<HTMLFormElement>('group-form');
  const rows = byId('group-members');
  let groups: PatientGroup[] = [];

  const memberRow = (n: number) => {
    const dataset = el('select', {}, { 'aria-label': `Dataset of member ${n}` });
    dataset.append(new Option('Choose a dataset', ''), ...ctx.datasets.map((d) => new Option(d.title, d.id)));
    const label = el('input', { type: 'text', maxLength: 80, placeholder: 'CT 2025-03' }, { 'aria-label': `Label of member ${n}` });
    const date = el('input', { type: 'date' }, { 'aria-label': `Study date of member ${n}` });
    return el('div', { className: 'group-member' }, {}, dataset, label, date);
  };
  const resetForm = () => rows.replaceChildren(memberRow(1), memberRow(2));
  byId('group-add-member').addEventListener('click', () => {
    if (rows.children.length < MAX_MEMBERS) rows.append(memberRow(rows.children.length + 1));
  });
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    const members = [...rows.querySelectorAll('.group-member')]
      .map((row) => {
        const [dataset, label, date] = row.querySelectorAll<HTMLInputElement | HTMLSelectElement>('select, input');
        return { datasetId: dataset!.value, label: label!.value.trim(), date: date!.value };
      })
      .filter((m) => m.datasetId || m.label || m.date);
    const button = form.querySelector('button[type=submit]') as HTMLButtonElement;
    button.disabled = true;
    const ok = await ctx.act(async () => {
      await api('POST', '/api/admin/groups', { members });
      return `Linked as one patient: ${members.map((m) => m.label).join(', ')}.`;
    });
    button.disabled = false;
    if (ok) {
      resetForm();
      await load();
    }
  });

  const draw = () => {
    const body = table.querySelector('tbody')!;
    body.replaceChildren(
      ...groups.map((g) => {
        const remove = el(
          'button',
          { type: 'button', textContent: 'Unlink' },
          { 'aria-label': `Unlink the group of ${g.members.map((m) => m.label).join(', ')}` },
        );
        remove.addEventListener('click', async () => {
          if (
            await ctx.act(
              async () => (await api('DELETE', `/api/admin/groups/${encodeURIComponent(g.id)}`), 'The datasets are no longer linked.'),
            )
          )
            await load();
        });
        return el(
          'tr',
          {},
          {},
          cell(g.members.map((m) => `${m.label} (${m.date}): ${m.title}`).join(' · ') || 'No datasets left'),
          cell(remove),
        );
      }),
    );
    if (!groups.length) body.replaceChildren(el('tr', {}, {}, cell('No patient groups yet.')));
  };
  const load = async () => {
    groups = (await api<z.infer<typeof GroupsAnswer>>('GET', '/api/admin/groups')).groups;
    draw();
  };
  let offered = '';
  return () => {
    // The datasets changed (or came first): the form offers them anew, and the list follows; its
    // failure is said in the table, not over another section's message on the status line.
    const ids = ctx.datasets.map((d) => `${d.id}:${d.title}`).join();
    if (ids !== offered) [offered] = [ids, resetForm()];
    load().catch(() => table.querySelector('tbody')!.replaceChildren(el('tr', {}, {}, cell('The patient groups could not be loaded.'))));
  };
}
