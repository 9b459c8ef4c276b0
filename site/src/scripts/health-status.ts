import type { Health } from '../../../contracts/api/health';
import { describeHealth } from '../ui/health-report';

/** Fills the footer's status line from `GET /api/health`. */
async function showHealth(target: HTMLElement): Promise<void> {
  try {
    const response = await fetch('/api/health', { headers: { Accept: 'application/json' } });
    const report = (await response.json()) as Health;
    target.textContent = describeHealth(report);
    target.dataset['state'] = report.status === 'ok' ? 'ok' : 'degraded';
  } catch {
    target.textContent = 'unreachable (the API did not answer)';
    target.dataset['state'] = 'down';
  }
}

const target = document.getElementById('health-status');
if (target) void showHealth(target);
