import type { z } from 'zod';
import type { UserAnswer, SessionsEndedAnswer } from '../../../contracts/api/admin';
import type { ProfileSessionsAnswer, RecoveryCodesAnswer, SessionInfo } from '../../../contracts/api/session';
import { api } from '../ui/api';
import { onSubmit, reasonOf, samePassword } from '../ui/forms';
import { bindStrengthMeter } from '../account/password-strength';
import { showRecoveryCodes } from '../account/recovery-codes';
import { browserName, when } from '../admin/format';
import { byId } from '../ui/dom';

const status = byId('profile-status');
const failure = (err: unknown) => reasonOf(err, []);

function showUser(user: SessionInfo['user']): void {
  byId('profile-username').textContent = user.username;
  byId('profile-role').textContent = user.role;
  const details = byId<HTMLFormElement>('details-form');
  for (const name of ['name', 'email', 'phone'] as const) (details.elements.namedItem(name) as HTMLInputElement).value = user[name];
  (byId<HTMLFormElement>('password-form').elements.namedItem('username') as HTMLInputElement).value = user.username;
  byId('second-factor-state').textContent = user.totpEnabled
    ? 'On: you sign in with a code from your authenticator app as well as your password.'
    : user.role === 'admin'
      ? 'Not set up yet.'
      : 'Not needed for your role: only admin accounts sign in with a second factor.';
  byId('codes-form').hidden = !user.totpEnabled;
}

async function showSessions(): Promise<void> {
  const { sessions } = await api<z.infer<typeof ProfileSessionsAnswer>>('GET', '/api/profile/sessions');
  const body = byId('sessions').querySelector('tbody')!;
  body.replaceChildren(
    ...sessions.map((s) => {
      const row = document.createElement('tr');
      for (const text of [when(s.createdAt), when(s.lastSeenAt), browserName(s.userAgent), s.current ? 'This browser' : ''])
        row.append(Object.assign(document.createElement('td'), { textContent: text }));
      return row;
    }),
  );
  byId<HTMLButtonElement>('sign-out-others').disabled = sessions.length < 2;
}

async function main(): Promise<void> {
  let me: SessionInfo;
  try {
    me = await api<SessionInfo>('GET', '/api/session');
  } catch {
    location.assign('/');
    return;
  }
  if (me.user.mustChangePassword || (me.user.role === 'admin' && !me.mfa)) {
    location.assign('/');
    return;
  }
  showUser(me.user);

  onSubmit(byId('details-form'), byId('details-error'), async (data) => {
    const { user } = await api<z.infer<typeof UserAnswer>>('PATCH', '/api/profile', {
      name: String(data.get('name') ?? ''),
      email: String(data.get('email') ?? '').trim(),
      phone: String(data.get('phone') ?? ''),
    });
    showUser(user);
    status.textContent = 'Your details are saved.';
  });

  const passwordForm = byId<HTMLFormElement>('password-form');
  bindStrengthMeter(passwordForm.elements.namedItem('next') as HTMLInputElement, byId('profile-strength'), byId('profile-strength-text'));
  onSubmit(passwordForm, byId('password-error'), async (data) => {
    const next = samePassword(data, 'next', 'again', 'The two new passwords differ; type the same one twice.');
    await api('POST', '/api/session/password', { current: String(data.get('current') ?? ''), next });
    passwordForm.reset();
    status.textContent = 'Your password is changed; your other sessions ended.';
    await showSessions();
  });

  byId('sign-out-others').addEventListener('click', async () => {
    try {
      const { ended } = await api<z.infer<typeof SessionsEndedAnswer>>('DELETE', '/api/profile/sessions');
      status.textContent = `Signed out everywhere else (${ended} session${ended === 1 ? '' : 's'} ended).`;
      await showSessions();
    } catch (err) {
      status.textContent = `Not done: ${failure(err)}`;
    }
  });

  onSubmit(byId('codes-form'), byId('codes-error'), async (data) => {
    const { recoveryCodes } = await api<z.infer<typeof RecoveryCodesAnswer>>('POST', '/api/profile/recovery-codes', {
      code: String(data.get('code') ?? '').trim(),
    });
    byId<HTMLFormElement>('codes-form').reset();
    byId('codes-shown').hidden = false;
    showRecoveryCodes(byId('recovery-list'), byId('recovery-download'), me.user.username, recoveryCodes);
    status.textContent = 'New recovery codes made; the old ones no longer work.';
  });
  // Once every control listens: "Sign out everywhere else" is enabled here, when there are others
  // (a click before the page had bound it would have done nothing).
  await showSessions();
}

void main();
