/// <reference lib="webworker" />
/** One of the converter's deflate workers: pako's segment deflate (png.ts), off the converter's own thread. */
import { pakoSegment, type DeflateSettings } from '../../../converter/png';
import { serveJobs } from '../ui/worker-pool';

export interface DeflateJob {
  bytes: Uint8Array;
  settings: DeflateSettings;
  last: boolean;
}

serveJobs<DeflateJob, Uint8Array>(async ({ bytes, settings, last }) => {
  const out = await pakoSegment(bytes, settings, last);
  return { out, transfer: [out.buffer] };
});
