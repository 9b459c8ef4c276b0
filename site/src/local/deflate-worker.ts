/// <reference lib="webworker" />
/** One of the converter's deflate workers: pako's segment deflate (png.ts), off the converter's own thread. */
import { pakoSegment, type DeflateSettings } from '../../../converter/png';

interface Job {
  id: number;
  bytes: Uint8Array;
  settings: DeflateSettings;
  last: boolean;
}

self.addEventListener('message', (event: MessageEvent<Job>) => {
  const { id, bytes, settings, last } = event.data;
  pakoSegment(bytes, settings, last).then(
    (out) => (self as unknown as DedicatedWorkerGlobalScope).postMessage({ id, out }, [out.buffer]),
    (err: unknown) => (self as unknown as DedicatedWorkerGlobalScope).postMessage({ id, error: String((err as Error).message ?? err) }),
  );
});
