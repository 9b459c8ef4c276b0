import type { MontageManifest } from '../../../contracts/montage';
import { SLICE_VIEW_NAMES, type LayoutName, type ViewName } from '../../../contracts/view-types';
import { SHORTCUTS } from './shortcuts';
import { CT_WINDOWS, initialWindow, widthLevel, windowRange } from './slice-windows';
import type { Workspace } from './workspace';
import { byId } from '../ui/dom';
import { SLICE_PLANES, STANDARD_PLANES } from '../raycaster/slice-geometry';
import type { ThickMode } from '../raycaster/thick-slice';

/**
 * The workspace's page controls: layout and main view, the slice views' window (standard CT
 * windows, automatic, or width and level typed in), nearest sampling, thick slices, the planes'
 * reset, the shortcut list (`?`)
 * and the side panel's toggle. `write()` puts the workspace's state back into them.
 */
export function bindWorkspaceControls(workspace: Workspace, manifest: MontageManifest): { write(): void } {
  const layout = byId<HTMLSelectElement>('layout');
  const main = byId<HTMLSelectElement>('main-view');
  const preset = byId<HTMLSelectElement>('slice-window');
  const width = byId<HTMLInputElement>('window-width');
  const level = byId<HTMLInputElement>('window-level');
  const nearest = byId<HTMLInputElement>('nearest');
  const hu = manifest.modality === 'CT' && manifest.value.unit === 'HU';
  if (hu) for (const w of CT_WINDOWS) preset.append(new Option(`${w.name} (W ${w.width}, L ${w.level})`, w.name));

  const setWindows = (range: [number, number]) =>
    workspace.setState({ windows: Object.fromEntries(SLICE_VIEW_NAMES.map((v) => [v, range])) as Workspace['state']['windows'] });
  const write = () => {
    const s = workspace.state;
    layout.value = s.layout.layout;
    main.value = s.layout.main;
    nearest.checked = s.nearest;
    thick.write();
    const wl = widthLevel(s.windows.axial);
    width.value = String(Math.round(wl.width * 100) / 100);
    level.value = String(Math.round(wl.level * 100) / 100);
  };
  const setLayout = () =>
    workspace.setState({ layout: { layout: layout.value as LayoutName, main: main.value as ViewName, maximised: null } });
  layout.addEventListener('change', setLayout);
  main.addEventListener('change', setLayout);
  preset.addEventListener('change', () => {
    const chosen = CT_WINDOWS.find((w) => w.name === preset.value);
    setWindows(chosen ? windowRange(chosen) : initialWindow(manifest));
    write();
  });
  const typed = () => {
    const w = Number(width.value);
    const l = Number(level.value);
    if (!(w > 0) || !Number.isFinite(l)) return;
    preset.value = '';
    setWindows(windowRange({ width: w, level: l }));
  };
  width.addEventListener('change', typed);
  level.addEventListener('change', typed);
  nearest.addEventListener('change', () => workspace.setState({ nearest: nearest.checked }));
  const thick = bindThickSlices(workspace);
  const planes = byId<HTMLInputElement>('show-planes');
  planes.addEventListener('change', () => workspace.showPlanes(planes.checked));
  byId<HTMLButtonElement>('reset-planes').addEventListener('click', () => workspace.setState({ rotation: [...STANDARD_PLANES] }));

  // The shortcut list, opened with `?` anywhere but in a text field.
  const dialog = byId<HTMLDialogElement>('help-dialog');
  const list = byId<HTMLElement>('help-list');
  for (const { keys, what } of SHORTCUTS) {
    const dt = document.createElement('dt');
    dt.textContent = keys;
    const dd = document.createElement('dd');
    dd.textContent = what;
    list.append(dt, dd);
  }
  const toggleHelp = () => (dialog.open ? dialog.close() : dialog.showModal());
  byId<HTMLButtonElement>('help').addEventListener('click', toggleHelp);
  document.addEventListener('keydown', (e) => {
    const target = e.target as HTMLElement;
    if (e.key !== '?' || target.closest('input, textarea, select, [contenteditable]')) return;
    e.preventDefault();
    toggleHelp();
  });

  const toggle = byId<HTMLButtonElement>('panel-toggle');
  const panel = byId<HTMLElement>('side-panel');
  toggle.addEventListener('click', () => {
    const hide = !panel.hidden;
    panel.hidden = hide;
    panel.parentElement!.classList.toggle('panel-hidden', hide);
    toggle.setAttribute('aria-expanded', String(!hide));
    toggle.textContent = hide ? 'Show the side panel' : 'Hide the side panel';
  });
  write();
  return { write };
}

/** Each plane's thick slice: its thickness in mm (0: one voxel) and how its samples combine. */
function bindThickSlices(workspace: Workspace): { write(): void } {
  const rows = SLICE_PLANES.map((plane) => ({
    plane,
    mm: byId<HTMLInputElement>(`thick-${plane}-mm`),
    mode: byId<HTMLSelectElement>(`thick-${plane}-mode`),
  }));
  for (const { plane, mm, mode } of rows) {
    const apply = () => {
      const value = Number(mm.value);
      if (!(value >= 0) || !Number.isFinite(value)) return;
      workspace.setState({ thick: { ...workspace.state.thick, [plane]: { mm: value, mode: mode.value as ThickMode } } });
    };
    mm.addEventListener('change', apply);
    mode.addEventListener('change', apply);
  }
  return {
    write() {
      for (const { plane, mm, mode } of rows) {
        mm.value = String(workspace.state.thick[plane].mm);
        mode.value = workspace.state.thick[plane].mode;
      }
    },
  };
}
