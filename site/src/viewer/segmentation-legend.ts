/**
 * The legend of a segmentation: per segment its colour (editable), a "show" box, name, volume,
 * mean ± SD and voxels, "Only this one" and "Go to". It draws what it is given and reports what
 * the reader did; the panel decides what follows.
 */
import type { Segment } from '../../../contracts/segmentation';
import { button, el } from '../ui/dom';
import { formatMeanSd, formatMl, hexOf, rgbOf, type LayerDisplay, type Rgb } from './segmentation-model';

export interface LegendActions {
  show(k: number, on: boolean): void;
  colour(k: number, c: Rgb): void;
  only(k: number): void;
  goTo(k: number): void;
}

function row(s: Segment, k: number, d: LayerDisplay, unit: string, actions: LegendActions): HTMLLIElement {
  const colour = el('input', { type: 'color', value: hexOf(d.colours[k]!) }, { 'aria-label': `Colour of ${s.name}` });
  colour.addEventListener('input', () => {
    const c = rgbOf(colour.value);
    if (c) actions.colour(k, c);
  });
  const show = el('input', { type: 'checkbox', checked: d.visible[k]! });
  show.addEventListener('change', () => actions.show(k, show.checked));
  const name = el('label', { className: 'inline seg-name' }, {}, show, ` ${s.name}`);
  const figures = [formatMl(s.volumeMl), formatMeanSd(s, unit), `${s.voxels.toLocaleString('en-US')} voxels`].filter(Boolean).join(' · ');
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
  return li;
}

/** Fills the legend with a segmentation's segments as the display shows them. */
export function renderLegend(
  list: HTMLUListElement,
  segments: readonly Segment[],
  d: LayerDisplay,
  unit: string,
  actions: LegendActions,
): void {
  list.replaceChildren(...segments.map((s, k) => row(s, k, d, unit, actions)));
}
