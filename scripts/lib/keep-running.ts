/** A server that can end on its own: `exited` resolves when it has, `stop` ends it. */
export interface Running {
  exited: Promise<unknown>;
  stop(): void;
}

export interface Kept<T extends Running> {
  /** The server running now (another one after each restart). */
  current(): T;
  /** Ends it for good: no restart follows. */
  stop(): void;
}

/**
 * Starts a server and starts it again each time it ends on its own, at most `restarts` times (then
 * `onGiveUp`). Why: wrangler dev now and then dies under a long browser run ("Network connection
 * lost" in its proxy worker, then exit), and every test after it would fail against a closed port;
 * its D1, R2 and Durable Objects persist on disk, so the one started again serves the same state.
 */
export async function keepRunning<T extends Running>(
  start: () => Promise<T>,
  options: { restarts: number; onRestart?: (n: number) => void; onGiveUp?: (err: unknown) => void },
): Promise<Kept<T>> {
  let server = await start();
  let stopped = false;
  let restarts = 0;
  void (async () => {
    for (;;) {
      await server.exited;
      if (stopped) return;
      if (restarts === options.restarts) return options.onGiveUp?.(new Error(`the server ended ${restarts + 1} times`));
      restarts++;
      options.onRestart?.(restarts);
      try {
        server = await start();
      } catch (err) {
        return options.onGiveUp?.(err);
      }
      if (stopped) server.stop();
    }
  })();
  return {
    current: () => server,
    stop() {
      stopped = true;
      server.stop();
    },
  };
}
