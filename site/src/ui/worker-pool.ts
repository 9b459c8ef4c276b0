/**
 * A few workers taking jobs as they free up: each job goes to the least busy one, its answer (or its
 * error, with the error's name) comes back by id. The worker side is `serveJobs`.
 */

/** What a worker answers to job `id`. */
type Answer<Out> = { id: number; out: Out } | { id: number; error: string; name: string };

export interface WorkerPool<In, Out> {
  /** Runs one job; `transfer` moves its buffers to the worker. */
  run(job: In, transfer?: Transferable[]): Promise<Out>;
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
  const waiting = new Map<number, { resolve: (out: Out) => void; reject: (err: Error) => void; worker: Worker }>();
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
        const job = waiting.get(event.data.id);
        if (!job) return;
        waiting.delete(event.data.id);
        busy.set(worker, busy.get(worker)! - 1);
        if ('out' in event.data) job.resolve(event.data.out);
        else job.reject(failure(event.data.error, event.data.name));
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
    run: (job, transfer = []) =>
      new Promise((resolve, reject) => {
        clearTimeout(idle);
        if (workers.length === 0) start();
        const worker = workers.reduce((a, b) => (busy.get(b)! < busy.get(a)! ? b : a));
        const id = next++;
        busy.set(worker, busy.get(worker)! + 1);
        waiting.set(id, { resolve, reject, worker });
        worker.postMessage({ id, job }, transfer);
      }),
    close: () => {
      clearTimeout(idle);
      end();
    },
  };
}

/** A worker's side of the pool: each job through `handle`, its answer posted back with the buffers `handle` names. */
export function serveJobs<In, Out>(handle: (job: In) => Promise<{ out: Out; transfer: Transferable[] }>): void {
  // A dedicated worker's scope (typed here by what is used: this module is compiled with the DOM's types).
  const scope = self as unknown as {
    addEventListener(type: 'message', listener: (event: MessageEvent<{ id: number; job: In }>) => void): void;
    postMessage(message: unknown, transfer?: Transferable[]): void;
  };
  scope.addEventListener('message', (event) => {
    const { id, job } = event.data;
    handle(job).then(
      ({ out, transfer }) => scope.postMessage({ id, out }, transfer),
      (err: unknown) => scope.postMessage({ id, error: String((err as Error)?.message ?? err), name: (err as Error)?.name ?? 'Error' }),
    );
  });
}
