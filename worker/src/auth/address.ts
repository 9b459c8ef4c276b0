/**
 * The group a client address is throttled as: an IPv4 address alone, an IPv6 address by its /64
 * (one subscriber, one LAN: a client given a /64 can pick any of its 2^64 addresses), an IPv4
 * address mapped into IPv6 as the IPv4 address. Anything else is kept as given (at most 64 characters).
 */
export function addressGroup(address: string): string {
  const text = address.trim().toLowerCase();
  const mapped = /^(?:0{0,4}:){0,5}(?::|0{0,4}:)?ffff:(\d{1,3}(?:\.\d{1,3}){3})$/.exec(text);
  if (mapped) return mapped[1]!;
  if (!text.includes(':')) return text.slice(0, 64);
  const groups = expandIpv6(text);
  if (!groups) return text.slice(0, 64);
  return `${groups.slice(0, 4).join(':')}::/64`;
}

/** The eight groups of an IPv6 address (without a zone), each as hex without leading zeros; null when it is not one. */
function expandIpv6(text: string): string[] | null {
  const bare = text.split('%')[0]!;
  const halves = bare.split('::');
  if (halves.length > 2) return null;
  const parse = (part: string) => (part === '' ? [] : part.split(':'));
  const head = parse(halves[0]!);
  const tail = halves.length === 2 ? parse(halves[1]!) : [];
  const missing = 8 - head.length - tail.length;
  if (halves.length === 1 ? missing !== 0 : missing < 1) return null;
  const groups = [...head, ...Array<string>(halves.length === 2 ? missing : 0).fill('0'), ...tail];
  if (!groups.every((g) => /^[0-9a-f]{1,4}$/.test(g))) return null;
  return groups.map((g) => Number.parseInt(g, 16).toString(16));
}
