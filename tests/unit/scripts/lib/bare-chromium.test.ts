import { existsSync } from 'node:fs';
import { afterEach, describe, expect, it } from 'vitest';
import { openBarePage, type BarePage } from '../../../../scripts/lib/bare-chromium';
import { CHROMIUM, CHROMIUM_ARGS } from '../../../../scripts/lib/chromium';
import { alive } from './alive';

// A real Chromium: starting one takes seconds on a busy machine, so each test has minutes.
const SLOW = 180_000;
const PAGE = `data:text/html,${encodeURIComponent('<body><script>setTimeout(() => (document.body.dataset.ready = "yes"), 300)</script></body>')}`;

let open: BarePage | undefined;
afterEach(async () => {
  await open?.close();
  open = undefined;
});

describe.skipIf(!existsSync(CHROMIUM))('a bare Chromium page', () => {
  it(
    'waits for the page, gives a script’s awaited value, and a thrown error’s message',
    async () => {
      open = await openBarePage(CHROMIUM, CHROMIUM_ARGS, PAGE, 640, 480);
      await open.waitFor(`document.body?.dataset.ready === 'yes'`, SLOW);
      expect(await open.evaluate('new Promise((r) => setTimeout(() => r({ width: innerWidth, sum: 2 + 3 }), 10))')).toEqual({
        width: 640,
        sum: 5,
      });
      await expect(open.evaluate(`Promise.reject(new Error('refused here'))`)).rejects.toThrow('refused here');
      await expect(open.waitFor('false', 300)).rejects.toThrow('not true within 300 ms');
    },
    SLOW,
  );

  it(
    'tells its listener what the page logs and what it throws uncaught',
    async () => {
      const heard: string[] = [];
      open = await openBarePage(CHROMIUM, CHROMIUM_ARGS, 'about:blank', 320, 240, (type, text) => heard.push(`${type}: ${text}`));
      await open.evaluate(`console.warn('careful', 7); setTimeout(() => { throw new Error('nobody caught this'); }, 0); 1`);
      await open.waitFor(`new Promise((r) => setTimeout(() => r(true), 200))`, SLOW);
      expect(heard).toContain('warning: careful 7');
      expect(heard.some((line) => line.startsWith('pageerror: Error: nobody caught this'))).toBe(true);
    },
    SLOW,
  );

  it(
    'ends its browser on close, after which nothing more is sent',
    async () => {
      const page = await openBarePage(CHROMIUM, CHROMIUM_ARGS, 'about:blank', 320, 240);
      expect(alive(page.pid)).toBe(true);
      await page.close();
      expect(alive(page.pid)).toBe(false);
      await expect(page.evaluate('1')).rejects.toThrow('closed');
    },
    SLOW,
  );
});
