/**
 * The viewer's "Segmentations" section: choose one of the study's segmentations, its legend, each
 * segment shown or hidden and coloured, opacity, filled or outlined; the label codes are loaded
 * onto the renderer's label layer on the grid the volume is held on, and loaded again when that
 * grid changes. The slice views ask it what to draw and the readout what segment lies at a point.
 */
import type { Vec3 } from '../../../contracts/montage';
import type { SegmentationManifest } from '../../../contracts/segmentation';
import type { Renderer } from '../raycaster/renderer';
import type { PageSource } from '../raycaster/dom/loader';
import type { SliceLabels } from '../raycaster/slice-plan';
import { byId, el } from '../ui/dom';
import { startReviews, type SegmentReviews } from './segment-reviews';
import { renderLegend, type LegendActions } from './segmentation-legend';
import { loadLabels } from './segmentation-load';
import type { Segments3d, SegmentationView } from '../../../contracts/view-state';
import {
  codeAt,
  colourTable,
  displayOfView,
  initialDisplay,
  layerView,
  onlySegment,
  segmentReadout,
  view3dOf,
  type LayerDisplay,
} from './segmentation-model';

/** One segmentation of the study, and where its label pages come from. */
export interface SegmentationSource {
  id: string;
  title: string;
  manifest: SegmentationManifest;
  pages: PageSource;
}

export interface SegmentationPanel {
  /** What the slice views draw over the grey now (null: nothing). */
  draw(): SliceLabels | null;
  /** The readout's words for the segment at a point ('' for none). */
  nameAt(p: Vec3): string;
  /** The renderer holds another volume (a new grid): the labels follow it. */
  volumeChanged(): Promise<void>;
  /** The study's verdicts changed (the room said so): fetch them again. */
  verdictsChanged(): void;
  /** Shows one segment of one segmentation (a link from the sheet): that segmentation, the crosshair at the segment's centroid. */
  focus(segmentationId: string, value: number): Promise<void>;
  /** The layer as a view state keeps it (null when the study has no segmentation). */
  state(): SegmentationView | null;
  /** A view state's layer (a link, a feedback entry, the presenter): its segmentation drawn as it says, its labels loaded. */
  applyView(view: SegmentationView): Promise<void>;
}

export interface SegmentationPanelOptions {
  renderer: Renderer;
  sources: SegmentationSource[];
  unit: string;
  /** Redraws the slice views. */
  redraw(): void;
  setCrosshair(p: Vec3): void;
  /** A served study's id: its verdicts are shown, and given where the reader may. */
  datasetId: string | null;
  /** The reader changed the layer (the address and the room follow). */
  changed(): void;
  /** The study's marks (a verdict may point at one), and how one is shown. */
  marks?(): Array<{ id: string; text: string }>;
  showMark?(id: string): void;
}

/** What the legend's controls do: the display changed (the legend's own box and colour input already show theirs), or the crosshair moved. */
function legendActions(
  display: () => LayerDisplay,
  change: (next: LayerDisplay, legendToo?: boolean) => void,
  source: () => SegmentationSource,
  setCrosshair: (p: Vec3) => void,
): LegendActions {
  return {
    show: (k, on) => change({ ...display(), visible: display().visible.map((v, i) => (i === k ? on : v)) }, false),
    colour: (k, c) => change({ ...display(), colours: display().colours.map((v, i) => (i === k ? c : v)) }, false),
    only: (k) => change(onlySegment(display(), k)),
    goTo: (k) => {
      const c = source().manifest.segments[k]!.centroidRas;
      if (c) setCrosshair(c);
    },
  };
}

/** A segmentation's codes on the grid the renderer holds its volume on (null when they could not be loaded: the status says so). */
async function labelsOf(renderer: Renderer, chosen: SegmentationSource, say: (m: string) => void) {
  say(`Loading the segmentation ${chosen.title}…`);
  try {
    return await loadLabels(chosen.manifest, chosen.pages, renderer.volume!.dims);
  } catch {
    say(`The segmentation ${chosen.title} could not be loaded.`);
    return null;
  }
}

/** What the slice views draw of the layer now (null: nothing). */
function sliceLabels(renderer: Renderer, display: LayerDisplay | null): SliceLabels | null {
  const data = renderer.labels.data;
  if (!display || !data) return null;
  return { opacity: display.opacity, outline: display.outline, sixteen: data.sixteen };
}

/** The name of the shown segment at a point ('' for none, or while the labels lie on another grid). */
function segmentNameAt(renderer: Renderer, m: SegmentationManifest, display: LayerDisplay, p: Vec3): string {
  const data = renderer.labels.data;
  const volume = renderer.volume;
  if (!data || !volume || data.dims.some((n, a) => n !== volume.dims[a])) return '';
  const code = codeAt(volume, data.codes, p);
  return code > 0 && display.visible[code - 1] ? segmentReadout(m, code) : '';
}

/** The study's verdicts, the legend drawn again as they change (not under a reader in one of its fields). */
function watchReviews(
  datasetId: string,
  legend: HTMLElement,
  drawLegend: () => void,
  say: (m: string) => void,
): Promise<SegmentReviews | null> {
  let ready = false;
  return startReviews(datasetId, () => {
    // Not while the reader is in one of its fields (a comment, a verdict's choice): the legend is
    // drawn again on their next change.
    const inField = document.activeElement instanceof HTMLInputElement || document.activeElement instanceof HTMLSelectElement;
    if (ready && (!legend.contains(document.activeElement) || !inField)) drawLegend();
  })
    .then((r) => {
      ready = true;
      return r;
    })
    .catch(() => {
      say('The verdicts could not be loaded.');
      return null;
    });
}

export function mountSegmentationPanel(o: SegmentationPanelOptions): SegmentationPanel {
  const [choice, style, in3d] = ['seg-choice', 'seg-style', 'seg-3d'].map((id) => byId<HTMLSelectElement>(id)) as [
    HTMLSelectElement,
    HTMLSelectElement,
    HTMLSelectElement,
  ];
  const opacity = byId<HTMLInputElement>('seg-opacity');
  const legend = byId<HTMLUListElement>('seg-legend');
  const status = byId('seg-status');
  byId('segmentations').hidden = o.sources.length === 0;
  choice.replaceChildren(...o.sources.map((s, i) => el('option', { value: String(i), textContent: s.title })));
  let index = 0;
  let display: LayerDisplay | null = null;
  let ready = false;
  let loading = Promise.resolve();
  let reviews: SegmentReviews | null = null;
  /** The segment a link asked for, marked in the legend each time it is drawn. */
  let highlighted: number | null = null;
  const say = (message: string) => void (status.textContent = message);

  const source = () => o.sources[index]!;
  /** The layer as the views draw it: colour table, the 3D view's choice, then the views again. */
  const drawLayer = () => {
    if (!display) return;
    o.renderer.labels.setColours(colourTable(display));
    o.renderer.labels.view3d = view3dOf(in3d.value, display);
    o.redraw();
  };
  /** The legend (and the verdicts in it); nothing of the GPU. */
  const drawLegend = () => {
    if (!display) return;
    const review = reviews
      ? { segmentation: source().id, reviews, say, marks: () => o.marks?.() ?? [], showMark: (id: string) => o.showMark?.(id) }
      : null;
    renderLegend(
      legend,
      source().manifest.segments,
      display,
      source().manifest.unit,
      legendActions(() => display!, change, source, o.setCrosshair),
      review,
    );
    if (highlighted !== null) legend.querySelector(`li[data-segment="${highlighted}"]`)?.setAttribute('data-highlighted', 'true');
  };
  const apply = () => {
    drawLegend();
    drawLayer();
  };
  /** A new display: the views drawn again, and the legend when it does not show it already. */
  const change = (next: LayerDisplay, legendToo = true) => {
    display = next;
    if (legendToo) drawLegend();
    drawLayer();
    o.changed();
  };
  /** The opacity and drawing controls as the display says. */
  const showControls = () => {
    if (!display) return;
    opacity.value = String(display.opacity);
    style.value = display.outline ? 'outline' : 'fill';
  };
  const load = async () => {
    if (!o.renderer.volume || o.sources.length === 0) return;
    ready = false;
    const chosen = source();
    const data = await labelsOf(o.renderer, chosen, say);
    if (!data || chosen !== source()) return;
    o.renderer.labels.set(data);
    display ??= initialDisplay(chosen.manifest);
    ready = true;
    say(`${chosen.title}: ${chosen.manifest.segments.length} segment(s).`);
    apply();
  };
  const reload = () => (loading = loading.then(load));
  /** Segmentation k chosen with this display (null: its own); whether it is another than before. */
  const choose = (k: number, next: ((m: SegmentationManifest) => LayerDisplay) | null = null): boolean => {
    const other = k !== index;
    index = k;
    choice.value = String(k);
    if (other) highlighted = null;
    display = next ? next(source().manifest) : initialDisplay(source().manifest);
    showControls();
    return other;
  };

  choice.addEventListener('change', () => {
    choose(Number(choice.value));
    o.changed();
    void reload();
  });
  opacity.addEventListener('input', () => display && change({ ...display, opacity: Number(opacity.value) }, false));
  style.addEventListener('change', () => display && change({ ...display, outline: style.value === 'outline' }, false));
  in3d.addEventListener('change', () => {
    drawLayer();
    o.changed();
  });
  byId('seg-show-all').addEventListener('click', () => display && change({ ...display, visible: display.visible.map(() => true) }));
  if (o.datasetId && o.sources.length > 0)
    void watchReviews(o.datasetId, legend, drawLegend, say).then((r) => {
      reviews = r;
      drawLegend();
    });

  return {
    draw: () => (ready ? sliceLabels(o.renderer, display) : null),
    nameAt: (p) => (ready && display ? segmentNameAt(o.renderer, source().manifest, display, p) : ''),
    volumeChanged: reload,
    state() {
      if (o.sources.length === 0) return null;
      return layerView(source().id, source().manifest, display ?? initialDisplay(source().manifest), in3d.value as Segments3d);
    },
    async applyView(view) {
      await loading;
      const k = o.sources.findIndex((s) => s.id === view.id);
      if (k < 0) {
        say('The segmentation of this view is not on this study (it may have been removed).');
        if (!ready) await reload();
        return;
      }
      in3d.value = view.in3d;
      const other = choose(k, (m) => displayOfView(m, view));
      if (other || !ready) await reload();
      else apply();
    },
    verdictsChanged: () => void reviews?.refresh().catch(() => undefined),
    async focus(segmentationId, value) {
      const k = o.sources.findIndex((s) => s.id === segmentationId);
      if (k < 0) {
        say('The segmentation of that link is not on this study (it may have been removed).');
        return;
      }
      if (k !== index) {
        choose(k);
        await reload();
      } else await loading;
      const segment = source().manifest.segments.find((s) => s.value === value);
      if (!segment) {
        say('The segment of that link is not in this segmentation.');
        return;
      }
      if (segment.centroidRas) o.setCrosshair(segment.centroidRas);
      highlighted = value;
      drawLegend();
      say(`Showing ${segment.name} of ${source().title}.`);
    },
  };
}
