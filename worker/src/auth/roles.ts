import { ROLES, type Role } from '../../../contracts/api/users';

/** True when `role` is at least `minimum` (ROLES are in increasing power). */
export function atLeast(role: Role, minimum: Role): boolean {
  return ROLES.indexOf(role) >= ROLES.indexOf(minimum);
}
