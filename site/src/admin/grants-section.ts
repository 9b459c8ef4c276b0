import { api } from '../ui/api';
import type { AdminContext } from './context';
import { byId, cell, el } from '../ui/dom';
import { grantMatrix } from './model';

/** The users × datasets matrix: each checkbox grants or revokes at once. */
export function mountGrants(ctx: AdminContext): () => void {
  const table = byId('grants-table');
  return () => {
    const head = table.querySelector('thead tr')!;
    head.replaceChildren(
      el('th', { scope: 'col', textContent: 'User' }),
      ...ctx.datasets.map((d) => el('th', { scope: 'col', textContent: d.title })),
    );
    const rows = grantMatrix(ctx.users, ctx.datasets, ctx.grants);
    table.querySelector('tbody')!.replaceChildren(
      ...rows.map(({ user, cells }) =>
        el(
          'tr',
          {},
          {},
          el('th', { scope: 'row', textContent: `${user.username} (${user.role})` }),
          ...cells.map(({ datasetId, granted }) => {
            const title = ctx.datasets.find((d) => d.id === datasetId)!.title;
            const box = el('input', { type: 'checkbox', checked: granted }, { 'aria-label': `${title} for ${user.username}` });
            box.addEventListener('change', async () => {
              const grant = box.checked;
              box.disabled = true;
              const ok = await ctx.act(async () => {
                await api(grant ? 'POST' : 'DELETE', '/api/admin/grants', { userId: user.id, datasetId });
                return grant ? `${user.username} may now open ${title}.` : `${user.username} may no longer open ${title}.`;
              });
              if (!ok) box.checked = !grant;
              else
                ctx.grants = grant
                  ? [...ctx.grants, { userId: user.id, datasetId, username: user.username, title, grantedAt: Date.now() }]
                  : ctx.grants.filter((g) => !(g.userId === user.id && g.datasetId === datasetId));
              box.disabled = false;
            });
            return cell(box);
          }),
        ),
      ),
    );
    if (!rows.length || !ctx.datasets.length)
      table
        .querySelector('tbody')!
        .replaceChildren(el('tr', {}, {}, cell(ctx.datasets.length ? 'No users other than admins yet.' : 'No datasets yet.')));
  };
}
