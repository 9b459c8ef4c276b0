/**
 * The side panel's "Prior study": which member of the study's patient group to show beside it
 * (only those the reader holds a grant on are offered, so none other is ever named), its plane,
 * the offset that corrects a shifted prior, whether scrolling is linked, and the transfer function
 * of its 3D view (today's, or a preset of its own). The prior is loaded
 * into a renderer of its own on the shared canvas, within what the study's graphics-memory budget
 * leaves; a view (link, feedback, presenter) naming a prior the reader may not open shows nothing
 * of it.
 */
import type { DatasetDetail } from '../../../contracts/api/datasets';
import type { DatasetGroup } from '../../../contracts/api/groups';
import type { PriorView } from '../../../contracts/view-types';
import type { MontageManifest } from '../../../contracts/montage';
import { loadProgressively } from '../raycaster/dom/progressive';
import { placeRelative, PRESETS } from '../raycaster/presets';
import { fromUrls } from '../raycaster/dom/loader';
import { createRenderer } from '../raycaster/renderer';
import { api } from '../ui/api';
import { byId } from '../ui/dom';
import { explain } from './loading-status';
import { memberName, priorChoices } from './prior-model';
import { createPriorPane, type PriorHost } from './prior-view';
import { signedUrls } from './signed-urls';
import { initialWindow } from './slice-windows';
import type { Workspace } from './workspace';

/** The least graphics memory a prior is planned with, whatever today's study holds (it is downsampled to fit). */
const MIN_PRIOR_BUDGET = 64 * 1024 * 1024;
/** The largest offset a view may name (mm; the view state's limit). */
const MAX_OFFSET_MM = 1000;

/** The offset typed in, each within the view state's limit (a blank or wrong one is 0). */
const typedOffset = (inputs: HTMLInputElement[]) =>
  inputs.map((o) => {
    const v = Number(o.value);
    return Number.isFinite(v) ? Math.max(-MAX_OFFSET_MM, Math.min(MAX_OFFSET_MM, v)) : 0;
  }) as [number, number, number];

export interface PriorPanelOptions {
  datasetId: string;
  workspace: Workspace;
  canvas: HTMLCanvasElement;
  /** The graphics memory budget of the study; the prior gets what today's volume leaves of it. */
  budget(): number;
}

export interface PriorPanel {
  /** A view's prior (or none): opened when the reader may, else nothing of it is shown. */
  applyView(prior: PriorView | undefined): Promise<void>;
}

export async function mountPriorPanel(options: PriorPanelOptions): Promise<PriorPanel> {
  const { workspace } = options;
  const panel = byId<HTMLDetailsElement>('prior-panel');
  const choice = byId<HTMLSelectElement>('prior-choice');
  const plane = byId<HTMLSelectElement>('prior-plane');
  const offsets = (['x', 'y', 'z'] as const).map((a) => byId<HTMLInputElement>(`prior-offset-${a}`));
  const linked = byId<HTMLInputElement>('prior-linked');
  const preset = byId<HTMLSelectElement>('prior-preset');
  preset.append(new Option('The same as this study', ''), ...PRESETS.map((p) => new Option(p.name, p.name)));
  let histogram: MontageManifest['histogram'] | null = null;
  const say = (text: string) => (byId('prior-status').textContent = text);
  const group = await api<DatasetGroup>('GET', `/api/datasets/${encodeURIComponent(options.datasetId)}/group`).catch(() => null);
  const choices = group ? priorChoices(group) : [];
  panel.hidden = choices.length === 0;
  choice.append(new Option('None', ''), ...choices.map((m) => new Option(memberName(m), m.datasetId)));
  let opening = 0;

  const host: PriorHost = {
    crosshair: () => workspace.state.crosshair,
    setCrosshair: (p) => workspace.setState({ crosshair: p }),
    rotation: () => workspace.state.rotation,
    nearest: () => workspace.state.nearest,
    camera: () => workspace.view.renderer.camera,
    params: () => workspace.view.renderer.params,
    transferFunction: () => workspace.view.transferFunction,
    unit: () => unit,
    schedule: () => workspace.schedule(),
    changed: () => workspace.setState({}),
  };
  let unit = '';
  const write = () => {
    const pane = workspace.prior.pane;
    choice.value = pane?.state.datasetId ?? '';
    plane.value = pane?.state.plane ?? plane.value;
    offsets.forEach((input, k) => (input.value = String(pane?.state.offset[k] ?? 0)));
    linked.checked = pane?.linked ?? true;
  };

  /** Opens a member beside the study (the last one's textures freed first). */
  const open = async (view: PriorView) => {
    const member = choices.find((m) => m.datasetId === view.datasetId);
    const ticket = ++opening;
    workspace.prior.set(null);
    if (!member) return write();
    say(`Opening ${memberName(member)} beside this study…`);
    try {
      const answer = await api<DatasetDetail>('GET', `/api/datasets/${encodeURIComponent(member.datasetId)}`);
      const renderer = createRenderer(options.canvas);
      renderer.setBudget(Math.max(MIN_PRIOR_BUDGET, options.budget() - workspace.view.renderer.gpuBytes()));
      const pages = fromUrls(signedUrls(member.datasetId, answer, (a) => a.pages));
      unit = answer.manifest.value.unit;
      histogram = answer.manifest.histogram;
      const window = view.window[1] > view.window[0] ? view.window : initialWindow(answer.manifest);
      const pane = createPriorPane(byId('views'), renderer, memberName(member), { ...view, window }, host);
      if (ticket !== opening) return pane.dispose();
      workspace.prior.set(pane);
      applyPreset();
      await loadProgressively(renderer, answer.manifest, pages, { onLevel: () => workspace.setState({}) });
      if (ticket === opening) say(`${memberName(member)} is beside this study${renderer.notice ? ` (${renderer.notice})` : ''}.`);
    } catch (err) {
      if (ticket !== opening) return;
      workspace.prior.set(null);
      say(`The prior could not be opened: ${explain(err)}`);
    }
    write();
  };

  choice.addEventListener('change', () => {
    const offset = typedOffset(offsets);
    if (!choice.value) return void open({ datasetId: '', plane: 'axial', offset, window: [0, 0] });
    void open({ datasetId: choice.value, plane: plane.value as PriorView['plane'], offset, window: [0, 0] });
  });
  plane.addEventListener('change', () => workspace.prior.pane?.set({ plane: plane.value as PriorView['plane'] }));
  for (const input of offsets)
    input.addEventListener('change', () => {
      workspace.prior.pane?.set({ offset: typedOffset(offsets) });
      write();
    });
  linked.addEventListener('change', () => workspace.prior.pane?.setLinked(linked.checked));
  /** The prior's own transfer function: a preset placed on its values (MR presets are relative), or today's. */
  const applyPreset = () => {
    const chosen = PRESETS.find((p) => p.name === preset.value);
    const tf = chosen && histogram ? (chosen.relative ? placeRelative(chosen.tf, histogram) : chosen.tf) : null;
    workspace.prior.pane?.setTransferFunction(tf);
  };
  preset.addEventListener('change', applyPreset);
  // A lost and restored context took the prior's textures with it: it is opened again as it was.
  options.canvas.addEventListener('webglcontextrestored', () => {
    const pane = workspace.prior.pane;
    if (pane) void open(pane.state);
  });
  write();

  return {
    async applyView(prior) {
      const pane = workspace.prior.pane;
      if (!prior) {
        if (pane) await open({ datasetId: '', plane: 'axial', offset: [0, 0, 0], window: [0, 0] });
        return;
      }
      if (!choices.some((m) => m.datasetId === prior.datasetId)) {
        // Not even whether it exists: the reader may not open it.
        say('The prior this view names is not one you may open.');
        return;
      }
      if (pane?.state.datasetId === prior.datasetId) {
        pane.set({ plane: prior.plane, offset: prior.offset, window: prior.window });
        return write();
      }
      await open(prior);
    },
  };
}
