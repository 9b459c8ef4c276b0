/**
 * A streaming reader of `multipart/related` bodies (RFC 2046, as WADO-RS answers with them): the
 * bytes arrive in chunks of any size, each part is handed on as soon as its closing boundary has
 * arrived, and no part (nor the whole) may pass its limit, so a huge answer is refused while it
 * streams, not buffered. Pure: no fetch, no node: module.
 */
import { InputError } from '../errors';

export interface MultipartPart {
  /** Its headers, names in lower case. */
  headers: Map<string, string>;
  body: Uint8Array;
}

export interface MultipartLimits {
  /** The largest part. */
  maxPartBytes: number;
  /** The most bytes of the whole body. */
  maxTotalBytes: number;
}

/** The boundary of a `multipart/related` Content-Type, or null when it is not one. */
export function multipartBoundary(contentType: string): string | null {
  if (!/^\s*multipart\/related\s*(;|$)/i.test(contentType)) return null;
  const m = /;\s*boundary\s*=\s*(?:"([^"]+)"|([^;\s]+))/i.exec(contentType);
  const boundary = m?.[1] ?? m?.[2] ?? null;
  return boundary && boundary.length <= 70 ? boundary : null;
}

const encoder = new TextEncoder();
const decoder = new TextDecoder('latin1');

/** The first index of `needle` in `haystack` at or after `from`, or -1. */
function indexOf(haystack: Uint8Array, needle: Uint8Array, from: number): number {
  const first = needle[0]!;
  const last = haystack.length - needle.length;
  outer: for (let i = Math.max(0, from); i <= last; i++) {
    if (haystack[i] !== first) continue;
    for (let k = 1; k < needle.length; k++) if (haystack[i + k] !== needle[k]) continue outer;
    return i;
  }
  return -1;
}

function parseHeaders(text: string): Map<string, string> {
  const headers = new Map<string, string>();
  for (const line of text.split('\r\n')) {
    const colon = line.indexOf(':');
    if (colon <= 0) continue;
    headers.set(line.slice(0, colon).trim().toLowerCase(), line.slice(colon + 1).trim());
  }
  return headers;
}

/**
 * A multipart reader: `push` each chunk as it arrives (it returns the parts completed by it), then
 * `end` (which refuses a body cut before its closing delimiter).
 */
export function multipartReader(boundary: string, limits: MultipartLimits) {
  const delimiter = encoder.encode(`\r\n--${boundary}`);
  // The bytes not yet handed on: `buffer`, a view of `store` (grown by doubling, so a large part costs few copies).
  let store = new Uint8Array(64 * 1024);
  let buffer = store.subarray(0, 0);
  let total = 0;
  /** Where the search for the current part's closing delimiter goes on (no byte is scanned twice). */
  let searchFrom = 0;
  /** 'preamble' until the first boundary; 'part' within parts; 'done' after the closing one. */
  let state: 'preamble' | 'part' | 'done' = 'preamble';
  const append = (chunk: Uint8Array) => {
    let start = buffer.byteOffset - store.byteOffset;
    const need = buffer.length + chunk.length;
    if (start + need > store.length) {
      if (2 * need <= store.length) {
        // Room enough once the bytes handed on are dropped: move what is left to the front.
        store.copyWithin(0, start, start + buffer.length);
      } else {
        const next = new Uint8Array(Math.max(2 * store.length, need));
        next.set(buffer);
        store = next;
      }
      start = 0;
    }
    store.set(chunk, start + buffer.length);
    buffer = store.subarray(start, start + need);
  };
  const parts = (): MultipartPart[] => {
    const out: MultipartPart[] = [];
    for (;;) {
      if (state === 'done') return out;
      if (state === 'preamble') {
        // The first delimiter may open the body without the CRLF before it.
        const opening = encoder.encode(`--${boundary}`);
        const at = buffer.length >= opening.length && indexOf(buffer, opening, 0) === 0 ? 0 : indexOf(buffer, delimiter, 0);
        if (at < 0) {
          if (buffer.length > 64 * 1024) throw new InputError('the DICOMweb answer does not start with its multipart boundary');
          return out;
        }
        const after = at + (at === 0 && buffer[0] === 0x2d ? opening.length : delimiter.length);
        buffer = buffer.subarray(after);
        state = 'part';
        continue;
      }
      // After a delimiter: "--" closes the body; else optional spaces, CRLF, headers, CRLF CRLF, the body.
      if (buffer.length < 2) return out;
      if (buffer[0] === 0x2d && buffer[1] === 0x2d) {
        state = 'done';
        return out;
      }
      const headerEnd = indexOf(buffer, encoder.encode('\r\n\r\n'), 0);
      if (headerEnd < 0) {
        if (buffer.length > 16 * 1024) throw new InputError('a part of the DICOMweb answer has no end to its headers');
        return out;
      }
      const end = indexOf(buffer, delimiter, Math.max(headerEnd + 4, searchFrom));
      if (end < 0) {
        if (buffer.length - headerEnd - 4 > limits.maxPartBytes)
          throw new InputError(`an instance of the DICOMweb answer is larger than ${limits.maxPartBytes} bytes`);
        searchFrom = Math.max(0, buffer.length - delimiter.length + 1);
        return out;
      }
      searchFrom = 0;
      const body = buffer.slice(headerEnd + 4, end);
      if (body.length > limits.maxPartBytes)
        throw new InputError(`an instance of the DICOMweb answer is larger than ${limits.maxPartBytes} bytes`);
      out.push({ headers: parseHeaders(decoder.decode(buffer.subarray(0, headerEnd))), body });
      buffer = buffer.subarray(end + delimiter.length);
    }
  };
  return {
    push(chunk: Uint8Array): MultipartPart[] {
      total += chunk.length;
      if (total > limits.maxTotalBytes) throw new InputError(`the DICOMweb answer is larger than ${limits.maxTotalBytes} bytes`);
      if (state === 'done') return [];
      append(chunk);
      return parts();
    },
    end(): void {
      if (state !== 'done') throw new InputError('the DICOMweb answer was cut off before its end (the transfer was interrupted)');
    },
  };
}
