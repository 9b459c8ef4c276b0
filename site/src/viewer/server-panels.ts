/**
 * The viewer's panels that need the server, for a study it serves: the feedback form and feed, the
 * marks, the reading room (presence, present and follow), linked windows of this browser and the
 * prior beside the study.
 */
import { decodeViewState, encodeViewState, ViewStateError, type ViewState } from '../../../contracts/view-state';
import type { MontageManifest } from '../../../contracts/montage';
import type { InteractiveView } from '../raycaster/dom/interactive-view';
import { mountFeedbackPanel } from '../feedback/feedback-panel';
import { byId } from '../ui/dom';
import { linkWindows } from './link';
import { mountMarksPanel, type MarksPanel } from './marks-panel';
import { mountPriorPanel, type PriorPanel } from './prior-panel';
import { mountRoomPanel } from './room-panel';
import type { Workspace } from './workspace';

export interface ServerPanels {
  marks: MarksPanel;
  room: ReturnType<typeof mountRoomPanel>;
  link: ReturnType<typeof linkWindows>;
  prior: PriorPanel;
}

export interface ServerPanelsOptions {
  datasetId: string;
  manifest: MontageManifest;
  view: InteractiveView;
  workspace: Workspace;
  current(): ViewState;
  apply(state: ViewState): void;
  /** The room says the study's verdicts changed. */
  verdictsChanged?(): void;
  /** The shared canvas and the study's graphics-memory budget, for a prior beside it. */
  canvas: HTMLCanvasElement;
  budget(): number;
}

/** Mounts them in order (the marks load before the room opens, so its first pushes find them). */
export async function mountServerPanels(options: ServerPanelsOptions): Promise<ServerPanels> {
  const { datasetId, manifest, view, workspace } = options;
  const viewState = () => encodeViewState(options.current());
  let marks: MarksPanel | null = null;
  const feedback = await mountFeedbackPanel(byId('feedback-panel'), {
    datasetId,
    viewState,
    openView: (text, cited) => {
      options.apply(decodeViewState(text));
      marks?.highlight(cited);
    },
  });
  marks = mountMarksPanel({
    datasetId,
    workspace: () => workspace,
    volume: () => view.renderer.volume,
    unit: manifest.value.unit,
    viewState,
    onMarks: (list) => feedback.setCitable(list),
    reduced: () => view.renderer.volume?.dims.some((n, i) => n !== manifest.dims[i]) ?? false,
  });
  await marks.start();
  // A link from the sheet names the marks its entry cites: they are shown strongly.
  const cited = new URLSearchParams(location.search).get('marks');
  if (cited) marks.highlight(cited.split(',').filter(Boolean));
  const panel = marks;
  const room = mountRoomPanel({
    datasetId,
    changed: (what) => void (what === 'marks' ? panel.refresh() : what === 'feedback' ? feedback.refresh() : options.verdictsChanged?.()),
    marks: (change) => panel.push(change),
    applyView: (text) => {
      try {
        options.apply(decodeViewState(text));
      } catch (err) {
        if (!(err instanceof ViewStateError)) throw err;
      }
    },
    input: byId('views'),
  });
  const link = linkWindows(byId<HTMLInputElement>('link-windows'), datasetId, { current: options.current, apply: options.apply });
  const prior = await mountPriorPanel({ datasetId, workspace, canvas: options.canvas, budget: options.budget });
  return { marks: panel, room, link, prior };
}
