import { z } from 'zod';
import { MAX_PASSWORD_LENGTH, PublicUserSchema } from './users';

/** `POST /api/session`. Passwords are capped generously here; the policy counts characters. */
export const SignInBody = z.object({
  username: z.string().trim().min(1).max(64),
  password: z.string().min(1).max(MAX_PASSWORD_LENGTH * 4),
  /** A 6-digit code, or a recovery code (39 characters with its dashes). */
  totp: z.string().trim().max(48).optional(),
});
export type SignIn = z.infer<typeof SignInBody>;

/** `POST /api/session/password`. */
export const ChangePasswordBody = z.object({ current: z.string().min(1).max(MAX_PASSWORD_LENGTH * 4), next: z.string().max(MAX_PASSWORD_LENGTH * 4) });

/** `POST /api/session/totp/confirm`. */
export const TotpConfirmBody = z.object({ code: z.string().trim().max(16) });

/** `GET /api/session` and a successful `POST /api/session`. */
export const SessionAnswer = z.object({ user: PublicUserSchema, mfa: z.boolean(), needsTotpEnrolment: z.boolean() });
export type SessionInfo = z.infer<typeof SessionAnswer>;

/** `POST /api/session/totp`: the secret to enrol, as text and as an otpauth URI. */
export const TotpStartAnswer = z.object({ secret: z.string(), uri: z.string().startsWith('otpauth://') });

/** `POST /api/session/totp/confirm`: the recovery codes, shown once. */
export const RecoveryCodesAnswer = z.object({ recoveryCodes: z.array(z.string()).length(10) });
