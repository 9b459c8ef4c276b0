import {
  BarController,
  BarElement,
  CategoryScale,
  Chart,
  Legend,
  LinearScale,
  LineController,
  LineElement,
  PointElement,
  Tooltip,
} from 'chart.js';
import type { FeedbackEntry } from './feedback-feed';
import { CHART_LABEL_LIMIT, chartSeries, movingMeans, rankHistogram } from './feedback-sheet-model';

Chart.register(LineController, BarController, LineElement, PointElement, BarElement, CategoryScale, LinearScale, Legend, Tooltip);

const COLOURS = { quality: '#0b6bcb', feature: '#c2410c' };

/**
 * The paper's Fig. 7: quality and feature ranks per reviewer, as a line or a column chart
 * (Chart.js). Past CHART_LABEL_LIMIT entries one point per reviewer is a thicket: the line chart
 * then draws both ranks over time as a moving mean of 20, the column chart how many gave each rank
 * (in bins of ten).
 */
export function createRankChart(
  canvas: HTMLCanvasElement,
  type: 'line' | 'bar',
): { update(entries: readonly FeedbackEntry[]): void; png(): string } {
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
      scales: {
        y: { min: 0, max: 100, title: { display: true, text: 'Rank (1 to 100)' } },
        x: { title: { display: true, text: 'Reviewer' } },
      },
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
      const crowded = entries.length > CHART_LABEL_LIMIT;
      const series = !crowded ? chartSeries(entries) : type === 'line' ? movingMeans(entries, 20) : rankHistogram(entries);
      const what = !crowded
        ? 'per entry'
        : type === 'line'
          ? 'over time, as a moving mean of 20 entries'
          : 'as a distribution (entries per rank, in bins of ten)';
      chart.data.labels = series.labels;
      chart.data.datasets[0]!.data = series.quality;
      chart.data.datasets[1]!.data = series.feature;
      const scales = chart.options.scales as Record<
        'x' | 'y',
        { min?: number | undefined; max?: number | undefined; title: { display: boolean; text: string } }
      >;
      scales.x.title.text = !crowded ? 'Reviewer' : type === 'line' ? 'Submitted (date)' : 'Rank';
      scales.y.title.text = crowded && type === 'bar' ? 'Entries' : 'Rank (1 to 100)';
      scales.y.max = crowded && type === 'bar' ? undefined : 100;
      chart.update();
      canvas.dataset['points'] = String(series.labels.length);
      canvas.dataset['mode'] = !crowded ? 'entries' : type === 'line' ? 'trend' : 'distribution';
      canvas.setAttribute(
        'aria-label',
        `${type === 'line' ? 'Line' : 'Column'} chart of the quality and feature ranks of ${entries.length} entries, ${what}`,
      );
    },
    png: () => chart.toBase64Image('image/png'),
  };
}
