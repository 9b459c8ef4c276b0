import type { ProbeResult } from '../../../contracts/api/health';

async function timed(probe: () => Promise<string>): Promise<ProbeResult> {
  const start = Date.now();
  try {
    const detail = await probe();
    return { ok: true, ms: Date.now() - start, detail };
  } catch (err) {
    console.error('health probe failed', err);
    return { ok: false, ms: Date.now() - start };
  }
}

/** A real D1 query: counts the tables the migrations created. */
export function probeD1(db: D1Database): Promise<ProbeResult> {
  return timed(async () => {
    const row = await db
      .prepare("SELECT count(*) AS n FROM sqlite_master WHERE type = 'table' AND name IN ('users', 'datasets', 'feedback')")
      .first<{ n: number }>();
    if (!row || row.n !== 3) throw new Error('schema not applied');
    return 'schema present';
  });
}

/** A real R2 call: lists at most one object of the montage bucket. */
export function probeR2(bucket: R2Bucket): Promise<ProbeResult> {
  return timed(async () => {
    const listed = await bucket.list({ limit: 1 });
    return listed.objects.length > 0 ? 'bucket has objects' : 'bucket empty';
  });
}
