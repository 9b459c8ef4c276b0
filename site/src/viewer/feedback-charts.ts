import { BarController, BarElement, CategoryScale, Chart, Legend, LinearScale, LineController, LineElement, PointElement, Tooltip } from 'chart.js';
import type { FeedbackEntry } from './feedback-feed';
import { chartSeries } from './feedback-sheet-model';

Chart.register(LineController, BarController, LineElement, PointElement, BarElement, CategoryScale, LinearScale, Legend, Tooltip);

const COLOURS = { quality: '#0b6bcb', feature: '#c2410c' };

/** The paper's Fig. 7: quality and feature ranks per reviewer, as a line or a column chart (Chart.js). */
export function createRankChart(canvas: HTMLCanvasElement, type: 'line' | 'bar'): { update(entries: readonly FeedbackEntry[]): void; png(): string } {
  const chart = new Chart<'line' | 'bar', number[], string>(canvas, {
    type,
    data: {
      labels: [] as string[],
      datasets: [
        { label: 'Quality rank', data: [], borderColor: COLOURS.quality, backgroundColor: COLOURS.quality },
        { label: 'Feature rank', data: [], borderColor: COLOURS.feature, backgroundColor: COLOURS.feature },
      ],
    },
    options: {
      animation: false,
      maintainAspectRatio: false,
      scales: { y: { min: 0, max: 100, title: { display: true, text: 'Rank (1 to 100)' } }, x: { title: { display: true, text: 'Reviewer' } } },
      plugins: { legend: { position: 'bottom' } },
    },
    // A white background, so the exported PNG is readable anywhere.
    plugins: [
      {
        id: 'background',
        beforeDraw: (c) => {
          const { ctx } = c;
          ctx.save();
          ctx.fillStyle = '#ffffff';
          ctx.fillRect(0, 0, c.width, c.height);
          ctx.restore();
        },
      },
    ],
  });
  return {
    update(entries) {
      const series = chartSeries(entries);
      chart.data.labels = series.labels;
      chart.data.datasets[0]!.data = series.quality;
      chart.data.datasets[1]!.data = series.feature;
      chart.update();
      canvas.dataset['points'] = String(series.labels.length);
      canvas.setAttribute('aria-label', `${type === 'line' ? 'Line' : 'Column'} chart of the quality and feature ranks of ${series.labels.length} entries`);
    },
    png: () => chart.toBase64Image('image/png'),
  };
}
