import { describe, expect, it } from 'vitest';
import { retryable, sendAll, SendError } from '../../../site/src/admin/upload-model';

const noWait = async () => undefined;

describe('sending an upload', () => {
  it('sends every object, at most `concurrency` at once, and says each as it is sent', async () => {
    let inFlight = 0;
    let most = 0;
    const said: string[] = [];
    await sendAll(
      ['a', 'b', 'c', 'd', 'e'],
      async () => {
        most = Math.max(most, ++inFlight);
        await new Promise((r) => setTimeout(r, 5));
        inFlight--;
      },
      { concurrency: 2, onSent: (name, sent, total) => said.push(`${name} ${sent}/${total}`) },
    );
    expect(most).toBe(2);
    expect(said.map((s) => s.split(' ')[1])).toEqual(['1/5', '2/5', '3/5', '4/5', '5/5']);
    expect(said.map((s) => s[0]).sort()).toEqual(['a', 'b', 'c', 'd', 'e']);
  });

  it('tries again after a failure that may pass, up to its attempts, and not after one that will not', async () => {
    const tries: Record<string, number> = {};
    await sendAll(
      ['flaky'],
      async (name) => {
        tries[name] = (tries[name] ?? 0) + 1;
        if (tries[name]! < 3) throw new SendError('busy', true);
      },
      { wait: noWait },
    );
    expect(tries['flaky']).toBe(3);
    const waits: number[] = [];
    await expect(
      sendAll(['down'], async () => Promise.reject(new SendError('unreachable', true)), {
        attempts: 4,
        wait: async (n) => void waits.push(n),
      }),
    ).rejects.toThrow('unreachable');
    expect(waits).toEqual([1, 2, 3]);
    let refused = 0;
    await expect(
      sendAll(['bad', 'next'], async () => (refused++, Promise.reject(new SendError('checksum', false))), { concurrency: 1, wait: noWait }),
    ).rejects.toThrow('checksum');
    expect(refused).toBe(1);
  });

  it('classes statuses: the network, timeouts, throttling and server errors pass; refusals do not', () => {
    expect([0, 408, 429, 500, 503].every(retryable)).toBe(true);
    expect([400, 403, 404, 409, 410, 413, 415].some(retryable)).toBe(false);
  });
});
