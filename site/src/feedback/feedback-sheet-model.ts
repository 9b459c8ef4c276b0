import type { FeedbackEntry } from './feedback-feed';

export type SortKey = 'name' | 'account' | 'email' | 'phone' | 'quality' | 'feature' | 'comments' | 'createdAt';
export type SortDirection = 'ascending' | 'descending';

const collator = new Intl.Collator(undefined, { sensitivity: 'base', numeric: true });

/** Entries sorted by a column (text by the locale, numbers and times numerically), stable by seq. */
export function sortEntries(entries: readonly FeedbackEntry[], key: SortKey, direction: SortDirection): FeedbackEntry[] {
  const sign = direction === 'ascending' ? 1 : -1;
  return [...entries].sort((a, b) => {
    const x = a[key] ?? '';
    const y = b[key] ?? '';
    const order = typeof x === 'number' && typeof y === 'number' ? x - y : collator.compare(String(x), String(y));
    return order * sign || a.seq - b.seq;
  });
}

/**
 * Entries whose name, account, email, phone or comments contain every word of the filter (any case), and
 * whose ranks are at least the given minimums.
 */
export function filterEntries(
  entries: readonly FeedbackEntry[],
  text: string,
  minimum: { quality?: number | undefined; feature?: number | undefined } = {},
): FeedbackEntry[] {
  const words = text.toLocaleLowerCase().split(/\s+/).filter(Boolean);
  return entries.filter((e) => {
    if (minimum.quality !== undefined && e.quality < minimum.quality) return false;
    if (minimum.feature !== undefined && e.feature < minimum.feature) return false;
    const haystack = [e.name, e.account ?? '', e.email ?? '', e.phone ?? '', e.comments].join('\n').toLocaleLowerCase();
    return words.every((w) => haystack.includes(w));
  });
}

/** The charts' series: one point per entry in submission order, labelled by reviewer. */
export function chartSeries(entries: readonly FeedbackEntry[]): { labels: string[]; quality: number[]; feature: number[] } {
  const ordered = [...entries].sort((a, b) => a.seq - b.seq);
  const seen = new Map<string, number>();
  const labels = ordered.map((e) => {
    const n = (seen.get(e.name) ?? 0) + 1;
    seen.set(e.name, n);
    return n === 1 ? e.name : `${e.name} (${n})`;
  });
  return { labels, quality: ordered.map((e) => e.quality), feature: ordered.map((e) => e.feature) };
}

/** One page of a list (1-based, clamped to the pages there are) and how many pages there are. */
export function pageOf<T>(items: readonly T[], page: number, size: number): { items: T[]; page: number; pages: number } {
  const pages = Math.max(1, Math.ceil(items.length / size));
  const at = Math.min(pages, Math.max(1, Math.floor(page)));
  return { items: items.slice((at - 1) * size, at * size), page: at, pages };
}

/** Above this many entries a chart stops labelling each one: ranks are binned, or drawn over time as a moving mean. */
export const CHART_LABEL_LIMIT = 40;

/** How many entries gave each rank, in bins of ten (1–10 … 91–100). */
export function rankHistogram(entries: readonly FeedbackEntry[], bins = 10): { labels: string[]; quality: number[]; feature: number[] } {
  const width = 100 / bins;
  const labels = Array.from({ length: bins }, (_, i) => `${Math.round(i * width) + 1}–${Math.round((i + 1) * width)}`);
  const count = (rank: 'quality' | 'feature') => {
    const counts = new Array<number>(bins).fill(0);
    for (const e of entries) counts[Math.min(bins - 1, Math.floor((e[rank] - 1) / width))]!++;
    return counts;
  };
  return { labels, quality: count('quality'), feature: count('feature') };
}

/**
 * Both ranks over time: the mean of the last `window` entries at each entry, in submission order,
 * labelled by the entry's date (the mean of fewer at the start).
 */
export function movingMeans(entries: readonly FeedbackEntry[], window = 20): { labels: string[]; quality: number[]; feature: number[] } {
  const ordered = [...entries].sort((a, b) => a.seq - b.seq);
  const mean = (rank: 'quality' | 'feature') => {
    let sum = 0;
    return ordered.map((e, i) => {
      sum += e[rank];
      if (i >= window) sum -= ordered[i - window]![rank];
      return sum / Math.min(i + 1, window);
    });
  };
  return {
    labels: ordered.map((e) => new Date(e.createdAt).toISOString().slice(0, 10)),
    quality: mean('quality'),
    feature: mean('feature'),
  };
}
