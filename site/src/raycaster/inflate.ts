/**
 * A zlib stream's rows inflated into memory of its own, reused stream after stream (inflate.wat):
 * what page-decode.ts inflates a montage page with where the browser has WebAssembly.
 *
 * Written by hand because what the viewer needs of an inflater is what no library here gives at
 * once: the browser's speed and no garbage. The browser's own zlib (DecompressionStream) hands out a
 * new 16 KiB array for every piece of output, about 2,000 a 4096² page, freed only when the page
 * worker's collector runs; on the 512×512×1024 CT they were about 50 MB of the load's peak
 * (bench:render: 1.49–1.50 times the textures with this inflater, against 1.56–1.57). pako driven
 * through zlib's own interface allocates nothing either, but is slower than the browser: measured
 * in Chromium on a page of that CT (median of 9), this module 95 ms, DecompressionStream 124, pako
 * 196 (the load was a second slower with pako). Table-driven: the next 10 bits look a code up, a
 * longer one is decoded a bit at a time; the bit buffer is refilled 8 bytes at once, without a
 * branch. It is 2.4 KB, so it compiles synchronously even on a main thread (Chromium allows 4 KB).
 */
import { INFLATE_WASM } from './inflate.wasm';
import { wasmModule } from './wasm-module';

interface Exports {
  memory: WebAssembly.Memory;
  heap: WebAssembly.Global;
  reset(): void;
  run(input: number, inputEnd: number, final: number, out: number, outEnd: number, history: number): number;
  consumed(): number;
  produced(): number;
}

/** A stream that does not inflate (the caller says which). */
export class InflateError extends Error {
  override name = 'InflateError';
}

/** Input held at once (the rest of the stream is copied in as it is used). */
const INPUT_BYTES = 1 << 18;
/** Room past the input that the bit buffer may read. */
const SLACK = 64;
/** Output written between moves of the window (the last 32 KiB, which matches may reach). */
const OUTPUT_BYTES = 1 << 18;
const WINDOW = 1 << 15;
/** Fewer input bytes than this left, and more to come: the module stops, and more is copied in. */
const LOW_INPUT = 4096;

const module = wasmModule(INFLATE_WASM);

/**
 * Instances given back, for the next stream. A stream holds one until it ends; another stream in
 * the same thread meanwhile (a caller that waits between rows: page-decode.ts) takes another.
 */
const spare: Exports[] = [];
const SPARE_INSTANCES = 4;

/** An instance of the module, or null without WebAssembly. */
function inflater(): Exports | null {
  const compiled = module();
  if (!compiled) return null;
  return spare.pop() ?? (new WebAssembly.Instance(compiled).exports as unknown as Exports);
}

/** True where this browser runs the module (page-decode.ts falls back to DecompressionStream). */
export function canInflate(): boolean {
  return module() !== null;
}

/**
 * Inflates the raw DEFLATE stream in `parts` (one after another) as rows of `rowBytes`: `onRow` is
 * given each row as it completes, a view valid until it returns (or, where it returns a promise,
 * until that settles: the stream waits for it). Stops at the stream's end; InflateError for a
 * stream that is damaged or cut short, or whose rows do not come out whole.
 */
export async function inflateRows(
  parts: readonly Uint8Array[],
  rowBytes: number,
  onRow: (row: Uint8Array) => void | Promise<void>,
): Promise<void> {
  const wasm = inflater();
  if (!wasm) throw new InflateError('this browser has no WebAssembly');
  try {
    await inflateWith(wasm, parts, rowBytes, onRow);
  } finally {
    if (spare.length < SPARE_INSTANCES) spare.push(wasm);
  }
}

async function inflateWith(
  wasm: Exports,
  parts: readonly Uint8Array[],
  rowBytes: number,
  onRow: (row: Uint8Array) => void | Promise<void>,
): Promise<void> {
  const input = wasm.heap.value as number;
  const out = input + INPUT_BYTES + SLACK;
  const outEnd = out + WINDOW + 2 * rowBytes + OUTPUT_BYTES;
  const pages = Math.ceil(outEnd / 65536) - wasm.memory.buffer.byteLength / 65536;
  if (pages > 0) wasm.memory.grow(pages);
  const memory = new Uint8Array(wasm.memory.buffer);
  wasm.reset();
  let part = 0;
  let partAt = 0;
  let inStart = input;
  let inEnd = input;
  // The unread input moved to the front, then as much of the parts as fits after it.
  const feed = () => {
    memory.copyWithin(input, inStart, inEnd);
    inEnd = input + (inEnd - inStart);
    inStart = input;
    while (part < parts.length && inEnd < input + INPUT_BYTES) {
      const from = parts[part]!;
      const take = Math.min(from.length - partAt, input + INPUT_BYTES - inEnd);
      memory.set(from.subarray(partAt, partAt + take), inEnd);
      inEnd += take;
      partAt += take;
      if (partAt === from.length) part++, (partAt = 0);
    }
    memory.fill(0, inEnd, inEnd + SLACK);
  };
  feed();
  let at = out;
  let row = out;
  for (;;) {
    const final = part === parts.length;
    const status = wasm.run(inStart, inEnd, final ? 1 : 0, at, outEnd, out);
    const moved = wasm.consumed() !== inStart || wasm.produced() !== at;
    inStart = wasm.consumed();
    at = wasm.produced();
    for (; at - row >= rowBytes; row += rowBytes) {
      const wait = onRow(memory.subarray(row, row + rowBytes));
      if (wait) await wait;
    }
    if (status === 1) break;
    if (status < 0) throw new InflateError(`the stream is damaged (${status})`);
    let changed = false;
    if (outEnd - at < OUTPUT_BYTES / 2) {
      // The window and the row begun kept; the rest of the output is done with.
      const keep = Math.max(out, Math.min(row, at - WINDOW));
      memory.copyWithin(out, keep, at);
      at -= keep - out;
      row -= keep - out;
      changed = true;
    }
    if (!final && inEnd - inStart < LOW_INPUT) feed(), (changed = true);
    if (!moved && !changed) throw new InflateError('the stream is cut short');
  }
  if (at !== row) throw new InflateError('the stream ends inside a row');
}
