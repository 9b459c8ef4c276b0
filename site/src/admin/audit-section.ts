import type { z } from 'zod';
import type { AuditEntry, AuditPageAnswer } from '../../../contracts/api/admin';
import { api } from '../ui/api';
import type { AdminContext } from './context';
import { byId, cell, el } from '../ui/dom';
import { when } from './format';
import { actorName, auditQuery, type AuditFilterForm } from './model';

const PAGE = 50;

/** The audit log: the filter form, pages of 50 newest first (older and newer), and the CSV of the filter. */
export function mountAudit(ctx: AdminContext): { load: () => Promise<void> } {
  const form = byId<HTMLFormElement>('audit-form');
  const body = byId('audit-table').querySelector('tbody')!;
  const csv = byId<HTMLAnchorElement>('audit-csv');
  const older = byId<HTMLButtonElement>('audit-older');
  const newer = byId<HTMLButtonElement>('audit-newer');
  const seenActions = new Set<string>();
  // The cursors of the pages shown so far: the last is this page's, null for the newest.
  let cursors: Array<number | null> = [null];
  let next: number | null = null;

  const filter = (): AuditFilterForm => {
    const data = new FormData(form);
    const text = (name: keyof AuditFilterForm) => String(data.get(name) ?? '');
    return {
      actor: text('actor'),
      action: text('action'),
      target: text('target'),
      outcome: text('outcome'),
      from: text('from'),
      to: text('to'),
    };
  };

  const draw = (entries: AuditEntry[]) => {
    for (const e of entries) seenActions.add(e.action);
    byId('audit-actions').replaceChildren(...[...seenActions].sort().map((a) => el('option', { value: a })));
    byId('audit-actors').replaceChildren(...ctx.users.map((u) => el('option', { value: u.username })));
    body.replaceChildren(
      ...(entries.length
        ? entries.map((e) =>
            el(
              'tr',
              {},
              {},
              cell(when(e.at)),
              cell(actorName(e.actorId, ctx.users)),
              cell(e.action),
              cell(e.target),
              cell(e.outcome),
              cell(el('code', { textContent: JSON.stringify(e.detail) })),
            ),
          )
        : [el('tr', {}, {}, cell('No entries match.'))]),
    );
  };

  const load = async () => {
    const f = filter();
    await ctx.act(async () => {
      const page = await api<z.infer<typeof AuditPageAnswer>>(
        'GET',
        `/api/admin/audit?${auditQuery(f, ctx.users, { limit: PAGE, before: cursors.at(-1) ?? null })}`,
      );
      next = page.next;
      draw(page.entries);
      older.disabled = next === null;
      newer.disabled = cursors.length < 2;
      byId('audit-page').textContent = `Page ${cursors.length}`;
      return `Audit log: ${page.entries.length} entr${page.entries.length === 1 ? 'y' : 'ies'} on page ${cursors.length}.`;
    });
    csv.href = `/api/admin/audit.csv?${auditQuery(f, ctx.users)}`;
  };

  form.addEventListener('submit', (event) => {
    event.preventDefault();
    cursors = [null];
    void load();
  });
  older.addEventListener('click', () => {
    if (next === null) return;
    cursors.push(next);
    void load();
  });
  newer.addEventListener('click', () => {
    if (cursors.length < 2) return;
    cursors.pop();
    void load();
  });
  return { load };
}
