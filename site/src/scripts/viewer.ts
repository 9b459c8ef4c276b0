import type { StandardView } from '../raycaster/camera';
import type { InteractiveView } from '../raycaster/dom/interactive-view';
import { fromUrls, PageFetchError, PageIntegrityError, type PageSource } from '../raycaster/loader';
import type { MontageManifest } from '../../../contracts/montage';
import { openLocalStudy } from '../local/open-panel';
import { loadProgressively, type LevelProgress } from '../raycaster/dom/progressive';
import { ContextLostError } from '../raycaster/gl/program';
import { bindBudgetControl, currentBudget } from '../viewer/gpu-budget';
import type { DatasetDetail } from '../../../contracts/api/datasets';
import { WebGL2UnavailableError } from '../raycaster/renderer';
import type { TransferFunction } from '../raycaster/transfer-function';
import { api, ApiFailure } from '../ui/api';
import { bindControls, type ControlValues } from '../viewer/controls';
import { mountFeedbackPanel } from '../feedback/feedback-panel';
import { applyColourMap, COLOUR_MAPS } from '../viewer/colour-maps';
import { download, fileName } from '../ui/download';
import { createPresetMenu, type PresetChoice } from '../viewer/preset-menu';
import { createTfEditor } from '../viewer/tf-editor';
import { dragWindow, dragWindowLevel } from '../viewer/tf-editor-model';
import { decodeViewState, encodeViewState, ViewStateError, type ViewState } from '../../../contracts/view-state';
import { createWorkspace, type Workspace } from '../viewer/workspace';
import { bindWorkspaceControls } from '../viewer/workspace-controls';
import { initialWindow } from '../viewer/slice-windows';
import { linkWindows } from '../viewer/link';
import { mountMarksPanel, type MarksPanel } from '../viewer/marks-panel';
import { mountRoomPanel } from '../viewer/room-panel';

const status = document.getElementById('status') as HTMLElement;
const progress = document.getElementById('progress') as HTMLProgressElement;
const canvas = document.getElementById('views-canvas') as HTMLCanvasElement;

/** Signed page URLs, fetched again (once per load) when one has expired. */
function pageUrls(id: string, first: DatasetDetail): (file: string, attempt: number) => Promise<string> {
  let fresh: Promise<Map<string, string>> | undefined;
  const initial = new Map(first.pages.map((p) => [p.file, p.url]));
  return async (file, attempt) => {
    if (attempt === 0) return initial.get(file)!;
    fresh ??= api<DatasetDetail>('GET', `/api/datasets/${encodeURIComponent(id)}`).then(
      (a) => new Map(a.pages.map((p) => [p.file, p.url])),
    );
    return (await fresh).get(file)!;
  };
}

/** The whole view as data, and back. */
function viewStateOf(view: InteractiveView, workspace: Workspace | null): ViewState {
  const { camera, params } = view.renderer;
  const base = {
    camera,
    tf: view.transferFunction,
    mode: params.mode,
    lighting: params.lighting,
    clip: params.clip,
    stepVoxels: params.stepVoxels,
    window: params.window,
  };
  if (!workspace) return base;
  const { layout, crosshair, windows, nearest } = workspace.state;
  return { ...base, workspace: { ...layout, crosshair, windows, nearest } };
}

/** Save, delete, export and import of the user's own presets. */
function wirePresetButtons(menu: ReturnType<typeof createPresetMenu>, title: string): void {
  const name = document.getElementById('preset-name') as HTMLInputElement;
  document.getElementById('save-preset')!.addEventListener('click', () => menu.save(name.value));
  document.getElementById('delete-preset')!.addEventListener('click', () => menu.removeSelected());
  document.getElementById('export-presets')!.addEventListener('click', () => {
    const text = menu.exportFile();
    if (text === null) return;
    const href = URL.createObjectURL(new Blob([text], { type: 'application/json' }));
    download(href, `tessera-presets-${fileName(title, 'study')}.json`);
    setTimeout(() => URL.revokeObjectURL(href), 1000);
  });
  const file = document.getElementById('import-presets') as HTMLInputElement;
  file.addEventListener('change', async () => {
    const chosen = file.files?.[0];
    file.value = '';
    if (chosen) menu.importFile(await chosen.text());
  });
}

function copyLinkButton(link: () => string): void {
  const button = document.getElementById('copy-link') as HTMLButtonElement;
  const output = document.getElementById('link-output') as HTMLInputElement;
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
    pages: fromUrls(pageUrls(id, answer)),
  };
}

async function main(): Promise<void> {
  const id = new URLSearchParams(location.search).get('id');
  // The sheet works without WebGL2: the way to the feedback is there whatever happens below.
  if (id) (document.getElementById('sheet-link') as HTMLAnchorElement).href = `/feedback/?id=${encodeURIComponent(id)}`;
  // Before any download: a browser without WebGL2 learns it at once.
  const editorHost = { set: (_tf: TransferFunction) => undefined as void, edited: () => undefined as void };
  let writingHash = false;
  let hashTimer: ReturnType<typeof setTimeout> | undefined;
  let ready = false;
  let unit = '';
  // The address always holds the current view (shareable, restored on reload).
  const writeHash = () => {
    clearTimeout(hashTimer);
    try {
      writingHash = true;
      history.replaceState(null, '', `#${encodeViewState(viewStateOf(view, workspace))}`);
    } catch (err) {
      if (!(err instanceof ViewStateError)) throw err;
    } finally {
      writingHash = false;
    }
  };
  const viewChanged = () => {
    if (!ready) return;
    link?.send();
    together?.shareView(encodeViewState(viewStateOf(view, workspace)));
    clearTimeout(hashTimer);
    hashTimer = setTimeout(writeHash, 250);
  };
  let link: ReturnType<typeof linkWindows> | null = null;
  let marks: MarksPanel | null = null;
  let together: ReturnType<typeof mountRoomPanel> | null = null;
  const workspace = createWorkspace({
    area: document.getElementById('views') as HTMLElement,
    canvas,
    unit: () => unit,
    onChange: viewChanged,
    onDrawn: () => marks?.draw(),
    tool: {
      active: () => marks?.tool.active() ?? false,
      press: (...a) => marks?.tool.press(...a),
      drag: (...a) => marks?.tool.drag(...a),
      release: (...a) => marks?.tool.release(...a),
      surface: (p) => marks?.tool.surface(p),
    },
    events: {
      onFrame: (stats) => {
        (document.getElementById('fps') as HTMLElement).textContent =
          `${stats.fps.toFixed(1)} fps now, ${stats.averageFps.toFixed(1)} fps over 5 s`;
      },
      onChange: viewChanged,
      // Window/level: on the transfer function in composite mode, on the grey window otherwise.
      onRightDrag: ({ dx, dy, start }) => {
        if (start) {
          wl = { tf: view.transferFunction, window: view.renderer.params.window, dx: 0, dy: 0 };
          return;
        }
        if (!wl) return;
        wl.dx += dx;
        wl.dy += dy;
        if (view.renderer.params.mode === 'composite') {
          const tf = dragWindowLevel(wl.tf, wl.dx, wl.dy, domain);
          editorHost.set(tf);
          view.setTransferFunction(tf);
        } else {
          view.setParams({ window: dragWindow(wl.window, wl.dx, wl.dy) });
        }
        editorHost.edited();
      },
    },
  });
  const view = workspace.view;
  let wl: { tf: TransferFunction; window: [number, number]; dx: number; dy: number } | null = null;
  let domain = { min: 0, max: 1 };

  const study = id ? await servedStudy(id) : await openLocalStudy({ status, progress });
  const { manifest, datasetId } = study;
  domain = { min: manifest.histogram.min, max: manifest.histogram.max };
  unit = manifest.value.unit;
  document.title = `${study.title} · Tessera`;
  (document.getElementById('title') as HTMLElement).textContent = study.title;
  (document.getElementById('meta') as HTMLElement).textContent = study.meta;
  (document.getElementById('description') as HTMLElement).textContent = study.description;
  status.textContent = 'Loading the study…';
  // A coarse level first where the manifest has one (the page is usable on it), then the full
  // resolution; `loaded` settles when that is on the GPU.
  const urls = study.pages;
  let setUp = false;
  let shownFirst: () => void = () => undefined;
  const shown = new Promise<void>((resolve) => (shownFirst = resolve));
  const sayLoading = () => {
    if (setUp)
      status.textContent = `${document.body.dataset['volumeLevel'] === 'coarse' ? 'Coarse preview shown; loading' : 'Loading'} the full resolution: ${Math.round(progress.value * 100)} %`;
  };
  const showProgress = (p: LevelProgress) => {
    progress.value = p.totalBytes ? p.loadedBytes / p.totalBytes : 1;
    progress.setAttribute(
      'aria-valuetext',
      `${p.level === 'coarse' ? 'Coarse preview' : 'Full resolution'}: ${Math.round(progress.value * 100)} %`,
    );
    if (p.level === 'full') sayLoading();
  };
  const onLevel = (level: 'coarse' | 'full') => {
    document.body.dataset['volumeLevel'] = level;
    document.body.dataset['volumeDims'] = view.renderer.volume?.dims.join('×') ?? '';
    view.volumeChanged();
    if (setUp) workspace.redraw();
    shownFirst();
  };
  const loaded = loadProgressively(
    view.renderer,
    manifest,
    urls,
    { onProgress: showProgress, onLevel },
    { budgetBytes: currentBudget().bytes },
  );
  await Promise.race([shown, loaded]);
  workspace.volumeChanged(initialWindow(manifest));
  const workspaceControls = bindWorkspaceControls(workspace, manifest);

  const editor = createTfEditor({
    canvas: document.getElementById('tf-canvas') as HTMLCanvasElement,
    colour: document.getElementById('tf-colour') as HTMLInputElement,
    value: document.getElementById('tf-value') as HTMLInputElement,
    opacity: document.getElementById('tf-opacity') as HTMLInputElement,
    logScale: document.getElementById('tf-log') as HTMLInputElement,
    domain,
    histogram: manifest.histogram,
    unit: manifest.value.unit,
    // The rendering follows every edit live (the tables rebuild in a few milliseconds).
    onChange: (tf) => {
      view.setTransferFunction(tf);
      editorHost.edited();
    },
  });
  editorHost.set = (tf) => editor.set(tf);

  const setControls = (values: Partial<ControlValues>) => {
    const { projection, ...params } = values;
    if (projection) view.setCamera({ ...view.renderer.camera, projection });
    if (Object.keys(params).length) view.setParams(params);
  };
  const controls = bindControls(setControls);
  const menu = createPresetMenu({
    select: document.getElementById('preset') as HTMLSelectElement,
    manifest,
    domain: view.renderer.volume!.domain,
    apply: (choice: PresetChoice) => {
      if (choice.tf) {
        editor.set(choice.tf);
        view.setTransferFunction(choice.tf);
      }
      view.setParams({
        mode: choice.mode,
        ...(choice.lighting ? { lighting: choice.lighting } : {}),
        ...(choice.window ? { window: choice.window } : {}),
      });
      controls.write({ mode: choice.mode, ...(choice.lighting ? { lighting: choice.lighting } : {}) });
    },
    current: () => ({ tf: view.transferFunction, lighting: view.renderer.params.lighting }),
    say: (message) => (status.textContent = message),
  });
  const markCustom = menu.markCustom;
  editorHost.edited = markCustom;
  wirePresetButtons(menu, study.title);
  const colourMap = document.getElementById('colour-map') as HTMLSelectElement;
  for (const map of COLOUR_MAPS) colourMap.append(new Option(map.name, map.name));
  colourMap.addEventListener('change', () => {
    const map = COLOUR_MAPS.find((m) => m.name === colourMap.value);
    colourMap.value = '';
    if (!map) return;
    const tf = applyColourMap(view.transferFunction, map);
    editor.set(tf);
    view.setTransferFunction(tf);
    markCustom();
  });
  const applyState = (state: ViewState) => {
    editor.set(state.tf);
    view.setTransferFunction(state.tf);
    view.setParams({ mode: state.mode, lighting: state.lighting, clip: state.clip, stepVoxels: state.stepVoxels, window: state.window });
    view.setCamera(state.camera);
    if (state.workspace) {
      const { layout, main, maximised, crosshair, windows, nearest } = state.workspace;
      workspace.setState({ layout: { layout, main, maximised }, crosshair, windows, nearest });
    }
    workspaceControls.write();
    controls.write({ ...state, projection: state.camera.projection });
    markCustom();
  };
  let linkProblem: string | null = null;
  const restoreFromHash = (): boolean => {
    if (location.hash.length <= 1) return false;
    try {
      applyState(decodeViewState(location.hash));
      return true;
    } catch (err) {
      if (!(err instanceof ViewStateError)) throw err;
      linkProblem = `This link's view could not be read (${err.message}); showing the default view.`;
      status.textContent = linkProblem;
      return false;
    }
  };

  controls.write(view.renderer.params);
  if (!restoreFromHash()) {
    menu.choose(menu.initial);
    // The first view frames what the preset shows, not the whole box with its air.
    workspace.fit();
  }
  window.addEventListener('hashchange', () => {
    if (!writingHash) restoreFromHash();
  });
  for (const button of document.querySelectorAll<HTMLButtonElement>('[data-view]')) {
    button.addEventListener('click', () => view.view(button.dataset['view'] as StandardView));
  }
  document.getElementById('reset')!.addEventListener('click', () => {
    controls.write({ projection: 'perspective' });
    view.view('anterior');
    workspace.fit();
  });
  document.getElementById('screenshot')!.addEventListener('click', () => {
    workspace.redraw();
    download(canvas.toDataURL('image/png'), `${fileName(study.title, 'tessera')}.png`);
  });
  if (datasetId) {
    const linkTo = (state: ViewState) => `${location.origin}/viewer/?id=${encodeURIComponent(datasetId)}#${encodeViewState(state)}`;
    copyLinkButton(() => linkTo(viewStateOf(view, workspace)));
    const feedback = await mountFeedbackPanel(document.getElementById('feedback-panel') as HTMLElement, {
      datasetId,
      viewState: () => encodeViewState(viewStateOf(view, workspace)),
      openView: (text, cited) => {
        applyState(decodeViewState(text));
        marks?.highlight(cited);
      },
    });
    marks = mountMarksPanel({
      datasetId,
      workspace: () => workspace,
      volume: () => view.renderer.volume,
      unit: manifest.value.unit,
      viewState: () => encodeViewState(viewStateOf(view, workspace)),
      onMarks: (list) => feedback.setCitable(list),
      reduced: () => view.renderer.volume?.dims.some((n, i) => n !== manifest.dims[i]) ?? false,
    });
    await marks.start();
    // A link from the sheet names the marks its entry cites: they are shown strongly.
    const cited = new URLSearchParams(location.search).get('marks');
    if (cited) marks.highlight(cited.split(',').filter(Boolean));
    const marksPanel = marks;
    together = mountRoomPanel({
      datasetId,
      changed: (what) => void (what === 'marks' ? marksPanel.refresh() : feedback.refresh()),
      marks: (change) => marksPanel.push(change),
      applyView: (text) => {
        try {
          applyState(decodeViewState(text));
        } catch (err) {
          if (!(err instanceof ViewStateError)) throw err;
        }
      },
      input: document.getElementById('views') as HTMLElement,
    });
    link = linkWindows(document.getElementById('link-windows') as HTMLInputElement, datasetId, {
      current: () => viewStateOf(view, workspace),
      apply: (state) => applyState(state),
    });
  }
  ready = true;
  // At once, so the address is the view by the time the page says it is ready.
  writeHash();
  workspace.redraw();
  setUp = true;
  // Until the full resolution is in (the status settles just after, when it already is).
  sayLoading();
  await loaded;
  progress.hidden = true;
  // A lossy-compressed source is said every time the status settles, as a reduced resolution is.
  const lossy = manifest.lossyCompression
    ? `Lossy-compressed source (${manifest.lossyCompression}): fine detail may differ from the original acquisition.`
    : null;
  const settled = () => [view.renderer.notice, lossy, linkProblem].filter(Boolean).join(' ') || 'Ready.';
  status.textContent = settled();
  // Another memory budget loads the full resolution again under it.
  bindBudgetControl(document.getElementById('gpu-budget') as HTMLSelectElement, (budgetBytes) => {
    status.textContent = 'Loading the study again for the new graphics memory budget…';
    progress.hidden = false;
    loadProgressively(view.renderer, { ...manifest, coarse: undefined }, urls, { onProgress: showProgress, onLevel }, { budgetBytes })
      .then(() => {
        progress.hidden = true;
        status.textContent = settled();
      })
      .catch((err: unknown) => {
        progress.hidden = true;
        status.textContent = explain(err);
      });
  });
  document.body.dataset['viewerReady'] = 'true';
}

function explain(err: unknown): string {
  if (err instanceof WebGL2UnavailableError)
    return 'This browser cannot show 3D here: WebGL2 is missing or turned off. Use a current Chrome, Edge, Firefox or Safari with hardware acceleration on.';
  if (err instanceof ApiFailure && err.status === 401) return 'Sign in first (on the start page).';
  if (err instanceof ApiFailure && err.status === 404) return 'No such dataset, or it has not been shared with you.';
  if (err instanceof PageIntegrityError) return `${err.message}. Reload the page; if it happens again, tell an administrator.`;
  if (err instanceof ContextLostError)
    return `The study could not be shown: ${err.message}. A smaller "Graphics memory for the study" may help.`;
  if (err instanceof PageFetchError) return `The study could not be downloaded (${err.message}). Reload the page to try again.`;
  return (err as Error).message;
}

main().catch((err: unknown) => {
  progress.hidden = true;
  status.textContent = explain(err);
  document.body.dataset['viewerReady'] = 'error';
});
