import type { DatasetList, DatasetListItem } from '../../../contracts/api/datasets';
import type { SessionInfo } from '../../../contracts/api/session';
import { api, ApiFailure } from '../ui/api';
import { onSubmit, samePassword } from '../ui/forms';
import { bindStrengthMeter } from '../account/password-strength';
import { mountTotpEnrolment } from '../account/totp-enrolment';

const signIn = document.getElementById('sign-in') as HTMLElement;
const datasets = document.getElementById('datasets') as HTMLElement;
const form = document.getElementById('sign-in-form') as HTMLFormElement;
const error = document.getElementById('sign-in-error') as HTMLElement;
const newPassword = document.getElementById('new-password') as HTMLElement;
const newPasswordForm = document.getElementById('new-password-form') as HTMLFormElement;
const newPasswordError = document.getElementById('new-password-error') as HTMLElement;
const acceptInvite = document.getElementById('accept-invite') as HTMLElement;
const acceptInviteForm = document.getElementById('accept-invite-form') as HTMLFormElement;
const totpEnrol = document.getElementById('totp-enrol') as HTMLElement;
const SECTIONS = [signIn, datasets, newPassword, acceptInvite, totpEnrol];

/** Shows one of the page's sections and hides the others. */
function show(section: HTMLElement): void {
  for (const s of SECTIONS) s.hidden = s !== section;
}
let current: SessionInfo['user'] | null = null;

function describe(d: DatasetListItem): string {
  const dims = d.dims ? `${d.dims.join(' × ')} voxels` : '';
  const spacing = d.spacing ? `${d.spacing.map((s) => s.toFixed(2)).join(' × ')} mm` : '';
  return [d.modality, dims, spacing].filter(Boolean).join(' · ');
}

async function showDatasets(user: SessionInfo['user']): Promise<void> {
  show(datasets);
  (document.getElementById('who') as HTMLElement).textContent = user.username;
  (document.getElementById('admin-link') as HTMLElement).hidden = user.role !== 'admin';
  const list = document.getElementById('dataset-list') as HTMLUListElement;
  list.replaceChildren();
  const { datasets: items } = await api<DatasetList>('GET', '/api/datasets');
  (document.getElementById('datasets-empty') as HTMLElement).hidden = items.length > 0;
  for (const d of items) {
    const item = document.createElement('li');
    const link = document.createElement('a');
    link.href = `/viewer/?id=${encodeURIComponent(d.id)}`;
    link.textContent = d.title;
    const meta = document.createElement('p');
    meta.className = 'meta';
    meta.textContent = describe(d);
    const text = document.createElement('p');
    text.textContent = d.description;
    const sheet = document.createElement('a');
    sheet.href = `/feedback/?id=${encodeURIComponent(d.id)}`;
    sheet.textContent = 'Feedback sheet and charts';
    sheet.setAttribute('aria-label', `Feedback sheet and charts: ${d.title}`);
    const picture = document.createElement('img');
    if (d.thumbnail) {
      picture.src = d.thumbnail.url;
      picture.width = d.thumbnail.width;
      picture.height = d.thumbnail.height;
      picture.alt = `Anterior maximum-intensity projection of ${d.title}`;
      picture.className = 'thumbnail';
    }
    const body = document.createElement('div');
    body.append(link, meta, text, sheet);
    item.append(...(d.thumbnail ? [picture] : []), body);
    list.append(item);
  }
}

function showSignIn(): void {
  show(signIn);
}

/** A one-time password leads here first: nothing else works until the user has a password of their own. */
function showNewPassword(username: string): void {
  show(newPassword);
  (newPasswordForm.elements.namedItem('username') as HTMLInputElement).value = username;
  (newPasswordForm.elements.namedItem('current') as HTMLInputElement).focus();
}

/** Where a signed-in user goes: their own password first, then (admins) the second factor, then the datasets. */
function enter(user: SessionInfo['user']): Promise<void> {
  current = user;
  if (user.mustChangePassword) {
    showNewPassword(user.username);
    return Promise.resolve();
  }
  if (user.role === 'admin' && !user.totpEnabled) {
    show(totpEnrol);
    (document.querySelector('#totp-start-form input') as HTMLInputElement).focus();
    return Promise.resolve();
  }
  return showDatasets(user);
}

mountTotpEnrolment(
  () => current?.username ?? 'account',
  () => void api<SessionInfo>('GET', '/api/session').then(({ user }) => enter(user)),
);

bindStrengthMeter(
  newPasswordForm.elements.namedItem('next') as HTMLInputElement,
  document.getElementById('strength') as HTMLMeterElement,
  document.getElementById('strength-text') as HTMLElement,
);
bindStrengthMeter(
  acceptInviteForm.elements.namedItem('password') as HTMLInputElement,
  document.getElementById('invite-strength') as HTMLMeterElement,
  document.getElementById('invite-strength-text') as HTMLElement,
);

/** An invitation link (`/#invite=CODE`, in the fragment so no server log keeps it): choose a password, then in. */
const inviteCode = new URLSearchParams(location.hash.slice(1)).get('invite');
onSubmit(
  acceptInviteForm,
  document.getElementById('accept-invite-error') as HTMLElement,
  async (data) => {
    if (!inviteCode) return;
    const password = samePassword(data, 'password', 'again');
    const { user } = await api<SessionInfo>('POST', '/api/invites/accept', { code: inviteCode, password });
    history.replaceState(null, '', location.pathname);
    acceptInviteForm.reset();
    await enter(user);
  },
  ['password', 'code'],
);
// The server's reason, at the field it concerns (too short, too common, the username, wrong one-time password).
onSubmit(
  newPasswordForm,
  newPasswordError,
  async (data) => {
    const chosen = samePassword(data, 'next', 'again', 'The two new passwords differ; type the same one twice.');
    await api('POST', '/api/session/password', { current: String(data.get('current') ?? ''), next: chosen });
    const { user } = await api<SessionInfo>('GET', '/api/session');
    newPasswordForm.reset();
    await enter(user);
  },
  ['next', 'current'],
);

form.addEventListener('submit', async (event) => {
  event.preventDefault();
  error.textContent = '';
  const data = new FormData(form);
  const totp = String(data.get('totp') ?? '').trim();
  try {
    const { user } = await api<SessionInfo>('POST', '/api/session', {
      username: String(data.get('username') ?? ''),
      password: String(data.get('password') ?? ''),
      ...(totp ? { totp } : {}),
    });
    form.reset();
    await enter(user);
  } catch (err) {
    error.textContent = err instanceof ApiFailure ? err.message : 'The server could not be reached; try again.';
  }
});

document.getElementById('sign-out')?.addEventListener('click', async () => {
  await api('DELETE', '/api/session').catch(() => undefined);
  showSignIn();
});

if (inviteCode) {
  show(acceptInvite);
} else {
  api<SessionInfo>('GET', '/api/session')
    .then(({ user }) => enter(user))
    .catch((err: unknown) => {
      if (err instanceof ApiFailure && err.status === 403) {
        // Signed in but not yet allowed (a one-time password or an admin without a second factor).
        error.textContent = err.message;
      }
      showSignIn();
    });
}
