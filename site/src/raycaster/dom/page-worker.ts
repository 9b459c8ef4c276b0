/// <reference lib="webworker" />
/** One of the viewer's page workers: a montage page checked and decoded (page-decode.ts) off the main thread. */
import { serveJobs } from '../../ui/worker-pool';
import { decodePage, type DecodedPage, type PageJob } from '../page-decode';

serveJobs<PageJob, DecodedPage>(async (job) => {
  const out = await decodePage(job);
  // (The ranges are views of the codes' buffer.)
  return { out, transfer: [out.codes.buffer, out.bytes.buffer] };
});
