import type { DatasetDetail } from '../../../contracts/api/datasets';
import type { MontageManifest } from '../../../contracts/montage';
import { encodeViewState, type SegmentationView, type ViewState } from '../../../contracts/view-state';
import { openLocalStudy } from '../local/open-panel';
import type { StandardView } from '../raycaster/camera';
import type { InteractiveView } from '../raycaster/dom/interactive-view';
import { loadProgressively, type ProgressiveEvents } from '../raycaster/dom/progressive';
import { fromUrls, type PageSource } from '../raycaster/dom/loader';
import { api } from '../ui/api';
import { byId } from '../ui/dom';
import { download, fileName } from '../ui/download';
import { mountDisplayPanel, type DisplayPanel } from '../viewer/display-panel';
import { bindBudgetControl, currentBudget } from '../viewer/gpu-budget';
import { createLoadingStatus, explain } from '../viewer/loading-status';
import type { MarksPanel } from '../viewer/marks-panel';
import { mountSegmentationPanel, type SegmentationPanel, type SegmentationSource } from '../viewer/segmentation-panel';
import { mountServerPanels } from '../viewer/server-panels';
import type { PriorPanel } from '../viewer/prior-panel';
import type { PriorView } from '../../../contracts/view-types';
import { initialWindow } from '../viewer/slice-windows';
import { createViewAddress, viewStateOf } from '../viewer/view-address';
import { windowLevelDrag } from '../viewer/window-level';
import { signedUrls } from '../viewer/signed-urls';
import { createWorkspace, type Workspace, type WorkspaceTool } from '../viewer/workspace';
import { bindWorkspaceControls } from '../viewer/workspace-controls';

const status = byId('status');
const progress = byId<HTMLProgressElement>('progress');
const canvas = byId<HTMLCanvasElement>('views-canvas');

/** What the views call back into: the panels behind them, connected as they are mounted (quiet until then). */
interface ViewerHooks {
  changed?: () => void;
  marks?: MarksPanel;
  segmentations?: SegmentationPanel;
  rightDrag?: (drag: { dx: number; dy: number; start: boolean }) => void;
  prior?: PriorPanel;
}

/** The workspace's drawing tool: the marks panel's, once it is mounted. */
function marksTool(hooks: ViewerHooks): WorkspaceTool {
  return {
    active: () => hooks.marks?.tool.active() ?? false,
    press: (...a) => hooks.marks?.tool.press(...a),
    drag: (...a) => hooks.marks?.tool.drag(...a),
    release: (...a) => hooks.marks?.tool.release(...a),
    surface: (p) => hooks.marks?.tool.surface(p),
  };
}

function copyLinkButton(link: () => string): void {
  const button = byId<HTMLButtonElement>('copy-link');
  const output = byId<HTMLInputElement>('link-output');
  button.addEventListener('click', async () => {
    const url = link();
    output.value = url;
    try {
      await navigator.clipboard.writeText(url);
      button.dataset['state'] = 'copied';
      status.textContent = 'Link to this view copied.';
    } catch {
      // No clipboard permission: the link is in the field next to the button, selected.
      output.hidden = false;
      output.select();
      status.textContent = 'Copy the link from the field next to the button.';
    }
  });
}

/** A study to show: one served by the Worker (datasetId), or one opened from this computer (null). */
interface Study {
  datasetId: string | null;
  title: string;
  description: string;
  meta: string;
  manifest: MontageManifest;
  pages: PageSource;
  segmentations: SegmentationSource[];
}

async function servedStudy(id: string): Promise<Study> {
  const answer = await api<DatasetDetail>('GET', `/api/datasets/${encodeURIComponent(id)}`);
  const { dataset, manifest } = answer;
  return {
    datasetId: dataset.id,
    title: dataset.title,
    description: dataset.description || 'No description.',
    meta: [
      dataset.modality,
      dataset.dims?.join(' × '),
      dataset.spacing?.map((s) => `${s.toFixed(2)}`).join(' × ') + ' mm',
      manifest.lossyCompression ? 'lossy-compressed source' : null,
    ]
      .filter(Boolean)
      .join(' · '),
    manifest,
    pages: fromUrls(signedUrls(id, answer, (a) => a.pages)),
    segmentations: answer.segmentations.map((s) => ({
      id: s.id,
      title: s.title,
      manifest: s.manifest,
      pages: fromUrls(signedUrls(id, answer, (a) => a.segmentations.find((x) => x.id === s.id)?.pages ?? [])),
    })),
  };
}

/** The buttons of the 3D view: standard views, reset, screenshot. */
function bindViewButtons(view: InteractiveView, workspace: Workspace, display: DisplayPanel, title: string): void {
  for (const button of document.querySelectorAll<HTMLButtonElement>('[data-view]')) {
    button.addEventListener('click', () => view.view(button.dataset['view'] as StandardView));
  }
  byId('reset').addEventListener('click', () => {
    display.writeControls({ projection: 'perspective' });
    view.view('anterior');
    workspace.fit();
  });
  byId('screenshot').addEventListener('click', () => {
    workspace.redraw();
    download(canvas.toDataURL('image/png'), `${fileName(title, 'tessera')}.png`);
  });
}

/**
 * The full resolution loaded again, and the labels on its grid: under another memory budget, and
 * after a lost context (the codes are held only in the textures that went with it).
 */
function bindReloads(view: InteractiveView, study: Study, events: ProgressiveEvents, hooks: ViewerHooks, settled: () => string): void {
  const again = (budgetBytes: number) =>
    loadProgressively(view.renderer, { ...study.manifest, coarse: undefined }, study.pages, events, { budgetBytes }).then(() =>
      hooks.segmentations?.volumeChanged(),
    );
  view.setReload(() => again(currentBudget().bytes));
  bindBudgetControl(byId<HTMLSelectElement>('gpu-budget'), (budgetBytes) => {
    status.textContent = 'Loading the study again for the new graphics memory budget…';
    progress.hidden = false;
    again(budgetBytes)
      .then(() => {
        progress.hidden = true;
        status.textContent = settled();
      })
      .catch((err: unknown) => {
        progress.hidden = true;
        status.textContent = explain(err);
      });
  });
}

function showStudy(study: Study): void {
  document.title = `${study.title} · Tessera`;
  byId('title').textContent = study.title;
  byId('meta').textContent = study.meta;
  byId('description').textContent = study.description;
  status.textContent = 'Loading the study…';
}

async function main(): Promise<void> {
  const id = new URLSearchParams(location.search).get('id');
  // The sheet works without WebGL2: the way to the feedback is there whatever happens below.
  if (id) byId<HTMLAnchorElement>('sheet-link').href = `/feedback/?id=${encodeURIComponent(id)}`;
  const hooks: ViewerHooks = {};
  let unit = '';
  // Before any download: a browser without WebGL2 learns it at once.
  const workspace = createWorkspace({
    area: byId('views'),
    canvas,
    unit: () => unit,
    onChange: () => hooks.changed?.(),
    onDrawn: () => hooks.marks?.draw(),
    tool: marksTool(hooks),
    layers: {
      draw: () => hooks.segmentations?.draw() ?? null,
      nameAt: (p) => hooks.segmentations?.nameAt(p) ?? '',
    },
    events: {
      onFrame: (stats) => {
        byId('fps').textContent = `${stats.fps.toFixed(1)} fps now, ${stats.averageFps.toFixed(1)} fps over 5 s`;
      },
      onChange: () => hooks.changed?.(),
      onRightDrag: (drag) => hooks.rightDrag?.(drag),
    },
  });
  const view = workspace.view;
  /** A view's segmentation layer given before the labels are in (a link): kept in the view, applied once they are. */
  let pendingLayer: SegmentationView | null = null;
  /** A view's prior given before the prior panel is mounted (a link): opened once it is. */
  let pendingPrior: PriorView | undefined;
  const current = () => viewStateOf(view, workspace, hooks.segmentations?.state() ?? pendingLayer);

  const study: Study = id ? await servedStudy(id) : await openLocalStudy({ status, progress });
  const { manifest, datasetId } = study;
  const domain = { min: manifest.histogram.min, max: manifest.histogram.max };
  unit = manifest.value.unit;
  showStudy(study);
  const loading = createLoadingStatus(status, progress, manifest);
  // A coarse level first where the manifest has one (the page is usable on it), then the full
  // resolution; `loaded` settles when that is on the GPU.
  let setUp = false;
  let shownFirst: () => void = () => undefined;
  const shown = new Promise<void>((resolve) => (shownFirst = resolve));
  const onLevel = (level: 'coarse' | 'full') => {
    document.body.dataset['volumeLevel'] = level;
    document.body.dataset['volumeDims'] = view.renderer.volume?.dims.join('×') ?? '';
    view.volumeChanged();
    if (setUp) workspace.redraw();
    shownFirst();
  };
  const events = { onProgress: loading.progress, onLevel };
  const loaded = loadProgressively(view.renderer, manifest, study.pages, events, { budgetBytes: currentBudget().bytes });
  await Promise.race([shown, loaded]);
  workspace.volumeChanged(initialWindow(manifest));
  const workspaceControls = bindWorkspaceControls(workspace, manifest);
  const display = mountDisplayPanel({
    view,
    workspace,
    workspaceControls,
    manifest,
    domain,
    title: study.title,
    say: (m) => (status.textContent = m),
  });
  hooks.rightDrag = windowLevelDrag(view, domain, display);
  const applyState = (state: ViewState) => {
    display.applyState(state);
    if (hooks.prior) void hooks.prior.applyView(state.workspace?.prior);
    else pendingPrior = state.workspace?.prior;
    if (!state.segmentation) return;
    if (hooks.segmentations) void hooks.segmentations.applyView(state.segmentation);
    else pendingLayer = state.segmentation;
  };
  const address = createViewAddress(current);
  if (!address.restore(applyState)) {
    if (address.problem) status.textContent = address.problem;
    display.chooseInitialPreset();
    // The first view frames what the preset shows, not the whole box with its air.
    workspace.fit();
  }
  address.follow(applyState);
  bindViewButtons(view, workspace, display, study.title);
  if (datasetId) copyLinkButton(() => `${location.origin}/viewer/?id=${encodeURIComponent(datasetId)}#${encodeViewState(current())}`);
  const panels = datasetId
    ? await mountServerPanels({
        datasetId,
        manifest,
        view,
        workspace,
        current,
        apply: applyState,
        verdictsChanged: () => hooks.segmentations?.verdictsChanged(),
        canvas,
        budget: () => currentBudget().bytes,
      })
    : null;
  if (panels) [hooks.marks, hooks.prior] = [panels.marks, panels.prior];
  void hooks.prior?.applyView(pendingPrior);
  hooks.changed = () => {
    panels?.link.send();
    panels?.room.shareView(encodeViewState(current()));
    address.changed();
  };
  // At once, so the address is the view by the time the page says it is ready.
  address.write();
  workspace.redraw();
  setUp = true;
  loading.setUp();
  await loaded;
  progress.hidden = true;
  const settled = () => loading.settled(view.renderer.notice, address.problem);
  status.textContent = settled();
  // The labels on the grid the full resolution is held on, once it is there.
  hooks.segmentations = mountSegmentationPanel({
    renderer: view.renderer,
    sources: study.segmentations,
    unit,
    redraw: () => workspace.redraw(),
    setCrosshair: (p) => workspace.setState({ crosshair: p }),
    datasetId,
    changed: () => hooks.changed?.(),
    marks: () => panels?.marks.list() ?? [],
    showMark: (markId) => panels?.marks.show(markId),
  });
  // A link from the sheet's segment reviews names one segment: shown once the labels are in.
  const asked = new URLSearchParams(location.search);
  const segmentation = asked.get('segmentation');
  const segment = Number(asked.get('segment'));
  const panel = hooks.segmentations;
  const first = pendingLayer ? panel.applyView(pendingLayer) : panel.volumeChanged();
  pendingLayer = null;
  void first.then(() => (segmentation && Number.isInteger(segment) ? panel.focus(segmentation, segment) : undefined));
  bindReloads(view, study, events, hooks, settled);
  document.body.dataset['viewerReady'] = 'true';
}

main().catch((err: unknown) => {
  progress.hidden = true;
  status.textContent = explain(err);
  document.body.dataset['viewerReady'] = 'error';
});
