import { z } from 'zod';
import { DatasetSummarySchema } from './datasets';
import { IdSchema, ProfileFields, PublicUserSchema, RoleSchema } from './users';

/**
 * `POST /api/admin/users`. `delivery`: a one-time password shown once to the admin (default), or an
 * invitation code for a link that lets the new user choose a password (it expires).
 */
export const CreateUserBody = z.object({
  username: z
    .string()
    .trim()
    .regex(/^[A-Za-z0-9._-]{3,64}$/, '3 to 64 letters, digits, dots, dashes or underscores.'),
  role: RoleSchema,
  delivery: z.enum(['password', 'invite']).default('password'),
  ...ProfileFields,
});

/** The two kinds of invitation: choose a password (a link), enrol the second factor (a code). */
export const InvitePurposeSchema = z.enum(['password', 'totp']);
export type InvitePurpose = z.infer<typeof InvitePurposeSchema>;
/** How long an invitation works: a link to choose a password three days, a second-factor enrolment code 30 minutes. */
export const INVITE_TTL_MS: Record<InvitePurpose, number> = { password: 3 * 24 * 3600_000, totp: 30 * 60_000 };
/** `POST /api/admin/users/:id/invite`. */
export const InviteBody = z.object({ purpose: InvitePurposeSchema });
/** A one-time invitation code, shown once, and when it stops working. */
export const InviteSchema = z.object({ code: z.string(), purpose: InvitePurposeSchema, expiresAt: z.number() });
export const InviteAnswer = z.object({ invite: InviteSchema });
/** `PATCH /api/admin/users/:id`. */
export const UpdateUserBody = z.object({ role: RoleSchema.optional(), disabled: z.boolean().optional(), ...ProfileFields });

export const UserAnswer = z.object({ user: PublicUserSchema });
export const UsersAnswer = z.object({ users: z.array(PublicUserSchema) });
/** A new account or a reset: the one-time password is shown once. */
export const CreatedUserAnswer = z.object({
  user: PublicUserSchema,
  oneTimePassword: z.string().optional(),
  invite: InviteSchema.optional(),
});
export const OneTimePasswordAnswer = z.object({ oneTimePassword: z.string() });
export const SessionsEndedAnswer = z.object({ ended: z.number().int() });

/** `POST` and `DELETE /api/admin/grants`. */
export const GrantBody = z.object({ userId: IdSchema, datasetId: IdSchema });
export const GrantsAnswer = z.object({
  grants: z.array(z.object({ datasetId: z.string(), userId: z.string(), username: z.string(), title: z.string(), grantedAt: z.number() })),
});
export type GrantRow = z.infer<typeof GrantsAnswer>['grants'][number];
export const RevokedAnswer = z.object({ revoked: z.boolean() });

/** `POST /api/admin/datasets`: registers objects already uploaded under a prefix. */
export const RegisterDatasetBody = z.object({
  title: z.string().trim().min(1).max(200),
  description: z.string().max(10000).default(''),
  objectPrefix: z.string().regex(/^datasets\/[0-9a-f]{16,64}$/, 'datasets/<hex> as dataset:add makes it'),
});
/** `PATCH /api/admin/datasets/:id`. */
export const EditDatasetBody = z.object({
  title: z.string().trim().min(1).max(200).optional(),
  description: z.string().max(10000).optional(),
});
export const AdminDatasetAnswer = z.object({ dataset: DatasetSummarySchema });
/** The admin's list adds what the study costs: montage pages and their bytes. */
export const AdminDatasetsAnswer = z.object({
  datasets: z.array(DatasetSummarySchema.extend({ pages: z.number().int(), bytes: z.number().int() })),
});

/** `DELETE /api/datasets/:id/feedback/:entry`: why an admin removes an entry (kept in the audit log). */
export const ModerationBody = z.object({ reason: z.string().trim().min(3, 'Say why, in a few words.').max(500) });

/** One audit record as `GET /api/admin/audit` lists it. */
export const AuditEntrySchema = z.object({
  seq: z.number().int(),
  at: z.number(),
  actorId: z.string().nullable(),
  action: z.string(),
  target: z.string(),
  outcome: z.enum(['ok', 'denied', 'failed']),
  detail: z.record(z.string(), z.unknown()),
});
export type AuditEntry = z.infer<typeof AuditEntrySchema>;
export const AuditPageAnswer = z.object({ entries: z.array(AuditEntrySchema), next: z.number().int().nullable() });
