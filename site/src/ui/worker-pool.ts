/**
 * A few workers taking jobs as they free up: each job goes to the least busy one, its answer (or its
 * error, with the error's name) comes back by id. The worker side is `serveJobs`. A job may send
 * parts of its answer ahead of it, each with buffers that come back to its worker once the part
 * is taken, so a worker can hand on a large answer piece by piece through a few buffers.
 */

/** What a worker answers to job `id`: a part of it (with the buffers it moved), its answer or its error. */
type Answer<Out> =
  { id: number; part: unknown; buffers: ArrayBuffer[] } | { id: number; out: Out } | { id: number; error: string; name: string };

/** What the pool posts to a worker: a job, or buffers of its parts given back. */
type Request<In> = { id: number; job: In; parts: boolean } | { back: ArrayBuffer[] };

export interface WorkerPool<In, Out> {
  /**
   * Runs one job; `transfer` moves its buffers to the worker. Each part the job sends goes to
   * `onPart`, in order, and its buffers go back to the worker once `onPart` is done (or its promise
   * settles); the job's answer comes after its parts are taken, and a part that failed fails it.
   */
  run(job: In, transfer?: Transferable[], onPart?: (part: unknown) => void | Promise<void>): Promise<Out>;
  readonly size: number;
  close(): void;
}

export interface PoolOptions {
  /** `size` workers made by `make`. */
  size: number;
  make: () => Worker;
  /** A job's error as what it was (an error class crosses the thread boundary by its name). */
  failure: (message: string, name: string) => Error;
  /** What the jobs of a worker that stopped fail with. */
  stopped: string;
  /**
   * Ends the workers once no job has been waiting for this long (their memory goes with them), and
   * starts them again for the next job; absent: they stay until `close`.
   */
  idleMs?: number;
}

export function workerPool<In, Out>({ size, make, failure, stopped, idleMs }: PoolOptions): WorkerPool<In, Out> {
  let workers: Worker[] = [];
  const busy = new Map<Worker, number>();
  const waiting = new Map<
    number,
    {
      resolve: (out: Out) => void;
      reject: (err: Error) => void;
      worker: Worker;
      onPart?: (part: unknown) => void | Promise<void>;
      // The parts taken so far, one after another, and the first of them that failed.
      parts: Promise<void>;
      failed?: Error;
    }
  >();
  let next = 0;
  let idle: ReturnType<typeof setTimeout> | undefined;
  const end = () => {
    for (const w of workers) w.terminate();
    workers = [];
    busy.clear();
    for (const job of waiting.values()) job.reject(new Error(stopped));
    waiting.clear();
  };
  const start = () => {
    workers = Array.from({ length: size }, make);
    for (const worker of workers) {
      busy.set(worker, 0);
      worker.addEventListener('message', (event: MessageEvent<Answer<Out>>) => {
        const answer = event.data;
        const job = waiting.get(answer.id);
        if (!job) return;
        if ('part' in answer) {
          const take = async () => {
            try {
              if (!job.failed) await job.onPart?.(answer.part);
            } catch (err) {
              job.failed ??= err instanceof Error ? err : new Error(String(err));
            }
            // (A buffer moved on by onPart is no longer here to give back.)
            const back = answer.buffers.filter((b) => b.byteLength > 0);
            worker.postMessage({ back } satisfies Request<In>, back);
          };
          job.parts = job.parts.then(take);
          return;
        }
        waiting.delete(answer.id);
        busy.set(worker, busy.get(worker)! - 1);
        void job.parts.then(() => {
          if (job.failed) job.reject(job.failed);
          else if ('out' in answer) job.resolve(answer.out);
          else job.reject(failure(answer.error, answer.name));
        });
        if (idleMs !== undefined && waiting.size === 0) idle = setTimeout(end, idleMs);
      });
      worker.addEventListener('error', (event) => {
        event.preventDefault();
        for (const [id, job] of waiting) {
          if (job.worker !== worker) continue;
          waiting.delete(id);
          job.reject(new Error(stopped));
        }
      });
    }
  };
  return {
    size,
    run: (job, transfer = [], onPart) =>
      new Promise((resolve, reject) => {
        clearTimeout(idle);
        if (workers.length === 0) start();
        const worker = workers.reduce((a, b) => (busy.get(b)! < busy.get(a)! ? b : a));
        const id = next++;
        busy.set(worker, busy.get(worker)! + 1);
        waiting.set(id, { resolve, reject, worker, ...(onPart ? { onPart } : {}), parts: Promise.resolve() });
        worker.postMessage({ id, job, parts: onPart !== undefined } satisfies Request<In>, transfer);
      }),
    close: () => {
      clearTimeout(idle);
      end();
    },
  };
}

/** What a job's handler may do beside answering: send parts ahead of the answer (WorkerPool.run). */
export interface JobParts {
  /** Whether the job's caller takes parts (gave `onPart`); where not, the handler answers whole. */
  readonly taken: boolean;
  /** Posts a part of the answer, moving `buffers` to the pool; they come back (`returned`) once it is taken. */
  send(part: unknown, buffers: ArrayBuffer[]): void;
  /** The next buffer of a part that came back (of any job of this worker), waiting for one. */
  returned(): Promise<ArrayBuffer>;
}

/** The side of a worker that the pool talks to (the worker's own global scope, or a port in tests). */
export interface JobScope {
  addEventListener(type: 'message', listener: (event: MessageEvent) => void): void;
  postMessage(message: unknown, transfer?: Transferable[]): void;
}

/**
 * A worker's side of the pool: each job through `handle`, its answer posted back with the buffers
 * `handle` names, and its parts through `parts`.
 */
export function serveJobs<In, Out>(
  handle: (job: In, parts: JobParts) => Promise<{ out: Out; transfer: Transferable[] }>,
  scope: JobScope = self as unknown as JobScope,
): void {
  const back: ArrayBuffer[] = [];
  const wanting: Array<(buffer: ArrayBuffer) => void> = [];
  scope.addEventListener('message', (event: MessageEvent<Request<In>>) => {
    const request = event.data;
    if ('back' in request) {
      for (const buffer of request.back) {
        const want = wanting.shift();
        if (want) want(buffer);
        else back.push(buffer);
      }
      return;
    }
    const { id, job } = request;
    const parts: JobParts = {
      taken: request.parts,
      send: (part, buffers) => scope.postMessage({ id, part, buffers } satisfies Answer<Out>, buffers),
      returned: () => {
        const buffer = back.shift();
        return buffer ? Promise.resolve(buffer) : new Promise((resolve) => wanting.push(resolve));
      },
    };
    handle(job, parts).then(
      ({ out, transfer }) => scope.postMessage({ id, out }, transfer),
      (err: unknown) => scope.postMessage({ id, error: String((err as Error)?.message ?? err), name: (err as Error)?.name ?? 'Error' }),
    );
  });
}
