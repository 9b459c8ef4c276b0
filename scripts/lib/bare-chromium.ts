// A page in a Chromium driven over the DevTools protocol's pipe with nothing but what it is asked:
// no Network domain. Playwright enables the Network domain on every page it drives, and with it
// Chromium keeps a copy of each response body (up to about 200 MB a page, for
// Network.getResponseBody): measured on the 512×512×1024 CT's load, 190 MB of the renderer's
// memory (and the time to copy it) that a reader's browser does not spend. bench:render measures
// Tessera's load here.
import type { ChildProcess } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { Readable, Writable } from 'node:stream';
import { spawnSupervised, stopGroup } from './supervise';

export interface BarePage {
  /** The browser process's id. */
  pid: number;
  /** The value of a script (a promise is awaited), as JSON gives it; a thrown error rejects with its message. */
  evaluate<T>(expression: string): Promise<T>;
  /** Resolves once `expression` is true, polling; rejects after `timeoutMs`. */
  waitFor(expression: string, timeoutMs: number): Promise<void>;
  /** Ends the browser and removes its profile. */
  close(): Promise<void>;
}

/** The switches of Playwright's own launch that bear on timing and memory, so the two measure alike. */
const AS_PLAYWRIGHT = [
  '--disable-field-trial-config',
  '--disable-background-timer-throttling',
  '--disable-backgrounding-occluded-windows',
  '--disable-renderer-backgrounding',
  '--disable-ipc-flooding-protection',
  '--disable-hang-monitor',
  '--disable-dev-shm-usage',
  '--disable-extensions',
  '--force-color-profile=srgb',
];

interface Message {
  id?: number;
  method?: string;
  params?: {
    type?: string;
    args?: Array<{ value?: unknown; description?: string }>;
    exceptionDetails?: { text: string; exception?: { description?: string } };
  };
  result?: Record<string, unknown>;
  error?: { message: string };
}

/** The page's console messages (`type`: log, warning, error…) and uncaught errors (`type` 'pageerror'), as text. */
export type ConsoleListener = (type: string, text: string) => void;

/** What a protocol event says for the console listener, or null for another event. */
function consoleLine(message: Message): [string, string] | null {
  const p = message.params;
  if (message.method === 'Runtime.consoleAPICalled' && p)
    return [p.type ?? 'log', (p.args ?? []).map((a) => (a.value !== undefined ? String(a.value) : (a.description ?? ''))).join(' ')];
  if (message.method === 'Runtime.exceptionThrown' && p?.exceptionDetails)
    return ['pageerror', p.exceptionDetails.exception?.description ?? p.exceptionDetails.text];
  return null;
}

/**
 * Chromium (`executable`, with `args`) showing `url` in a viewport of `width` × `height` CSS pixels;
 * `onConsole`, where given, hears the page's console (the Runtime domain, which keeps no bodies).
 */
export async function openBarePage(
  executable: string,
  args: readonly string[],
  url: string,
  width: number,
  height: number,
  onConsole?: ConsoleListener,
): Promise<BarePage> {
  const profile = mkdtempSync(join(tmpdir(), 'tessera-bare-chromium-'));
  const child: ChildProcess = spawnSupervised(
    executable,
    [...AS_PLAYWRIGHT, ...args, '--headless', '--remote-debugging-pipe', `--user-data-dir=${profile}`, 'about:blank'],
    { stdio: ['ignore', 'ignore', 'ignore', 'pipe', 'pipe'] },
  );
  const toBrowser = child.stdio[3] as Writable;
  const fromBrowser = child.stdio[4] as Readable;
  const waiting = new Map<number, { resolve: (m: Message) => void; reject: (e: Error) => void }>();
  let ended: Error | null = null;
  const end = (why: Error) => {
    ended ??= why;
    for (const w of waiting.values()) w.reject(ended);
    waiting.clear();
  };
  child.once('exit', () => end(new Error('Chromium ended')));
  child.once('error', (err) => end(err));
  // Messages are JSON, each followed by a NUL.
  let pending = '';
  fromBrowser.setEncoding('utf8');
  fromBrowser.on('data', (chunk: string) => {
    pending += chunk;
    for (let at = pending.indexOf('\0'); at >= 0; at = pending.indexOf('\0')) {
      const message = JSON.parse(pending.slice(0, at)) as Message;
      pending = pending.slice(at + 1);
      const line = onConsole && consoleLine(message);
      if (line) onConsole(...line);
      const w = message.id === undefined ? undefined : waiting.get(message.id);
      if (!w) continue;
      waiting.delete(message.id!);
      w.resolve(message);
    }
  });
  fromBrowser.on('error', (err) => end(err));
  toBrowser.on('error', (err) => end(err));
  let last = 0;
  const send = (method: string, params: object = {}, sessionId?: string): Promise<Record<string, unknown>> =>
    new Promise((resolve, reject) => {
      if (ended) return reject(ended);
      const id = ++last;
      waiting.set(id, {
        resolve: (m) => (m.error ? reject(new Error(`${method}: ${m.error.message}`)) : resolve(m.result ?? {})),
        reject,
      });
      toBrowser.write(`${JSON.stringify({ id, method, params, ...(sessionId ? { sessionId } : {}) })}\0`);
    });
  const close = async () => {
    end(new Error('closed'));
    stopGroup(child, 'SIGKILL');
    if (child.exitCode === null && child.signalCode === null) await new Promise((r) => child.once('exit', r));
    rmSync(profile, { recursive: true, force: true });
  };
  try {
    const { targetId } = await send('Target.createTarget', { url: 'about:blank' });
    const { sessionId } = (await send('Target.attachToTarget', { targetId, flatten: true })) as { sessionId: string };
    await send('Emulation.setDeviceMetricsOverride', { width, height, deviceScaleFactor: 1, mobile: false }, sessionId);
    await send('Page.enable', {}, sessionId);
    if (onConsole) await send('Runtime.enable', {}, sessionId);
    await send('Page.navigate', { url }, sessionId);
    const evaluate = async <T>(expression: string): Promise<T> => {
      const r = (await send('Runtime.evaluate', { expression, awaitPromise: true, returnByValue: true }, sessionId)) as {
        result: { value?: T };
        exceptionDetails?: { exception?: { description?: string }; text: string };
      };
      if (r.exceptionDetails) throw new Error(r.exceptionDetails.exception?.description ?? r.exceptionDetails.text);
      return r.result.value as T;
    };
    const waitFor = async (expression: string, timeoutMs: number) => {
      const until = Date.now() + timeoutMs;
      while (!(await evaluate<boolean>(`Boolean(${expression})`))) {
        if (Date.now() > until) throw new Error(`not true within ${timeoutMs} ms: ${expression}`);
        await new Promise((r) => setTimeout(r, 100));
      }
    };
    return { pid: child.pid!, evaluate, waitFor, close };
  } catch (err) {
    await close();
    throw err;
  }
}
