import { describe, expect, it } from 'vitest';
import { addressGroup } from '../../../../worker/src/auth/address';

describe('addressGroup', () => {
  it('keeps an IPv4 address as it is', () => {
    expect(addressGroup('203.0.113.5')).toBe('203.0.113.5');
    expect(addressGroup('198.51.100.66')).not.toBe(addressGroup('198.51.100.67'));
  });

  it('groups IPv6 addresses by their /64, however they are written', () => {
    const group = '2001:db8:85a3:12::/64';
    for (const address of [
      '2001:db8:85a3:12::1',
      '2001:0db8:85a3:0012:ffff:ffff:ffff:ffff',
      '2001:DB8:85A3:12:1:2:3:4',
      '2001:db8:85a3:12:abcd::',
      '2001:db8:85a3:12::9%eth0',
    ])
      expect(addressGroup(address), address).toBe(group);
    expect(addressGroup('2001:db8:85a3:13::1')).toBe('2001:db8:85a3:13::/64');
    expect(addressGroup('::1')).toBe('0:0:0:0::/64');
    expect(addressGroup('2001:db8::')).toBe('2001:db8:0:0::/64');
  });

  it('reads an IPv4 address mapped into IPv6 as the IPv4 address', () => {
    expect(addressGroup('::ffff:192.0.2.10')).toBe('192.0.2.10');
    expect(addressGroup('0:0:0:0:0:ffff:192.0.2.10')).toBe('192.0.2.10');
  });

  it('keeps what is not an address as given, at most 64 characters', () => {
    expect(addressGroup('unknown')).toBe('unknown');
    expect(addressGroup('1:2:3')).toBe('1:2:3');
    expect(addressGroup('1::2::3')).toBe('1::2::3');
    expect(addressGroup('x'.repeat(100))).toHaveLength(64);
    expect(addressGroup('1:2:3:4:5:6:7:8:9')).toBe('1:2:3:4:5:6:7:8:9');
  });
});
