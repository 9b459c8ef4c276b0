import type { Mark, MarkKind, MarksPage } from '../../../contracts/api/marks';
import type { RoomMarksMessage } from '../../../contracts/api/room';
import type { SessionInfo } from '../../../contracts/api/session';
import type { Vec3 } from '../../../contracts/montage';
import type { LoadedVolume } from '../raycaster/renderer';
import { centreOn } from '../raycaster/camera';
import { volumeCentre, type SlicePlane } from '../raycaster/slice-geometry';
import { api, ApiFailure } from '../ui/api';
import { ask } from '../ui/ask';
import { download } from '../ui/download';
import { drawMarks, thicknessOf } from './marks-layer';
import { isStandard, STANDARD_PLANES } from '../raycaster/slice-geometry';
import { renderMarkList, type MarkListActions } from './marks-list';
import { describeMark, regionStats } from './marks-model';
import { createMarkStore, MARKS_POLL_MS, pushedChange } from './marks-sync';
import * as tools from './mark-tools-model';
import { IDLE, type MarkToSave, type ToolOutcome, type ToolState } from './mark-tools-model';
import type { Workspace, WorkspaceTool } from './workspace';
import { byId } from '../ui/dom';

export interface MarksPanelOptions {
  datasetId: string;
  workspace: () => Workspace;
  volume: () => LoadedVolume | null;
  unit: string;
  /** The view as it is now (stored with a new mark). */
  viewState: () => string;
  /** After the list changed: the marks as the list names them. */
  onMarks?: (marks: ReadonlyArray<{ id: string; text: string }>) => void;
  /** Whether the viewer holds a reduced copy of the study (too large for this device): figures then come from it. */
  reduced?: () => boolean;
}

export interface MarksPanel {
  /** The workspace's tool: marks are drawn with the left button while one is chosen. */
  readonly tool: WorkspaceTool;
  /** Redraws the marks over the views (after the views were drawn). */
  draw(): void;
  /** Loads the marks and starts following changes. */
  start(): Promise<void>;
  /** Shows these marks strongly (a feedback entry's citations). */
  highlight(ids: readonly string[]): void;
  /** Asks now what changed after the cursor (the room said something did). */
  refresh(): Promise<void>;
  /** A change the room pushed: applied at once when nothing before it is missing, else asked for by the cursor. */
  push(change: RoomMarksMessage): void;
  /** The study's marks as a list says them (a verdict's "mark showing where" offers them). */
  list(): Array<{ id: string; text: string }>;
  /** Goes to a mark and shows it strongly, as its own "Go to" does. */
  show(id: string): void;
}

const value = (v: number, unit: string) => `${Number.isInteger(v) ? v : v.toFixed(1)}${unit ? ` ${unit}` : ''}`;

/** A region's statistics over the stored codes, as the list says them ('' for other kinds). */
function regionText(volume: LoadedVolume | null, m: Mark, unit: string, reduced: boolean): string {
  if (!volume || (m.kind !== 'ellipse' && m.kind !== 'polygon')) return '';
  const s = regionStats(volume, m);
  if (!s) return 'No voxel centre inside.';
  const figures = `Mean ${value(s.mean, unit)}, SD ${value(s.sd, unit)}, min ${value(s.min, unit)}, max ${value(s.max, unit)} over ${s.voxels} voxels`;
  return reduced ? `${figures} of the reduced copy this device holds (not the full resolution)` : figures;
}

/** The crosshair goes to the mark, and the 3D view centres on it (same angle and zoom). */
function goToMark(ws: Workspace, volume: LoadedVolume | null, m: Mark): void {
  // A region lies on a standard plane: going to one shows the standard planes.
  const region = m.kind === 'ellipse' || m.kind === 'polygon';
  ws.setState({ crosshair: m.points[0] as Vec3, ...(region ? { rotation: [...STANDARD_PLANES] } : {}) });
  if (!volume) return;
  const c = volumeCentre(volume);
  const p = m.points[0]!;
  ws.view.setCamera(centreOn(ws.view.renderer.camera, volume, [p[0] - c[0], p[1] - c[1], p[2] - c[2]]));
}

/**
 * Whether a tool is refused (and the status says why): a region's statistics are over a standard
 * plane's voxels, so none is drawn while the planes are turned.
 */
function refusedOnOblique(kind: MarkKind, ws: Workspace, status: HTMLElement): boolean {
  if ((kind !== 'ellipse' && kind !== 'polygon') || isStandard(ws.state.rotation)) return false;
  status.textContent = 'Regions are drawn on the standard planes: choose Reset planes first.';
  return true;
}

/** The distance in CSS pixels between two patient points as a plane's view draws them (null: not shown). */
function pixelsOn(ws: Workspace, plane: SlicePlane): (a: Vec3, b: Vec3) => number | null {
  return (a, b) => {
    const [pa, pb] = [ws.project(plane, a), ws.project(plane, b)];
    return pa && pb ? Math.hypot(pa.x - pb.x, pa.y - pb.y) : null;
  };
}

/** Asks for a mark's new label or note (null: cancelled). */
function askMarkText(m: Mark, field: 'label' | 'note'): Promise<string | null> {
  const limit = field === 'label' ? 80 : 2000;
  return ask({
    title: field === 'label' ? 'Rename the mark' : 'The mark’s note',
    text: describeMark(m),
    label: field === 'label' ? 'Label of the mark' : 'Note of the mark',
    action: 'Save',
    multiline: field === 'note',
    value: m[field],
    check: (v) => (v.trim().length > limit ? `At most ${limit} characters.` : null),
  });
}

/** The marks as a JSON download. */
function downloadMarksJson(datasetId: string, marks: Mark[]): void {
  const json = `${JSON.stringify({ dataset: datasetId, marks }, null, 2)}\n`;
  const href = URL.createObjectURL(new Blob([json], { type: 'application/json' }));
  download(href, `marks-${datasetId}.json`);
  setTimeout(() => URL.revokeObjectURL(href), 1000);
}

/**
 * The viewer's marks: the tool (point, ruler, ellipse region, surface point), the list (each mark
 * with its measure, region statistics over the stored codes, go to it, delete one's own), the
 * exports, and the marks drawn over every view, kept current by asking what changed since a cursor.
 */
export function mountMarksPanel(options: MarksPanelOptions): MarksPanel {
  const list = byId<HTMLOListElement>('marks-list');
  const status = byId('marks-status');
  const store = createMarkStore();
  let toolState: ToolState = IDLE;
  let highlighted = new Set<string>();
  const rights = { canWrite: false, isAdmin: false };
  const base = `/api/datasets/${encodeURIComponent(options.datasetId)}/marks`;
  byId<HTMLAnchorElement>('marks-csv').href = `${base}.csv`;

  const chosen = (): MarkKind | '' =>
    ((document.querySelector('input[name=mark-tool]:checked') as HTMLInputElement | null)?.value ?? '') as MarkKind | '';
  const colour = () => byId<HTMLInputElement>('mark-colour').value;
  const draw = () => {
    const volume = options.volume();
    if (!volume) return;
    drawMarks(options.workspace(), { marks: [...store.marks.values()], draft: toolState.draft, highlighted }, thicknessOf(volume));
  };
  const statsText = (m: Mark) => regionText(options.volume(), m, options.unit, options.reduced?.() ?? false);
  const refused = (err: unknown) =>
    err instanceof ApiFailure ? (Object.values(err.fields)[0] ?? err.message) : 'the server could not be reached.';
  const changed = () => {
    render();
    draw();
  };

  const actions: MarkListActions = {
    goTo(m) {
      goToMark(options.workspace(), options.volume(), m);
      highlighted = new Set([m.id]);
      changed();
    },
    async edit(m, field) {
      const answer = await askMarkText(m, field);
      if (answer === null) return;
      try {
        const { mark } = await api<{ mark: Mark }>('PATCH', `${base}/${encodeURIComponent(m.id)}`, { [field]: answer });
        store.marks.set(mark.id, mark);
        status.textContent = `Saved: ${describeMark(mark)}.`;
        changed();
      } catch (err) {
        status.textContent = `Not saved: ${refused(err)}`;
      }
    },
    async remove(m) {
      try {
        await api('DELETE', `${base}/${encodeURIComponent(m.id)}`);
        store.marks.delete(m.id);
        status.textContent = `Deleted: ${describeMark(m)}.`;
        changed();
      } catch (err) {
        status.textContent = `Not deleted: ${err instanceof ApiFailure ? err.message : 'the server could not be reached.'}`;
      }
    },
  };
  const render = () => {
    const sorted = store.sorted();
    options.onMarks?.(sorted.map((m) => ({ id: m.id, text: describeMark(m) })));
    renderMarkList(list, sorted, { highlighted, statsText, rights }, actions);
  };

  const save = async ({ kind, points, plane }: MarkToSave) => {
    const label = byId<HTMLInputElement>('mark-label').value.trim();
    const body = { id: crypto.randomUUID(), kind, points, plane, label, note: '', colour: colour(), view: options.viewState() };
    try {
      const { mark } = await api<{ mark: Mark }>('POST', base, body);
      store.marks.set(mark.id, mark);
      status.textContent = `Saved: ${describeMark(mark)}.`;
    } catch (err) {
      status.textContent = `Not saved: ${refused(err)}`;
    }
    changed();
  };
  /** Carries out what the drawing tools' model decided. */
  const follow = (outcome: ToolOutcome) => {
    toolState = outcome.state;
    if (outcome.status !== undefined) status.textContent = outcome.status;
    if (outcome.save) void save(outcome.save);
    draw();
  };
  const tool: WorkspaceTool = {
    active: () => rights.canWrite && chosen() !== '',
    press(plane, p) {
      const kind = chosen();
      if (kind && !refusedOnOblique(kind, options.workspace(), status))
        follow(tools.press(toolState, kind, plane, p, colour(), pixelsOn(options.workspace(), plane)));
    },
    drag: (plane, p) => follow(tools.drag(toolState, plane, p)),
    release(plane, p) {
      const kind = chosen();
      if (kind) follow(tools.release(toolState, kind, plane, p));
    },
    surface: (p) => follow(tools.surface(toolState, chosen(), p)),
  };
  document.getElementById('views')?.addEventListener('keydown', (event) => {
    if (!toolState.corners) return;
    if (event.key === 'Enter') follow(tools.closePolygon(toolState));
    else if (event.key === 'Escape') follow(tools.dropPolygon(toolState));
    else return;
    event.preventDefault();
  });

  const apply = (page: MarksPage) => {
    if (store.apply(page)) changed();
  };
  const refresh = async () => {
    try {
      apply(await api<MarksPage>('GET', `${base}?after=${store.cursor}`));
    } catch {
      // The next poll catches up.
    }
  };

  byId('marks-json').addEventListener('click', () => downloadMarksJson(options.datasetId, [...store.marks.values()]));

  return {
    tool,
    draw,
    list: () => [...store.marks.values()].map((m) => ({ id: m.id, text: describeMark(m) })),
    show: (id) => store.marks.has(id) && actions.goTo(store.marks.get(id)!),
    highlight(ids) {
      highlighted = new Set(ids);
      changed();
    },
    push(change) {
      const next = pushedChange(store.cursor, change);
      if (next === 'stale') return;
      if (next === 'gap') return void refresh();
      apply({ marks: change.marks, deleted: change.deleted, cursor: change.cursor });
    },
    refresh,
    async start() {
      const me = await api<SessionInfo>('GET', '/api/session');
      rights.canWrite = me.user.role !== 'viewer';
      rights.isAdmin = me.user.role === 'admin';
      byId('mark-tools').hidden = !rights.canWrite;
      byId('marks-viewer-note').hidden = rights.canWrite;
      const first = await api<MarksPage>('GET', base);
      store.marks.clear();
      apply(first);
      changed();
      // A missed poll is caught up by the next one (the cursor did not move).
      const poll = async () => {
        await refresh();
        setTimeout(poll, MARKS_POLL_MS);
      };
      setTimeout(poll, MARKS_POLL_MS);
    },
  };
}
