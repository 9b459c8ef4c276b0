import { describe, expect, it } from 'vitest';
import { concat } from '../../../../converter/bytes';
import { multipartBoundary, multipartReader } from '../../../../converter/dicomweb/multipart';

const enc = new TextEncoder();
const bytes = (...parts: Array<string | Uint8Array>) => concat(parts.map((p) => (typeof p === 'string' ? enc.encode(p) : p)));

/** Bodies that hold the boundary's own prefix (CR LF - -), as DICOM pixel data may. */
const BODIES = [Uint8Array.from({ length: 300 }, (_, i) => (i * 37) % 256), enc.encode('\r\n--b0undar\r\n-x'), new Uint8Array(0)];
const body = bytes(
  'preamble text\r\n',
  ...BODIES.flatMap((b, k) => [`--b0undary\r\nContent-Type: application/dicom\r\nContent-Location: /i/${k}\r\n\r\n`, b, '\r\n']),
  '--b0undary--\r\nepilogue',
);

describe('multipart/related, as it streams', () => {
  it('reads the boundary of a Content-Type, quoted or not, and nothing else', () => {
    expect(multipartBoundary('multipart/related; type="application/dicom"; boundary=abc123')).toBe('abc123');
    expect(multipartBoundary('Multipart/Related; boundary="a b:c"; type=application/dicom')).toBe('a b:c');
    expect(multipartBoundary('application/dicom')).toBeNull();
    expect(multipartBoundary('multipart/related; type="application/dicom"')).toBeNull();
  });

  it('gives the same parts, headers and bytes, however the body is cut into chunks', () => {
    for (const size of [1, 2, 3, 5, 7, 13, 64, 4096]) {
      const reader = multipartReader('b0undary', { maxPartBytes: 1000, maxTotalBytes: 10_000 });
      const parts = [];
      for (let at = 0; at < body.length; at += size) parts.push(...reader.push(body.subarray(at, at + size)));
      reader.end();
      expect(
        parts.map((p) => p.body),
        `chunks of ${size}`,
      ).toEqual(BODIES);
      expect(parts.map((p) => p.headers.get('content-location'))).toEqual(['/i/0', '/i/1', '/i/2']);
      expect(parts[0]!.headers.get('content-type')).toBe('application/dicom');
    }
  });

  it('reads a body that opens with its boundary (no preamble, no CR LF before it)', () => {
    const reader = multipartReader('x', { maxPartBytes: 100, maxTotalBytes: 1000 });
    const parts = reader.push(bytes('--x\r\n\r\nhello\r\n--x--'));
    reader.end();
    expect(parts.map((p) => new TextDecoder().decode(p.body))).toEqual(['hello']);
  });

  it('refuses a part or a body over its limit while it streams, before it ends', () => {
    const big = bytes('--x\r\n\r\n', new Uint8Array(5000));
    const reader = multipartReader('x', { maxPartBytes: 1000, maxTotalBytes: 1e6 });
    expect(() => reader.push(big)).toThrow(/larger than 1000 bytes/);
    const whole = multipartReader('x', { maxPartBytes: 1e6, maxTotalBytes: 2000 });
    expect(() => whole.push(big)).toThrow(/answer is larger than 2000 bytes/);
  });

  it('refuses a body cut before its closing delimiter, and one that never starts', () => {
    const reader = multipartReader('b0undary', { maxPartBytes: 1000, maxTotalBytes: 10_000 });
    reader.push(body.subarray(0, body.length - 30));
    expect(() => reader.end()).toThrow(/cut off before its end/);
    const html = multipartReader('b0undary', { maxPartBytes: 1000, maxTotalBytes: 1e6 });
    expect(() => html.push(new Uint8Array(70 * 1024).fill(60))).toThrow(/does not start with its multipart boundary/);
  });
});
