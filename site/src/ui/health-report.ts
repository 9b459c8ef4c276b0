import type { Health, ProbeResult } from '../../../contracts/api/health';

/** One line for people: "D1 ok (3 ms) · R2 ok (1 ms)". */
export function describeHealth(report: Health): string {
  const part = (name: string, probe: ProbeResult) => `${name} ${probe.ok ? 'ok' : 'failing'} (${probe.ms} ms)`;
  return `${part('D1', report.d1)} · ${part('R2', report.r2)}`;
}
