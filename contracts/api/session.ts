import { z } from 'zod';
import { MAX_PASSWORD_LENGTH, ProfileFields, PublicUserSchema } from './users';

/** `POST /api/session`. Passwords are capped generously here; the policy counts characters. */
export const SignInBody = z.object({
  username: z.string().trim().min(1).max(64),
  password: z
    .string()
    .min(1)
    .max(MAX_PASSWORD_LENGTH * 4),
  /** A 6-digit code, or a recovery code (39 characters with its dashes). */
  totp: z.string().trim().max(48).optional(),
});
export type SignIn = z.infer<typeof SignInBody>;

/** `POST /api/session/password`. */
export const ChangePasswordBody = z.object({
  current: z
    .string()
    .min(1)
    .max(MAX_PASSWORD_LENGTH * 4),
  next: z.string().max(MAX_PASSWORD_LENGTH * 4),
});

/** A one-time code as typed (recovery codes, invitations): 32 hex digits in groups of four. */
export const ONE_TIME_CODE = /^[0-9a-f]{4}(-[0-9a-f]{4}){7}$/i;
const OneTimeCode = z.string().trim().regex(ONE_TIME_CODE, 'A code of 32 letters and digits in groups of four, as it was given to you.');

/**
 * `POST /api/session/totp`: enrolment needs a one-time enrolment code from an admin or the CLI, so a
 * stolen password alone cannot set up the second factor of an account that has none.
 */
export const TotpStartBody = z.object({ invite: OneTimeCode });

/** `POST /api/invites/accept`: an invitation link's code and the password its account will have. */
export const AcceptInviteBody = z.object({ code: OneTimeCode, password: z.string().max(MAX_PASSWORD_LENGTH * 4) });

/** `POST /api/session/totp/confirm`. */
export const TotpConfirmBody = z.object({ code: z.string().trim().max(16) });

/** `GET /api/session` and a successful `POST /api/session`. */
export const SessionAnswer = z.object({ user: PublicUserSchema, mfa: z.boolean(), needsTotpEnrolment: z.boolean() });
export type SessionInfo = z.infer<typeof SessionAnswer>;

/** `POST /api/session/totp`: the secret to enrol, as text and as an otpauth URI. */
export const TotpStartAnswer = z.object({ secret: z.string(), uri: z.string().startsWith('otpauth://') });

/** `POST /api/session/totp/confirm`: the recovery codes, shown once. */
export const RecoveryCodesAnswer = z.object({ recoveryCodes: z.array(z.string()).length(10) });

/** `PATCH /api/profile`: the signed-in user's own name, email and phone (the feedback form's defaults). */
export const ProfileBody = z.object({ ...ProfileFields });

/** `GET /api/profile/sessions`: the user's live sessions, the current one marked. */
export const ProfileSessionsAnswer = z.object({
  sessions: z.array(z.object({ createdAt: z.number(), lastSeenAt: z.number(), userAgent: z.string(), current: z.boolean() })),
});

/** `POST /api/profile/recovery-codes`: new codes after a check of the current TOTP code. */
export const RegenerateCodesBody = z.object({ code: z.string().trim().max(16) });
