import QRCode from 'qrcode';
import type { RecoveryCodesAnswer, TotpStartAnswer } from '../../../contracts/api/session';
import type { z } from 'zod';
import { api, ApiFailure } from './api';
import { showRecoveryCodes } from './recovery-codes';

const byId = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const reason = (err: unknown, field: string) => (err instanceof ApiFailure ? (err.fields[field] ?? err.message) : 'The server could not be reached; try again.');

/**
 * Two-factor set-up on the home page: the enrolment code an admin gave → the QR code of the
 * otpauth URI and the secret as text → a code from the app confirms → the recovery codes, once,
 * with a download. `done` runs when the user says they saved the codes.
 */
export function mountTotpEnrolment(username: () => string, done: () => void): void {
  const start = byId<HTMLFormElement>('totp-start-form');
  const confirm = byId<HTMLFormElement>('totp-confirm-form');
  let busy = false;
  start.addEventListener('submit', async (event) => {
    event.preventDefault();
    if (busy) return;
    busy = true;
    byId('totp-start-error').textContent = '';
    try {
      const invite = String(new FormData(start).get('invite') ?? '').trim();
      const { secret, uri } = await api<z.infer<typeof TotpStartAnswer>>('POST', '/api/session/totp', { invite });
      await QRCode.toCanvas(byId<HTMLCanvasElement>('totp-qr'), uri, { width: 220, margin: 2, errorCorrectionLevel: 'M' });
      byId('totp-secret').textContent = secret.match(/.{1,4}/g)!.join(' ');
      start.hidden = true;
      byId('totp-scan').hidden = false;
      (confirm.elements.namedItem('code') as HTMLInputElement).focus();
    } catch (err) {
      byId('totp-start-error').textContent = reason(err, 'invite');
    } finally {
      busy = false;
    }
  });
  confirm.addEventListener('submit', async (event) => {
    event.preventDefault();
    if (busy) return;
    busy = true;
    byId('totp-confirm-error').textContent = '';
    try {
      const code = String(new FormData(confirm).get('code') ?? '').trim();
      const { recoveryCodes } = await api<z.infer<typeof RecoveryCodesAnswer>>('POST', '/api/session/totp/confirm', { code });
      byId('totp-scan').hidden = true;
      byId('totp-codes').hidden = false;
      showRecoveryCodes(byId('recovery-list'), byId('recovery-download'), username(), recoveryCodes);
      byId('totp-done').focus();
    } catch (err) {
      byId('totp-confirm-error').textContent = reason(err, 'code');
    } finally {
      busy = false;
    }
  });
  byId('totp-done').addEventListener('click', done);
}
