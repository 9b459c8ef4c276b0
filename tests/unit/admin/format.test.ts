import { describe, expect, it } from 'vitest';
import { browserName, bytes, when } from '../../../site/src/admin/format';

describe('account page formatting', () => {
  it('writes times as date and minute in the given zone', () => {
    const t = Date.UTC(2026, 11, 17, 9, 5);
    expect(when(t, 'UTC')).toBe('2026-12-17 09:05');
    expect(when(t, 'Asia/Tokyo')).toBe('2026-12-17 18:05');
  });

  it('names common browsers and systems, and cuts unknown agents short', () => {
    expect(browserName('Mozilla/5.0 (X11; Linux x86_64) AppleWebKit/537.36 (KHTML, like Gecko) Chrome/130.0 Safari/537.36')).toBe(
      'Chrome on Linux',
    );
    expect(browserName('Mozilla/5.0 (Windows NT 10.0; Win64; x64) AppleWebKit/537.36 Chrome/130.0 Safari/537.36 Edg/130.0')).toBe(
      'Edge on Windows',
    );
    expect(browserName('Mozilla/5.0 (Macintosh; Intel Mac OS X 14_0; rv:131.0) Gecko/20100101 Firefox/131.0')).toBe('Firefox on macOS');
    expect(
      browserName('Mozilla/5.0 (iPhone; CPU iPhone OS 17_0 like Mac OS X) AppleWebKit/605.1.15 Version/17.0 Mobile/15E148 Safari/604.1'),
    ).toBe('Safari on iOS');
    expect(browserName('curl/8.0')).toBe('curl/8.0');
    expect(browserName('')).toBe('Unknown browser');
  });

  it('writes sizes in powers of 1000', () => {
    expect(bytes(999)).toBe('999 B');
    expect(bytes(1500)).toBe('1.5 kB');
    expect(bytes(12_345_678)).toBe('12 MB');
    expect(bytes(2_000_000_000)).toBe('2.0 GB');
  });
});
