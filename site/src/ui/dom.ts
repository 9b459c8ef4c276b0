/** A small element builder: properties, attributes, then children (text stays text). */
export function el<K extends keyof HTMLElementTagNameMap>(
  tag: K,
  props: Partial<HTMLElementTagNameMap[K]> = {},
  attrs: Record<string, string> = {},
  ...children: Array<Node | string>
): HTMLElementTagNameMap[K] {
  const node = Object.assign(document.createElement(tag), props);
  for (const [name, value] of Object.entries(attrs)) node.setAttribute(name, value);
  node.append(...children);
  return node;
}

/** A button with visible text and, where the text alone is ambiguous in a table, a full accessible name. */
export function button(text: string, label: string, onClick: () => unknown): HTMLButtonElement {
  const b = el('button', { type: 'button', textContent: text }, label === text ? {} : { 'aria-label': label });
  b.addEventListener('click', () => void onClick());
  return b;
}

/** A table cell holding nodes or text. */
export const cell = (...children: Array<Node | string>) => el('td', {}, {}, ...children);

/** The page's element of that id, typed as the caller says it is (the pages' markup owns the ids). */
export const byId = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
