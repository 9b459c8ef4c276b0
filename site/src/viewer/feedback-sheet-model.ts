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
export function filterEntries(entries: readonly FeedbackEntry[], text: string, minimum: { quality?: number | undefined; feature?: number | undefined } = {}): FeedbackEntry[] {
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
