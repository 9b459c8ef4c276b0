/**
 * The side panel's Display part, once a study is shown: the transfer-function editor over its
 * histogram, the rendering controls, the preset menu with the reader's own presets, the colour
 * maps, and the one way a whole view state is applied to all of them (links, feedback, follow).
 */
import { STANDARD_PLANES } from '../raycaster/slice-geometry';
import type { MontageManifest } from '../../../contracts/montage';
import type { ViewState } from '../../../contracts/view-state';
import type { InteractiveView } from '../raycaster/dom/interactive-view';
import type { TransferFunction, ValueDomain } from '../raycaster/transfer-function';
import { download, fileName } from '../ui/download';
import { byId } from '../ui/dom';
import { applyColourMap, COLOUR_MAPS } from './colour-maps';
import { bindControls, type ControlValues } from './controls';
import { createPresetMenu, type PresetChoice } from './preset-menu';
import { createTfEditor } from './tf-editor';
import type { Workspace } from './workspace';

export interface DisplayPanel {
  /** A transfer function set from outside the editor (window/level drag): the editor shows it, the preset becomes "custom". */
  showTransferFunction(tf: TransferFunction): void;
  /** The view was changed by hand: the preset menu says "custom". */
  markCustom(): void;
  /** Applies a whole view state to the views and every control. */
  applyState(state: ViewState): void;
  /** Shows the rendering parameters in the controls. */
  writeControls(values: Partial<ControlValues>): void;
  /** The study's initial preset (no view in the address). */
  chooseInitialPreset(): void;
}

export interface DisplayPanelOptions {
  view: InteractiveView;
  workspace: Workspace;
  /** The workspace's own controls (layout, windows), written when a view state is applied. */
  workspaceControls: { write(): void };
  manifest: MontageManifest;
  domain: ValueDomain;
  title: string;
  say(message: string): void;
}

/** Save, delete, export and import of the user's own presets. */
function wirePresetButtons(menu: ReturnType<typeof createPresetMenu>, title: string): void {
  const name = byId<HTMLInputElement>('preset-name');
  byId('save-preset').addEventListener('click', () => menu.save(name.value));
  byId('delete-preset').addEventListener('click', () => menu.removeSelected());
  byId('export-presets').addEventListener('click', () => {
    const text = menu.exportFile();
    if (text === null) return;
    const href = URL.createObjectURL(new Blob([text], { type: 'application/json' }));
    download(href, `tessera-presets-${fileName(title, 'study')}.json`);
    setTimeout(() => URL.revokeObjectURL(href), 1000);
  });
  const file = byId<HTMLInputElement>('import-presets');
  file.addEventListener('change', async () => {
    const chosen = file.files?.[0];
    file.value = '';
    if (chosen) menu.importFile(await chosen.text());
  });
}

export function mountDisplayPanel(options: DisplayPanelOptions): DisplayPanel {
  const { view, workspace, manifest } = options;
  const setTf = (tf: TransferFunction) => {
    editor.set(tf);
    view.setTransferFunction(tf);
  };
  const editor = createTfEditor({
    canvas: byId<HTMLCanvasElement>('tf-canvas'),
    colour: byId<HTMLInputElement>('tf-colour'),
    value: byId<HTMLInputElement>('tf-value'),
    opacity: byId<HTMLInputElement>('tf-opacity'),
    logScale: byId<HTMLInputElement>('tf-log'),
    domain: options.domain,
    histogram: manifest.histogram,
    unit: manifest.value.unit,
    // The rendering follows every edit live (the tables rebuild in a few milliseconds).
    onChange: (tf) => {
      view.setTransferFunction(tf);
      menu.markCustom();
    },
  });
  const controls = bindControls(({ projection, ...params }) => {
    if (projection) view.setCamera({ ...view.renderer.camera, projection });
    if (Object.keys(params).length) view.setParams(params);
  });
  const menu = createPresetMenu({
    select: byId<HTMLSelectElement>('preset'),
    manifest,
    domain: view.renderer.volume!.domain,
    apply: (choice: PresetChoice) => {
      if (choice.tf) setTf(choice.tf);
      const lighting = choice.lighting ? { lighting: choice.lighting } : {};
      view.setParams({ mode: choice.mode, ...lighting, ...(choice.window ? { window: choice.window } : {}) });
      controls.write({ mode: choice.mode, ...lighting });
    },
    current: () => ({ tf: view.transferFunction, lighting: view.renderer.params.lighting }),
    say: options.say,
  });
  wirePresetButtons(menu, options.title);
  const colourMap = byId<HTMLSelectElement>('colour-map');
  for (const map of COLOUR_MAPS) colourMap.append(new Option(map.name, map.name));
  colourMap.addEventListener('change', () => {
    const map = COLOUR_MAPS.find((m) => m.name === colourMap.value);
    colourMap.value = '';
    if (!map) return;
    setTf(applyColourMap(view.transferFunction, map));
    menu.markCustom();
  });
  controls.write(view.renderer.params);

  return {
    showTransferFunction(tf) {
      editor.set(tf);
      menu.markCustom();
    },
    markCustom: menu.markCustom,
    applyState(state) {
      setTf(state.tf);
      view.setParams({ mode: state.mode, lighting: state.lighting, clip: state.clip, stepVoxels: state.stepVoxels, window: state.window });
      view.setCamera(state.camera);
      if (state.workspace) {
        const { layout, main, maximised, crosshair, windows, nearest, thick, rotation } = state.workspace;
        // A view that names no slab is one voxel thick in every plane; one that names no rotation has the standard planes.
        const plane = { mm: 0, mode: 'mip' as const };
        workspace.setState({
          layout: { layout, main, maximised },
          crosshair,
          windows,
          nearest,
          thick: thick ?? { axial: plane, coronal: plane, sagittal: plane },
          rotation: rotation ?? [...STANDARD_PLANES],
        });
      }
      options.workspaceControls.write();
      controls.write({ ...state, projection: state.camera.projection });
      menu.markCustom();
    },
    writeControls: controls.write,
    chooseInitialPreset: () => menu.choose(menu.initial),
  };
}
