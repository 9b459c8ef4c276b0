/** The three roles, in increasing power. Admins can do everything; the others need per-dataset grants. */
export const ROLES = ['viewer', 'clinician', 'admin'] as const;
export type Role = (typeof ROLES)[number];

/** True when `role` is at least `minimum`. */
export function atLeast(role: Role, minimum: Role): boolean {
  return ROLES.indexOf(role) >= ROLES.indexOf(minimum);
}
