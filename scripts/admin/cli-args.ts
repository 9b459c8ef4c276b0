import { InputError } from '../../converter/errors';

/** "24h", "7d" or an ISO date → milliseconds since the epoch. */
export function parseSince(text: string | undefined, now = Date.now()): number {
  if (!text) return now - 24 * 3600 * 1000;
  const relative = /^(\d+)([hd])$/.exec(text);
  if (relative) return now - Number(relative[1]) * (relative[2] === 'h' ? 3600 : 86400) * 1000;
  const at = Date.parse(text);
  if (Number.isNaN(at)) throw new InputError('--since takes 24h, 7d or a date such as 2026-01-31');
  return at;
}
