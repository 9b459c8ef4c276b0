/**
 * Names and colours given beside a label map: ITK-SNAP's label description file, 3D Slicer's
 * colour table, or a JSON object of value to name (and colour). Told apart by their content.
 */
import { InputError } from '../errors';
import type { Rgb } from './colours';

export interface LabelName {
  name: string;
  colour?: Rgb;
  /** What the segment is (a DICOM SEG's segmented property type). */
  property?: string;
}

export type ColourTable = Map<number, LabelName>;

const MAX_NAME = 120;

function checkedName(name: string, where: string): string {
  const trimmed = name.trim();
  if (!trimmed) throw new InputError(`${where}: the name is empty`);
  return trimmed.slice(0, MAX_NAME);
}

function byte(text: string | number, where: string): number {
  const v = Number(text);
  if (!Number.isInteger(v) || v < 0 || v > 255) throw new InputError(`${where}: colour component ${text} is not 0..255`);
  return v;
}

function integerValue(text: string, where: string): number {
  const v = Number(text);
  if (!/^-?\d+$/.test(text) || !Number.isSafeInteger(v))
    throw new InputError(`${where}: ${JSON.stringify(text)} is not an integer label value`);
  return v;
}

/** A JSON colour: "#rrggbb" or [r, g, b]. */
function jsonColour(value: unknown, where: string): Rgb {
  if (typeof value === 'string' && /^#[0-9a-fA-F]{6}$/.test(value))
    return [1, 3, 5].map((i) => Number.parseInt(value.slice(i, i + 2), 16)) as Rgb;
  if (Array.isArray(value) && value.length === 3) return value.map((v) => byte(v as number, where)) as Rgb;
  throw new InputError(`${where}: a colour is "#rrggbb" or [r, g, b]`);
}

/** `{ "1": "liver" }` or `{ "1": { "name": "liver", "colour": "#aa3322" } }`. */
function parseJson(text: string): ColourTable {
  let value: unknown;
  try {
    value = JSON.parse(text);
  } catch {
    throw new InputError('the label names file is not valid JSON');
  }
  if (!value || typeof value !== 'object' || Array.isArray(value))
    throw new InputError('the label names JSON must be an object of label value to name');
  const table: ColourTable = new Map();
  for (const [key, entry] of Object.entries(value)) {
    const where = `label ${key}`;
    const v = integerValue(key, where);
    if (typeof entry === 'string') table.set(v, { name: checkedName(entry, where) });
    else if (entry && typeof entry === 'object' && typeof (entry as { name?: unknown }).name === 'string') {
      const { name, colour, color } = entry as { name: string; colour?: unknown; color?: unknown };
      const given = colour ?? color;
      table.set(v, { name: checkedName(name, where), ...(given !== undefined ? { colour: jsonColour(given, where) } : {}) });
    } else throw new InputError(`${where}: give a name, or { "name": ..., "colour": ... }`);
  }
  return table;
}

/** ITK-SNAP: `IDX R G B A VIS MSH "LABEL"` per line. */
const ITK_LINE = /^\s*(-?\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s+[\d.eE+-]+\s+\d+\s+\d+\s+"(.*)"\s*$/;
/** 3D Slicer: `value name R G B A` per line (the name without spaces). */
const SLICER_LINE = /^\s*(-?\d+)\s+(\S+)\s+(\d+)\s+(\d+)\s+(\d+)(\s+\d+)?\s*$/;

function parseLines(text: string): ColourTable {
  const table: ColourTable = new Map();
  for (const [n, line] of text.split(/\r?\n/).entries()) {
    if (!line.trim() || line.trimStart().startsWith('#')) continue;
    const where = `line ${n + 1}`;
    const itk = ITK_LINE.exec(line);
    const slicer = itk ? null : SLICER_LINE.exec(line);
    if (itk) {
      table.set(integerValue(itk[1]!, where), {
        name: checkedName(itk[5]!, where),
        colour: [byte(itk[2]!, where), byte(itk[3]!, where), byte(itk[4]!, where)],
      });
    } else if (slicer) {
      table.set(integerValue(slicer[1]!, where), {
        name: checkedName(slicer[2]!, where),
        colour: [byte(slicer[3]!, where), byte(slicer[4]!, where), byte(slicer[5]!, where)],
      });
    } else {
      throw new InputError(
        `${where} of the label names file is neither ITK-SNAP (IDX R G B A VIS MSH "LABEL") nor 3D Slicer (value name R G B A)`,
      );
    }
  }
  return table;
}

/** A colour table from a label names file's text (ITK-SNAP, 3D Slicer or JSON). */
export function parseColourTable(text: string): ColourTable {
  const body = text.replace(/^\uFEFF/, '');
  const table = body.trimStart().startsWith('{') ? parseJson(body) : parseLines(body);
  if (table.size === 0) throw new InputError('the label names file names no label');
  return table;
}
