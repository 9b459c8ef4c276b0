/**
 * The label table a NIfTI label map may carry in a header extension: Caret's XML
 * (`<CaretExtension>…<LabelTable><Label Key="1" Red="1" Green="0" Blue="0" Alpha="1">spleen</Label>…`),
 * which TotalSegmentator writes into its multi-label output (`--ml`) and Connectome Workbench into
 * its label volumes. Its values' names and colours (0..1 each) name and colour the segments where
 * no names file is given.
 *
 * Read with regular expressions, not an XML library: the converter runs in the browser's workers,
 * which have no DOMParser, and the table is one flat list of elements with four attributes and a
 * name. Anything else in the document is not looked at.
 */
import type { Rgb } from './colours';
import type { ColourTable } from './colour-table';

const MAX_NAME = 120;
const ENTITIES: Record<string, string> = { amp: '&', lt: '<', gt: '>', quot: '"', apos: "'" };

/** XML text to its characters: CDATA as it is, the five named entities and numeric references decoded. */
function xmlText(raw: string): string {
  const cdata = /^\s*<!\[CDATA\[([\s\S]*?)\]\]>\s*$/.exec(raw);
  if (cdata) return cdata[1]!;
  return raw.replace(/&(#x[0-9a-fA-F]+|#\d+|[a-z]+);/g, (whole, ref: string) => {
    if (ref.startsWith('#x')) return String.fromCodePoint(Number.parseInt(ref.slice(2), 16));
    if (ref.startsWith('#')) return String.fromCodePoint(Number(ref.slice(1)));
    return ENTITIES[ref] ?? whole;
  });
}

/** A colour component 0..1 as a byte, or null when it is not one. */
function component(text: string | undefined): number | null {
  const v = Number(text);
  return text !== undefined && text.trim() !== '' && Number.isFinite(v) && v >= 0 && v <= 1 ? Math.round(v * 255) : null;
}

/**
 * The label table in a Caret XML extension's text: each label's key (a whole number above 0; 0 is
 * the background) with its name and colour. Null when the text holds no label table, or none with a name.
 */
export function caretLabelTable(xml: string): ColourTable | null {
  const body = /<LabelTable\b[^>]*>([\s\S]*?)<\/LabelTable>/.exec(xml)?.[1];
  if (body === undefined) return null;
  const table: ColourTable = new Map();
  for (const [, attributes, content] of body.matchAll(/<Label\b([^>]*)>([\s\S]*?)<\/Label>/g)) {
    const attribute = (name: string) => new RegExp(`\\b${name}\\s*=\\s*"([^"]*)"`).exec(attributes!)?.[1];
    const key = attribute('Key')?.trim();
    if (!key || !/^\d+$/.test(key) || Number(key) === 0 || !Number.isSafeInteger(Number(key))) continue;
    let name: string;
    try {
      name = xmlText(content!).trim().slice(0, MAX_NAME);
    } catch {
      continue; // a numeric reference beyond Unicode
    }
    if (!name) continue;
    const rgb = ['Red', 'Green', 'Blue'].map((c) => component(attribute(c)));
    const colour = rgb.every((c) => c !== null) ? (rgb as Rgb) : undefined;
    table.set(Number(key), { name, ...(colour ? { colour } : {}) });
  }
  return table.size ? table : null;
}
