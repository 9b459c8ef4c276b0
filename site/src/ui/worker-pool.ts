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

/**
 * `size` workers made by `make`. A job's error comes back as `failure(message, name)`, so an
 * error class crosses the thread boundary as what it was; a worker that stops fails its jobs with
 * `stopped`.
 */
export function workerPool<In, Out>(
  make: () => Worker,
  size: number,
  failure: (message: string, name: string) => Error,
  stopped: string,
): WorkerPool<In, Out> {
  const workers = Array.from({ length: size }, make);
  const busy = new Map<Worker, number>(workers.map((w) => [w, 0]));
  const waiting = new Map<number, { resolve: (out: Out) => void; reject: (err: Error) => void; worker: Worker }>();
  let next = 0;
  for (const worker of workers) {
    worker.addEventListener('message', (event: MessageEvent<Answer<Out>>) => {
      const job = waiting.get(event.data.id);
      if (!job) return;
      waiting.delete(event.data.id);
      busy.set(worker, busy.get(worker)! - 1);
      if ('out' in event.data) job.resolve(event.data.out);
      else job.reject(failure(event.data.error, event.data.name));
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
  return {
    size,
    run: (job, transfer = []) =>
      new Promise((resolve, reject) => {
        const worker = workers.reduce((a, b) => (busy.get(b)! < busy.get(a)! ? b : a));
        const id = next++;
        busy.set(worker, busy.get(worker)! + 1);
        waiting.set(id, { resolve, reject, worker });
        worker.postMessage({ id, job }, transfer);
      }),
    close: () => {
      for (const w of workers) w.terminate();
      for (const job of waiting.values()) job.reject(new Error(stopped));
      waiting.clear();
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
