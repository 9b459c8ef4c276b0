import type { Lighting } from '../raycaster/render-params';
import type { TransferFunction } from '../raycaster/transfer-function';
import { checkLighting, checkTransferFunction, ViewStateError } from '../../../contracts/view-state';

/** A preset a user saved: a transfer function in physical units and its lighting. */
export interface UserPreset {
  name: string;
  tf: TransferFunction;
  lighting: Lighting;
}

export const PRESET_FILE_FORMAT = 'tessera-presets';
const MAX_PRESETS = 100;

export class PresetFileError extends Error {
  override name = 'PresetFileError';
}

/** The JSON file that "Export presets" writes. */
export function serialisePresets(presets: readonly UserPreset[]): string {
  return `${JSON.stringify({ format: PRESET_FILE_FORMAT, version: 1, presets }, null, 2)}\n`;
}

const isObject = (x: unknown): x is Record<string, unknown> => typeof x === 'object' && x !== null && !Array.isArray(x);

/** Reads a presets file, checking every preset as strictly as a shared view; says what is wrong. */
export function parsePresets(text: string): UserPreset[] {
  let data: unknown;
  try {
    data = JSON.parse(text);
  } catch {
    throw new PresetFileError('the file is not JSON');
  }
  if (!isObject(data) || data['format'] !== PRESET_FILE_FORMAT) throw new PresetFileError('the file is not a Tessera presets file');
  if (data['version'] !== 1) throw new PresetFileError('the file was made by another version of Tessera');
  const list = data['presets'];
  if (!Array.isArray(list) || list.length > MAX_PRESETS) throw new PresetFileError(`the file must list at most ${MAX_PRESETS} presets`);
  return list.map((item, i) => {
    const where = `preset ${i + 1}`;
    if (!isObject(item) || typeof item['name'] !== 'string' || !Array.isArray(item['tf']) || !isObject(item['lighting']))
      throw new PresetFileError(`${where} needs a name, a tf list and lighting`);
    const name = item['name'].trim();
    if (name.length < 1 || name.length > 80) throw new PresetFileError(`${where}: the name must be 1 to 80 characters`);
    try {
      const tf = checkTransferFunction(
        item['tf'].map((p: unknown) =>
          isObject(p) ? { value: p['value'], r: p['r'], g: p['g'], b: p['b'], a: p['a'] } : {},
        ) as TransferFunction,
      );
      const l = item['lighting'];
      const lighting = checkLighting({
        enabled: l['enabled'],
        ambient: l['ambient'],
        diffuse: l['diffuse'],
        specular: l['specular'],
        shininess: l['shininess'],
      } as Lighting);
      return { name, tf, lighting };
    } catch (err) {
      if (err instanceof ViewStateError) throw new PresetFileError(`${where} (${name}): ${err.message}`);
      throw err;
    }
  });
}

/** Adds or replaces (by name, any case) presets in a list, keeping it sorted by name. */
export function mergePresets(list: readonly UserPreset[], added: readonly UserPreset[]): UserPreset[] {
  const byName = new Map(list.map((p) => [p.name.toLocaleLowerCase(), p]));
  for (const p of added) byName.set(p.name.toLocaleLowerCase(), p);
  return [...byName.values()].sort((a, b) => a.name.localeCompare(b.name)).slice(0, MAX_PRESETS);
}

const STORAGE_KEY = 'tessera.presets.v1';

/** The user's presets in this browser (localStorage); a damaged store reads as empty. */
export function loadStoredPresets(storage: Storage = localStorage): UserPreset[] {
  const text = storage.getItem(STORAGE_KEY);
  if (!text) return [];
  try {
    return parsePresets(text);
  } catch {
    return [];
  }
}

export function storePresets(presets: readonly UserPreset[], storage: Storage = localStorage): void {
  storage.setItem(STORAGE_KEY, serialisePresets(presets));
}
