import type { z } from 'zod';
import type { CreatedUserAnswer, InviteAnswer, OneTimePasswordAnswer, SessionsEndedAnswer } from '../../../contracts/api/admin';
import type { PublicUser, Role } from '../../../contracts/api/users';
import { api } from '../ui/api';
import { onSubmit } from '../ui/forms';
import type { AdminContext } from './context';
import { button, byId, cell, el } from '../ui/dom';
import { when } from './format';
import { matchUsers } from './model';

/** The link an invitation code opens: the home page, the code in the fragment (never sent to a server log). */
export const inviteLink = (code: string) => `${location.origin}/#invite=${code}`;

/** The roles, as contracts/api/users names them (not imported: the site loads no zod at run time). */
const ROLES = ['viewer', 'clinician', 'admin'] as const satisfies readonly Role[];

function state(u: PublicUser): string {
  return [
    u.disabled ? 'disabled' : 'enabled',
    u.mustChangePassword ? 'password not chosen yet' : '',
    u.role === 'admin' ? (u.totpEnabled ? 'second factor on' : 'second factor not set up') : '',
  ]
    .filter(Boolean)
    .join(', ');
}

function actions(ctx: AdminContext, u: PublicUser): HTMLElement {
  const path = `/api/admin/users/${encodeURIComponent(u.id)}`;
  const box = el('div', { className: 'actions' });
  const patch = (body: object, done: string) => ctx.act(async () => (await api('PATCH', path, body), await ctx.reload(), done));
  box.append(
    button(u.disabled ? 'Enable' : 'Disable', `${u.disabled ? 'Enable' : 'Disable'} ${u.username}`, () =>
      patch({ disabled: !u.disabled }, `${u.username} is ${u.disabled ? 'enabled' : 'disabled'}.`),
    ),
    button('Reset password', `Reset the password of ${u.username}`, () =>
      ctx.act(async () => {
        const { oneTimePassword } = await api<z.infer<typeof OneTimePasswordAnswer>>('POST', `${path}/password`);
        ctx.showSecret(
          `One-time password for ${u.username} (their sessions ended; they choose their own at the next sign-in):`,
          oneTimePassword,
        );
        await ctx.reload();
        return `The password of ${u.username} is reset.`;
      }),
    ),
    button('Invitation link', `Make an invitation link for ${u.username}`, () =>
      ctx.act(async () => {
        const { invite } = await api<z.infer<typeof InviteAnswer>>('POST', `${path}/invite`, { purpose: 'password' });
        ctx.showSecret(
          `Invitation link for ${u.username}, to choose a password (works once, until ${when(invite.expiresAt)}):`,
          inviteLink(invite.code),
        );
        return `An invitation link for ${u.username} is made.`;
      }),
    ),
    button('End sessions', `End the sessions of ${u.username}`, () =>
      ctx.act(async () => {
        const { ended } = await api<z.infer<typeof SessionsEndedAnswer>>('DELETE', `${path}/sessions`);
        return `${ended} session${ended === 1 ? '' : 's'} of ${u.username} ended.`;
      }),
    ),
  );
  if (u.totpEnabled) {
    box.append(
      button('Reset second factor', `Reset the second factor of ${u.username}`, () =>
        ctx.act(
          async () => (
            await api('POST', `${path}/totp-reset`),
            await ctx.reload(),
            `The second factor of ${u.username} is reset; they need an enrolment code to set it up again.`
          ),
        ),
      ),
    );
  } else if (u.role === 'admin') {
    box.append(
      button('Enrolment code', `Make a second-factor enrolment code for ${u.username}`, () =>
        ctx.act(async () => {
          const { invite } = await api<z.infer<typeof InviteAnswer>>('POST', `${path}/invite`, { purpose: 'totp' });
          ctx.showSecret(
            `Enrolment code for ${u.username}: they enter it after signing in, under "Set up two-factor sign-in" (works until ${when(invite.expiresAt)}):`,
            invite.code,
          );
          return `An enrolment code for ${u.username} is made.`;
        }),
      ),
    );
  }
  return box;
}

function roleSelect(ctx: AdminContext, u: PublicUser): HTMLSelectElement {
  const select = el(
    'select',
    {},
    { 'aria-label': `Role of ${u.username}` },
    ...ROLES.map((r) => el('option', { value: r, textContent: r, selected: r === u.role })),
  );
  select.addEventListener('change', async () => {
    const ok = await ctx.act(
      async () => (
        await api('PATCH', `/api/admin/users/${encodeURIComponent(u.id)}`, { role: select.value as Role }),
        `${u.username} is now ${select.value}; their sessions ended.`
      ),
    );
    await ctx.reload().catch(() => undefined);
    if (!ok) select.value = u.role;
  });
  return select;
}

/** The users table (filtered by the search box) and the add-user form. */
export function mountUsers(ctx: AdminContext): () => void {
  const search = byId<HTMLInputElement>('user-search');
  const body = byId('users-table').querySelector('tbody')!;
  const draw = () => {
    body.replaceChildren(
      ...matchUsers(ctx.users, search.value).map((u) =>
        el(
          'tr',
          {},
          { 'data-user': u.username },
          el('th', { scope: 'row', textContent: u.username }),
          cell(u.name, el('br'), el('span', { className: 'meta', textContent: u.email })),
          cell(roleSelect(ctx, u)),
          cell(state(u)),
          cell(actions(ctx, u)),
        ),
      ),
    );
  };
  search.addEventListener('input', draw);

  const form = byId<HTMLFormElement>('add-user-form');
  onSubmit(form, byId('add-user-error'), async (data) => {
    const text = (name: string) => String(data.get(name) ?? '').trim();
    const created = await api<z.infer<typeof CreatedUserAnswer>>('POST', '/api/admin/users', {
      username: text('username'),
      role: text('role'),
      name: text('name'),
      email: text('email'),
      phone: text('phone'),
      delivery: text('delivery') || 'password',
    });
    if (created.invite)
      ctx.showSecret(
        `Invitation link for ${created.user.username} (works once, until ${when(created.invite.expiresAt)}):`,
        inviteLink(created.invite.code),
      );
    else if (created.oneTimePassword)
      ctx.showSecret(
        `One-time password for ${created.user.username} (they choose their own at the first sign-in):`,
        created.oneTimePassword,
      );
    form.reset();
    byId('admin-status').textContent = `${created.user.username} is added as ${created.user.role}.`;
    await ctx.reload();
  });
  return draw;
}
