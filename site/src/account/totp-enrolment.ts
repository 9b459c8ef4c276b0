import QRCode from 'qrcode';
import type { RecoveryCodesAnswer, TotpStartAnswer } from '../../../contracts/api/session';
import type { z } from 'zod';
import { api } from '../ui/api';
import { onSubmit } from '../ui/forms';
import { showRecoveryCodes } from './recovery-codes';
import { byId } from '../ui/dom';

/**
 * Two-factor set-up on the home page: the enrolment code an admin gave → the QR code of the
 * otpauth URI and the secret as text → a code from the app confirms → the recovery codes, once,
 * with a download. `done` runs when the user says they saved the codes.
 */
export function mountTotpEnrolment(username: () => string, done: () => void): void {
  const start = byId<HTMLFormElement>('totp-start-form');
  const confirm = byId<HTMLFormElement>('totp-confirm-form');
  onSubmit(
    start,
    byId('totp-start-error'),
    async (data) => {
      const { secret, uri } = await api<z.infer<typeof TotpStartAnswer>>('POST', '/api/session/totp', {
        invite: String(data.get('invite') ?? '').trim(),
      });
      await QRCode.toCanvas(byId<HTMLCanvasElement>('totp-qr'), uri, { width: 220, margin: 2, errorCorrectionLevel: 'M' });
      byId('totp-secret').textContent = secret.match(/.{1,4}/g)!.join(' ');
      start.hidden = true;
      byId('totp-scan').hidden = false;
      (confirm.elements.namedItem('code') as HTMLInputElement).focus();
    },
    ['invite'],
  );
  onSubmit(
    confirm,
    byId('totp-confirm-error'),
    async (data) => {
      const { recoveryCodes } = await api<z.infer<typeof RecoveryCodesAnswer>>('POST', '/api/session/totp/confirm', {
        code: String(data.get('code') ?? '').trim(),
      });
      byId('totp-scan').hidden = true;
      byId('totp-codes').hidden = false;
      showRecoveryCodes(byId('recovery-list'), byId('recovery-download'), username(), recoveryCodes);
      byId('totp-done').focus();
    },
    ['code'],
  );
  byId('totp-done').addEventListener('click', done);
}
