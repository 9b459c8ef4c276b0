/** The shape of `GET /api/health`'s answer. */
export interface HealthReport {
  status: 'ok' | 'degraded';
  d1: { ok: boolean; ms: number };
  r2: { ok: boolean; ms: number };
}

/** One line for people: "D1 ok (3 ms) · R2 ok (1 ms)". */
export function describeHealth(report: HealthReport): string {
  const part = (name: string, probe: { ok: boolean; ms: number }) =>
    `${name} ${probe.ok ? 'ok' : 'failing'} (${probe.ms} ms)`;
  return `${part('D1', report.d1)} · ${part('R2', report.r2)}`;
}
