/**
 * Sending an upload's objects: a few at a time, each tried again after a failure that may pass (the
 * network, a busy server), never after one that will not (a refused ticket, a checksum that does
 * not match). Pure: the page hands in how one object is sent and how to wait.
 */

/** A failure of one send: `retry` when trying again may help. */
export class SendError extends Error {
  override name = 'SendError';
  constructor(
    message: string,
    readonly retry: boolean,
  ) {
    super(message);
  }
}

/** Whether an HTTP status is worth another try: none (the network), a timeout, too many requests, a server error. */
export function retryable(status: number): boolean {
  return status === 0 || status === 408 || status === 429 || status >= 500;
}

export interface SendOptions {
  concurrency?: number;
  /** Tries per object, the first included. */
  attempts?: number;
  /** Waits before try n + 1 (n from 1): 1, 2, 4 s by default. */
  wait?: (attempt: number) => Promise<void>;
  onSent?: (name: string, sent: number, total: number) => void;
}

const backoff = (attempt: number) => new Promise<void>((resolve) => setTimeout(resolve, 1000 * 2 ** (attempt - 1)));

/** Sends every named object with `send`; rejects with the first failure that retrying did not cure (the others stop). */
export async function sendAll(names: string[], send: (name: string) => Promise<void>, options: SendOptions = {}): Promise<void> {
  const { concurrency = 3, attempts = 4, wait = backoff } = options;
  let next = 0;
  let sent = 0;
  let failed = false;
  const one = async (name: string) => {
    for (let attempt = 1; ; attempt++) {
      try {
        await send(name);
        return;
      } catch (err) {
        const retry = err instanceof SendError ? err.retry : true;
        if (!retry || attempt >= attempts || failed) throw err;
        await wait(attempt);
      }
    }
  };
  const lane = async () => {
    while (next < names.length && !failed) {
      const name = names[next++]!;
      try {
        await one(name);
      } catch (err) {
        failed = true;
        throw err;
      }
      options.onSent?.(name, ++sent, names.length);
    }
  };
  await Promise.all(Array.from({ length: Math.max(1, Math.min(concurrency, names.length)) }, lane));
}
