import { z } from 'zod';

/** The three roles, in increasing power. Admins can do everything; the others need per-dataset grants. */
export const ROLES = ['viewer', 'clinician', 'admin'] as const;
export const RoleSchema = z.enum(ROLES);
export type Role = z.infer<typeof RoleSchema>;

/** Password length bounds (the Worker's policy adds a common-password list). */
export const MIN_PASSWORD_LENGTH = 12;
export const MAX_PASSWORD_LENGTH = 128;

/** An opaque id in a path or a body: UUID-like text only. */
export const IdSchema = z.string().regex(/^[A-Za-z0-9-]{1,64}$/);

/** What the API shows of a user: never the hash or the TOTP secret. */
export const PublicUserSchema = z.object({
  id: z.string(),
  username: z.string(),
  name: z.string(),
  email: z.string(),
  phone: z.string(),
  role: RoleSchema,
  disabled: z.boolean(),
  mustChangePassword: z.boolean(),
  totpEnabled: z.boolean(),
});
export type PublicUser = z.infer<typeof PublicUserSchema>;

/** Profile fields an admin may set (the feedback form's defaults). */
export const ProfileFields = {
  name: z.string().trim().max(200).optional(),
  email: z.union([z.literal(''), z.email().max(254)]).optional(),
  phone: z
    .string()
    .trim()
    .max(40)
    .regex(/^[0-9+()./ -]*$/, 'Digits, spaces and + ( ) . / - only.')
    .optional(),
};

export const OkAnswer = z.object({ ok: z.literal(true) });
