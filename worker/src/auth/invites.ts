import { INVITE_TTL_MS, type InvitePurpose } from '../../../contracts/api/admin';
import { newInviteStatements } from '../db/invites';
import { hashOneTimeCode, newOneTimeCode } from './totp';

export interface Invite {
  code: string;
  purpose: InvitePurpose;
  expiresAt: number;
}

/**
 * A new one-time invitation for a user (128 random bits; only its hash is stored) and the
 * statements that store it, for a batch with the change and the audit row that go with it.
 */
export async function newInvite(
  db: D1Database,
  userId: string,
  purpose: InvitePurpose,
  createdBy: string,
  now = Date.now(),
): Promise<{ invite: Invite; statements: D1PreparedStatement[] }> {
  const code = newOneTimeCode();
  const expiresAt = now + INVITE_TTL_MS[purpose];
  return {
    invite: { code, purpose, expiresAt },
    statements: newInviteStatements(db, { codeHash: await hashOneTimeCode(code), userId, purpose, createdBy, expiresAt }, now),
  };
}
