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
import { drawMarks, thicknessOf, type MarkScene } from './marks-layer';
import { describeMark, regionStats, rulerLength } from './marks-model';
import type { Workspace, WorkspaceTool } from './workspace';
import { byId } from '../ui/dom';

/** How often the marks are asked for what changed (until the live room pushes them). */
export const MARKS_POLL_MS = 2000;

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
}

/**
 * What to do with a pushed change at a reader's cursor: nothing when it is not newer ('stale'),
 * apply it when the reader has everything before it ('apply'), else ask by the cursor ('gap').
 */
export function pushedChange(cursor: number, change: Pick<RoomMarksMessage, 'after' | 'cursor'>): 'stale' | 'apply' | 'gap' {
  if (change.cursor <= cursor) return 'stale';
  return cursor >= change.after ? 'apply' : 'gap';
}

const value = (v: number, unit: string) => `${Number.isInteger(v) ? v : v.toFixed(1)}${unit ? ` ${unit}` : ''}`;

/**
 * The viewer's marks: the tool (point, ruler, ellipse region, surface point), the list (each mark
 * with its measure, region statistics over the stored codes, go to it, delete one's own), the
 * exports, and the marks drawn over every view, kept current by asking what changed since a cursor.
 */
export function mountMarksPanel(options: MarksPanelOptions): MarksPanel {
  const list = byId<HTMLOListElement>('marks-list');
  const status = byId('marks-status');
  const marks = new Map<string, Mark>();
  let cursor = 0;
  let draft: MarkScene['draft'] = null;
  let highlighted = new Set<string>();
  let canWrite = false;
  let isAdmin = false;
  const base = `/api/datasets/${encodeURIComponent(options.datasetId)}/marks`;
  byId<HTMLAnchorElement>('marks-csv').href = `${base}.csv`;

  const chosen = (): MarkKind | '' =>
    ((document.querySelector('input[name=mark-tool]:checked') as HTMLInputElement | null)?.value ?? '') as MarkKind | '';
  const colour = () => byId<HTMLInputElement>('mark-colour').value;
  const draw = () => {
    const volume = options.volume();
    if (!volume) return;
    drawMarks(options.workspace(), { marks: [...marks.values()], draft, highlighted }, thicknessOf(volume));
  };

  const statsText = (m: Mark): string => {
    const volume = options.volume();
    if (!volume || (m.kind !== 'ellipse' && m.kind !== 'polygon')) return '';
    const s = regionStats(volume, m);
    if (!s) return 'No voxel centre inside.';
    const figures = `Mean ${value(s.mean, options.unit)}, SD ${value(s.sd, options.unit)}, min ${value(s.min, options.unit)}, max ${value(s.max, options.unit)} over ${s.voxels} voxels`;
    return options.reduced?.() ? `${figures} of the reduced copy this device holds (not the full resolution)` : figures;
  };

  const render = () => {
    const sorted = [...marks.values()].sort((a, b) => a.createdAt - b.createdAt || a.id.localeCompare(b.id));
    options.onMarks?.(sorted.map((m) => ({ id: m.id, text: describeMark(m) })));
    list.replaceChildren(
      ...(sorted.length
        ? sorted.map((m) => {
            const item = document.createElement('li');
            item.dataset['mark'] = m.id;
            if (highlighted.has(m.id)) item.dataset['highlighted'] = 'true';
            const text = describeMark(m);
            const go = document.createElement('button');
            go.type = 'button';
            go.textContent = text;
            go.setAttribute('aria-label', `Go to ${text}`);
            go.style.borderLeft = `4px solid ${m.colour}`;
            go.addEventListener('click', () => {
              // The crosshair goes to the mark, and the 3D view centres on it (same angle and zoom).
              const ws = options.workspace();
              ws.setState({ crosshair: m.points[0] as Vec3 });
              const volume = options.volume();
              if (volume) {
                const c = volumeCentre(volume);
                const p = m.points[0]!;
                ws.view.setCamera(centreOn(ws.view.renderer.camera, volume, [p[0] - c[0], p[1] - c[1], p[2] - c[2]]));
              }
              highlighted = new Set([m.id]);
              render();
              draw();
            });
            const meta = document.createElement('p');
            meta.className = 'meta';
            meta.textContent = [`by ${m.author ?? 'a deleted account'}`, m.note, statsText(m)].filter(Boolean).join(' · ');
            item.append(go, meta);
            if (m.mine && canWrite) {
              for (const [field, words] of [
                ['label', 'Rename'],
                ['note', 'Note'],
              ] as const) {
                const edit = document.createElement('button');
                edit.type = 'button';
                edit.textContent = words;
                edit.setAttribute('aria-label', `${field === 'label' ? 'Rename' : 'Write the note of'} the mark ${text}`);
                edit.addEventListener('click', async () => {
                  const answer = await ask({
                    title: field === 'label' ? 'Rename the mark' : 'The mark’s note',
                    text: text,
                    label: field === 'label' ? 'Label of the mark' : 'Note of the mark',
                    action: 'Save',
                    multiline: field === 'note',
                    value: m[field],
                    check: (v) =>
                      v.trim().length > (field === 'label' ? 80 : 2000) ? `At most ${field === 'label' ? 80 : 2000} characters.` : null,
                  });
                  if (answer === null) return;
                  try {
                    const { mark } = await api<{ mark: Mark }>('PATCH', `${base}/${encodeURIComponent(m.id)}`, { [field]: answer });
                    marks.set(mark.id, mark);
                    status.textContent = `Saved: ${describeMark(mark)}.`;
                    render();
                    draw();
                  } catch (err) {
                    status.textContent = `Not saved: ${err instanceof ApiFailure ? (Object.values(err.fields)[0] ?? err.message) : 'the server could not be reached.'}`;
                  }
                });
                item.append(edit);
              }
            }
            if ((m.mine && canWrite) || isAdmin) {
              const remove = document.createElement('button');
              remove.type = 'button';
              remove.textContent = 'Delete';
              remove.setAttribute('aria-label', `Delete the mark ${text}`);
              remove.addEventListener('click', async () => {
                try {
                  await api('DELETE', `${base}/${encodeURIComponent(m.id)}`);
                  marks.delete(m.id);
                  status.textContent = `Deleted: ${text}.`;
                  render();
                  draw();
                } catch (err) {
                  status.textContent = `Not deleted: ${err instanceof ApiFailure ? err.message : 'the server could not be reached.'}`;
                }
              });
              item.append(remove);
            }
            return item;
          })
        : [Object.assign(document.createElement('li'), { className: 'meta', textContent: 'No marks yet.' })]),
    );
  };

  const save = async (kind: MarkKind, points: Vec3[], plane: SlicePlane | null) => {
    const label = byId<HTMLInputElement>('mark-label').value.trim();
    const body = { id: crypto.randomUUID(), kind, points, plane, label, note: '', colour: colour(), view: options.viewState() };
    try {
      const { mark } = await api<{ mark: Mark }>('POST', base, body);
      marks.set(mark.id, mark);
      status.textContent = `Saved: ${describeMark(mark)}.`;
    } catch (err) {
      status.textContent = `Not saved: ${err instanceof ApiFailure ? (Object.values(err.fields)[0] ?? err.message) : 'the server could not be reached.'}`;
    }
    render();
    draw();
  };

  let start: { plane: SlicePlane; p: Vec3 } | null = null;
  /** A polygon being drawn: its plane and corners so far. */
  let corners: { plane: SlicePlane; points: Vec3[] } | null = null;
  const closePolygon = () => {
    const done = corners;
    corners = null;
    draft = null;
    if (!done || done.points.length < 3) {
      status.textContent = done ? 'A polygon needs at least three corners.' : '';
      return draw();
    }
    void save('polygon', done.points, done.plane);
  };
  const tool: WorkspaceTool = {
    active: () => canWrite && chosen() !== '',
    press(plane, p) {
      const kind = chosen();
      if (kind === 'polygon') {
        if (corners && corners.plane !== plane) corners = null;
        const first = corners?.points[0];
        const ws = options.workspace();
        const a = first ? ws.project(plane, first) : null;
        const b = ws.project(plane, p);
        // A click on the first corner (within 8 pixels) closes the polygon.
        if (corners && a && b && corners.points.length >= 3 && Math.hypot(a.x - b.x, a.y - b.y) <= 8) return closePolygon();
        corners = corners ? { plane, points: [...corners.points, p] } : { plane, points: [p] };
        draft = {
          kind: corners.points.length >= 3 ? 'polygon' : 'ruler',
          points: corners.points.length === 1 ? [p, p] : corners.points,
          plane: corners.points.length >= 3 ? plane : null,
          colour: colour(),
        };
        status.textContent = `Polygon: ${corners.points.length} corner${corners.points.length === 1 ? '' : 's'}; click the first corner again or press Enter to close, Escape to drop it.`;
        return draw();
      }
      if (kind === 'point') void save('point', [p], null);
      else if (kind === 'ruler' || kind === 'ellipse') {
        start = { plane, p };
        draft = { kind, points: [p, p], plane: kind === 'ellipse' ? plane : null, colour: colour() };
        draw();
      }
    },
    drag(plane, p) {
      if (!start || !draft || plane !== start.plane) return;
      draft = { ...draft, points: [start.p, p] };
      status.textContent = draft.kind === 'ruler' ? `Ruler: ${rulerLength(start.p, p).toFixed(1)} mm` : '';
      draw();
    },
    release(plane, p) {
      if (chosen() === 'polygon') return;
      const begun = start;
      const kind = draft?.kind;
      start = null;
      draft = null;
      if (!begun || plane !== begun.plane || (kind !== 'ruler' && kind !== 'ellipse')) return draw();
      // A click without a drag makes nothing: a ruler or a region needs some size.
      if (rulerLength(begun.p, p) < 0.5) {
        status.textContent =
          kind === 'ruler' ? 'Drag from one end of the ruler to the other.' : 'Drag from the centre of the region outwards.';
        return draw();
      }
      void save(kind, [begun.p, p], kind === 'ellipse' ? plane : null);
    },
    surface(p) {
      if (chosen() === 'surface') void save('surface', [p], null);
    },
  };

  document.getElementById('views')?.addEventListener('keydown', (event) => {
    if (!corners) return;
    if (event.key === 'Enter') closePolygon();
    else if (event.key === 'Escape') {
      corners = null;
      draft = null;
      status.textContent = 'Polygon dropped.';
      draw();
    } else return;
    event.preventDefault();
  });

  const apply = (page: MarksPage) => {
    for (const m of page.marks) marks.set(m.id, m);
    for (const id of page.deleted) marks.delete(id);
    cursor = Math.max(cursor, page.cursor);
    if (page.marks.length || page.deleted.length) {
      render();
      draw();
    }
  };

  const refresh = async () => {
    try {
      apply(await api<MarksPage>('GET', `${base}?after=${cursor}`));
    } catch {
      // The next poll catches up.
    }
  };

  byId('marks-json').addEventListener('click', () => {
    const href = URL.createObjectURL(
      new Blob([`${JSON.stringify({ dataset: options.datasetId, marks: [...marks.values()] }, null, 2)}\n`], { type: 'application/json' }),
    );
    download(href, `marks-${options.datasetId}.json`);
    setTimeout(() => URL.revokeObjectURL(href), 1000);
  });

  return {
    tool,
    draw,
    highlight(ids) {
      highlighted = new Set(ids);
      render();
      draw();
    },
    push(change) {
      const next = pushedChange(cursor, change);
      if (next === 'stale') return;
      if (next === 'gap') return void refresh();
      apply({ marks: change.marks, deleted: change.deleted, cursor: change.cursor });
    },
    refresh,
    async start() {
      const me = await api<SessionInfo>('GET', '/api/session');
      canWrite = me.user.role !== 'viewer';
      isAdmin = me.user.role === 'admin';
      byId('mark-tools').hidden = !canWrite;
      byId('marks-viewer-note').hidden = canWrite;
      const first = await api<MarksPage>('GET', base);
      marks.clear();
      apply(first);
      render();
      draw();
      // A missed poll is caught up by the next one (the cursor did not move).
      const poll = async () => {
        await refresh();
        setTimeout(poll, MARKS_POLL_MS);
      };
      setTimeout(poll, MARKS_POLL_MS);
    },
  };
}
