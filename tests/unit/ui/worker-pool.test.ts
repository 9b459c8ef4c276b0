import { describe, expect, it } from 'vitest';
import { serveJobs, workerPool, type JobParts, type JobScope } from '../../../site/src/ui/worker-pool';

/**
 * A "worker" whose side runs `handle` in this thread behind a real message channel, so buffers
 * move (and are detached) as between threads.
 */
function channelWorker(handle: Parameters<typeof serveJobs<number, string>>[0]): Worker {
  const { port1, port2 } = new MessageChannel();
  serveJobs(handle, port2 as unknown as JobScope);
  port1.start();
  port2.start();
  return Object.assign(port1, {
    terminate: () => {
      port1.close();
      port2.close();
    },
  }) as unknown as Worker;
}

/** A job of `n` parts sent through at most two buffers, each part a buffer of 4 bytes holding its number. */
function partsThroughTwoBuffers(counts: { made: number }) {
  return async (n: number, parts: JobParts) => {
    // A caller without onPart takes the answer whole.
    if (!parts.taken) return { out: `whole ${n}`, transfer: [] };
    const free: ArrayBuffer[] = [];
    for (let i = 0; i < n; i++) {
      let buffer = free.pop();
      if (!buffer && counts.made < 2) (buffer = new ArrayBuffer(4)), counts.made++;
      buffer ??= await parts.returned();
      new Uint32Array(buffer)[0] = i;
      parts.send({ index: i, bytes: new Uint32Array(buffer) }, [buffer]);
    }
    return { out: `sent ${n}`, transfer: [] };
  };
}

/** A pool of one such worker, and how many buffers it made. */
function twoBufferPool() {
  const counts = { made: 0 };
  const pool = workerPool<number, string>({
    size: 1,
    make: () => channelWorker(partsThroughTwoBuffers(counts)),
    failure: (message) => new Error(message),
    stopped: 'stopped',
  });
  return { pool, counts };
}

describe('the worker pool', () => {
  it('takes a job’s parts in order before its answer, and gives their buffers back for the next parts', async () => {
    const { pool, counts } = twoBufferPool();
    const taken: number[] = [];
    const answer = await pool.run(7, [], async (part) => {
      const { index, bytes } = part as { index: number; bytes: Uint32Array };
      expect(bytes[0]).toBe(index);
      // Taken slowly: the answer still waits for every part.
      await new Promise((go) => setTimeout(go, 2));
      taken.push(index);
    });
    expect(answer).toBe('sent 7');
    expect(taken).toEqual([0, 1, 2, 3, 4, 5, 6]);
    // Seven parts went through the two buffers the worker made (each came back, was used again).
    expect(counts.made).toBe(2);
    // Without onPart the worker is told so, and answers the job whole.
    expect(await pool.run(3)).toBe('whole 3');
    pool.close();
  });

  it('fails a job whose part failed, with that error, and still gives the part’s buffer back', async () => {
    const { pool, counts } = twoBufferPool();
    const refused = pool.run(5, [], (part) => {
      if ((part as { index: number }).index === 1) throw new RangeError('no room for it');
    });
    await expect(refused).rejects.toThrow(RangeError);
    // The worker got its buffers back and finished; the next job runs on the same two.
    expect(await pool.run(4, [], () => undefined)).toBe('sent 4');
    expect(counts.made).toBe(2);
    pool.close();
  });
});
