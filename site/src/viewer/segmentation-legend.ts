/**
 * The legend of a segmentation: per segment its colour (editable), a "show" box, name, volume,
 * mean ± SD and voxels, "Only this one" and "Go to"; on a served study its verdicts, and for a
 * reviewer their own verdict with a comment. It draws what it is given and reports what
 * the reader did; the panel decides what follows.
 */
import type { Segment } from '../../../contracts/segmentation';
import { button, el } from '../ui/dom';
import { VERDICT_NAMES, VERDICTS, type Verdict } from '../../../contracts/verdicts';
import type { VerdictEntry } from '../../../contracts/api/verdicts';
import type { SegmentReviews } from './segment-reviews';
import { formatMeanSd, formatMl, hexOf, rgbOf, type LayerDisplay, type Rgb } from './segmentation-model';
import { summarise, summaryText, verdictLine } from './verdict-summary';

export interface LegendActions {
  show(k: number, on: boolean): void;
  colour(k: number, c: Rgb): void;
  only(k: number): void;
  goTo(k: number): void;
}

/** The verdicts of a served study's segmentation, and what the reader may do with them. */
export interface LegendReview {
  segmentation: string;
  reviews: SegmentReviews;
  /** Says how a change went (the section's status line). */
  say(message: string): void;
  /** The study's marks, for a verdict's "mark showing where", and how one is shown. */
  marks(): Array<{ id: string; text: string }>;
  showMark(id: string): void;
}

/** One verdict's line; with the mark it points at, a button that shows it. */
function verdictParagraph(v: VerdictEntry, s: Segment, r: LegendReview): HTMLElement {
  const line = el('p', { className: 'meta', textContent: verdictLine(v) }, { 'data-verdict': v.verdict });
  const mark = v.mark ? r.marks().find((m) => m.id === v.mark) : undefined;
  if (mark)
    line.append(
      ' ',
      button('Show the mark', `Show ${v.author ?? 'a deleted account'}'s mark on ${s.name}: ${mark.text}`, () => r.showMark(mark.id)),
    );
  return line;
}

/** A segment's verdicts (summary and each line), and for a reviewer, their own verdict's controls. */
function reviewBlock(s: Segment, r: LegendReview): HTMLElement {
  const on = r.reviews.verdicts.filter((v) => v.segmentation === r.segmentation && v.segment === s.value);
  const block = el(
    'div',
    { className: 'seg-review' },
    {},
    el('p', { className: 'meta seg-verdicts', textContent: `Verdicts: ${summaryText(summarise(on, r.segmentation, s.value))}` }),
    ...on.map((v) => verdictParagraph(v, s, r)),
  );
  if (!r.reviews.canReview) return block;
  const mine = on.find((v) => v.mine);
  const choice = el(
    'select',
    {},
    { 'aria-label': `Your verdict on ${s.name}` },
    el('option', { value: '', textContent: 'No verdict' }),
    ...VERDICTS.map((v) => el('option', { value: v, textContent: VERDICT_NAMES[v] })),
  );
  choice.value = mine?.verdict ?? '';
  const comment = el('input', { type: 'text', maxLength: 2000, value: mine?.comment ?? '' }, { 'aria-label': `Comment on ${s.name}` });
  const marks = r.marks();
  const mark = el(
    'select',
    {},
    { 'aria-label': `Mark showing where on ${s.name}` },
    el('option', { value: '', textContent: 'No mark' }),
    ...marks.map((m) => el('option', { value: m.id, textContent: m.text })),
  );
  mark.value = mine?.mark && marks.some((m) => m.id === mine.mark) ? mine.mark : '';
  const save = button('Save verdict', `Save verdict on ${s.name}`, async () => {
    if (!choice.value && !mine) {
      r.say(`Choose a verdict on ${s.name} first.`);
      return;
    }
    try {
      if (choice.value) await r.reviews.set(r.segmentation, s.value, choice.value as Verdict, comment.value, mark.value || null);
      else await r.reviews.withdraw(r.segmentation, s.value);
      r.say(choice.value ? `Your verdict on ${s.name} is saved.` : `Your verdict on ${s.name} is withdrawn.`);
    } catch (err) {
      r.say(err instanceof Error ? err.message : `Your verdict on ${s.name} was not saved.`);
    }
  });
  block.append(el('span', { className: 'seg-actions' }, {}, choice, comment, ...(marks.length ? [mark] : []), save));
  return block;
}

function row(s: Segment, k: number, d: LayerDisplay, unit: string, actions: LegendActions, review: LegendReview | null): HTMLLIElement {
  const colour = el('input', { type: 'color', value: hexOf(d.colours[k]!) }, { 'aria-label': `Colour of ${s.name}` });
  colour.addEventListener('input', () => {
    const c = rgbOf(colour.value);
    if (c) actions.colour(k, c);
  });
  const show = el('input', { type: 'checkbox', checked: d.visible[k]! });
  show.addEventListener('change', () => actions.show(k, show.checked));
  const name = el('label', { className: 'inline seg-name' }, {}, show, ` ${s.name}`);
  // What the segment is, where its source says (a SEG's property type, Slicer's terminology, an RT structure's type) and its name does not.
  const kind = s.property && s.property.toLowerCase() !== s.name.toLowerCase() ? s.property : null;
  const figures = [kind, formatMl(s.volumeMl), formatMeanSd(s, unit), `${s.voxels.toLocaleString('en-US')} voxels`]
    .filter(Boolean)
    .join(' · ');
  const go = button('Go to', `Go to ${s.name}`, () => actions.goTo(k));
  go.disabled = s.centroidRas === null;
  const li = el(
    'li',
    {},
    { 'data-segment': String(s.value) },
    colour,
    name,
    el('span', { className: 'seg-figures meta', textContent: figures }),
    el(
      'span',
      { className: 'seg-actions' },
      {},
      button('Only this one', `Only this one: ${s.name}`, () => actions.only(k)),
      go,
    ),
  );
  if (review) li.append(reviewBlock(s, review));
  return li;
}

/** Fills the legend with a segmentation's segments as the display shows them. */
export function renderLegend(
  list: HTMLUListElement,
  segments: readonly Segment[],
  d: LayerDisplay,
  unit: string,
  actions: LegendActions,
  review: LegendReview | null = null,
): void {
  list.replaceChildren(...segments.map((s, k) => row(s, k, d, unit, actions, review)));
}
