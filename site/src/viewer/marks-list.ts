/**
 * The marks panel's list: each mark as a "go to" button with its measure, its author, note and
 * region statistics, and for those who may, rename, note and delete buttons. It draws what it is
 * given and reports clicks; the panel decides what they do.
 */
import type { Mark } from '../../../contracts/api/marks';
import { button, el } from '../ui/dom';
import { describeMark } from './marks-model';

export interface MarkListActions {
  goTo(m: Mark): void;
  edit(m: Mark, field: 'label' | 'note'): void;
  remove(m: Mark): void;
}

export interface MarkListRights {
  /** The reader may make marks and change their own. */
  canWrite: boolean;
  /** The reader may delete anyone's. */
  isAdmin: boolean;
}

function item(m: Mark, highlighted: boolean, statsText: string, rights: MarkListRights, actions: MarkListActions): HTMLLIElement {
  const li = document.createElement('li');
  li.dataset['mark'] = m.id;
  if (highlighted) li.dataset['highlighted'] = 'true';
  const text = describeMark(m);
  const go = button(text, `Go to ${text}`, () => actions.goTo(m));
  go.style.borderLeft = `4px solid ${m.colour}`;
  const meta = document.createElement('p');
  meta.className = 'meta';
  meta.textContent = [`by ${m.author ?? 'a deleted account'}`, m.note, statsText].filter(Boolean).join(' · ');
  li.append(go, meta);
  if (m.mine && rights.canWrite) {
    li.append(button('Rename', `Rename the mark ${text}`, () => actions.edit(m, 'label')));
    li.append(button('Note', `Write the note of the mark ${text}`, () => actions.edit(m, 'note')));
  }
  if ((m.mine && rights.canWrite) || rights.isAdmin) li.append(button('Delete', `Delete the mark ${text}`, () => actions.remove(m)));
  return li;
}

/** Fills the list with these marks (in order), or says there are none. */
export function renderMarkList(
  list: HTMLOListElement,
  marks: readonly Mark[],
  view: { highlighted: ReadonlySet<string>; statsText: (m: Mark) => string; rights: MarkListRights },
  actions: MarkListActions,
): void {
  list.replaceChildren(
    ...(marks.length
      ? marks.map((m) => item(m, view.highlighted.has(m.id), view.statsText(m), view.rights, actions))
      : [el('li', { className: 'meta', textContent: 'No marks yet.' })]),
  );
}
