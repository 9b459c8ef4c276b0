import type { MontageManifest } from '../../../contracts/montage';
import { PRESETS, placeRelative, type Preset } from '../raycaster/presets';
import type { Lighting, Mode } from '../raycaster/render-params';
import type { TransferFunction, ValueDomain } from '../raycaster/transfer-function';
import {
  loadStoredPresets,
  mergePresets,
  parsePresets,
  PresetFileError,
  serialisePresets,
  storePresets,
  type UserPreset,
} from './user-presets';

/** What choosing a preset changes. */
export interface PresetChoice {
  tf?: TransferFunction;
  lighting?: Lighting;
  mode: Mode;
  window?: [number, number];
}

/** Grey-ramp presets for the projection modes, as physical windows ('range': the volume's own). */
interface RampPreset {
  name: string;
  mode: Mode;
  window: 'range' | [number, number];
  ct?: true;
}
const RAMPS: RampPreset[] = [
  { name: 'MIP, grey ramp over the volume', mode: 'mip', window: 'range' },
  { name: 'MinIP, grey ramp over the volume', mode: 'minip', window: 'range' },
  { name: 'Average, grey ramp over the volume', mode: 'average', window: 'range' },
  { name: 'MIP, vessels and bone (100 to 1500 HU)', mode: 'mip', window: [100, 1500], ct: true },
  { name: 'MinIP, airways (-1000 to -500 HU)', mode: 'minip', window: [-1000, -500], ct: true },
];

/** A standard preset placed on a volume: MR ones relative to its range, all clamped to it. */
export function placePreset(manifest: MontageManifest, preset: Preset): TransferFunction {
  const tf = preset.relative ? placeRelative(preset.tf, manifest.histogram) : preset.tf;
  // Presets span the scanner's whole range (e.g. -3024..3071 HU); the editor shows the volume's.
  const { min, max } = manifest.histogram;
  return tf
    .map((p) => ({ ...p, value: Math.min(max, Math.max(min, p.value)) }))
    .filter((p, i, all) => i === 0 || p.value > all[i - 1]!.value);
}

/** A physical window as normalised sample values (what the renderer's window takes). */
export function normalisedWindow(window: [number, number], domain: ValueDomain): [number, number] {
  const f = (v: number) => Math.min(1, Math.max(0, (v - domain.min) / (domain.max - domain.min)));
  const [lo, hi] = [f(window[0]), f(window[1])];
  return hi > lo ? [lo, hi] : [0, 1];
}

export interface PresetMenuOptions {
  select: HTMLSelectElement;
  manifest: MontageManifest;
  /** Physical values at normalised 0 and 1 (the loaded volume's). */
  domain: ValueDomain;
  apply: (choice: PresetChoice) => void;
  current: () => { tf: TransferFunction; lighting: Lighting };
  say: (message: string) => void;
}

/**
 * The preset menu: the standard presets (MR ones placed on the volume's range), grey-ramp presets
 * for MIP, MinIP and average, and the user's own (saved in this browser, exported and imported as
 * JSON). Choosing one applies it; any edit marks the menu "Custom".
 */
export function createPresetMenu(options: PresetMenuOptions) {
  const { select, manifest, domain, apply, say } = options;
  const ct = manifest.modality === 'CT';
  const standard = PRESETS.filter((p) => (ct ? !p.relative : true));
  let mine = loadStoredPresets();

  const fill = (chosen = select.value) => {
    const group = (label: string, names: Array<[value: string, text: string]>) => {
      const g = document.createElement('optgroup');
      g.label = label;
      for (const [value, text] of names) g.append(new Option(text, value));
      return g;
    };
    select.replaceChildren(
      new Option('Custom', ''),
      group(
        'Standard',
        standard.map((p) => [`std:${p.name}`, p.relative ? `${p.name} (placed on this volume's range)` : p.name]),
      ),
      group(
        'Grey ramps',
        RAMPS.filter((r) => !r.ct || ct).map((r) => [`ramp:${r.name}`, r.name]),
      ),
      ...(mine.length
        ? [
            group(
              'Yours (this browser)',
              mine.map((p) => [`mine:${p.name}`, p.name]),
            ),
          ]
        : []),
    );
    select.value = [...select.options].some((o) => o.value === chosen) ? chosen : '';
  };

  const choose = (value: string) => {
    const [kind, ...rest] = value.split(':');
    const name = rest.join(':');
    if (kind === 'std') {
      const preset = standard.find((p) => p.name === name)!;
      apply({ tf: placePreset(manifest, preset), lighting: preset.lighting, mode: 'composite' });
    } else if (kind === 'ramp') {
      const ramp = RAMPS.find((r) => r.name === name)!;
      const physical: [number, number] = ramp.window === 'range' ? [manifest.histogram.min, manifest.histogram.max] : ramp.window;
      apply({ mode: ramp.mode, window: normalisedWindow(physical, domain) });
    } else if (kind === 'mine') {
      const preset = mine.find((p) => p.name === name)!;
      apply({ tf: preset.tf, lighting: preset.lighting, mode: 'composite' });
    } else {
      return;
    }
    select.value = value;
  };
  select.addEventListener('change', () => choose(select.value));

  const save = (name: string) => {
    const trimmed = name.trim();
    if (!trimmed || trimmed.length > 80) {
      say('Give the preset a name of 1 to 80 characters.');
      return;
    }
    const { tf, lighting } = options.current();
    mine = mergePresets(mine, [{ name: trimmed, tf, lighting }]);
    storePresets(mine);
    fill(`mine:${mine.find((p) => p.name.toLocaleLowerCase() === trimmed.toLocaleLowerCase())!.name}`);
    say(`Saved the preset “${trimmed}” in this browser.`);
  };
  const removeSelected = () => {
    if (!select.value.startsWith('mine:')) {
      say('Choose one of your own presets to delete it.');
      return;
    }
    const name = select.value.slice(5);
    mine = mine.filter((p) => p.name !== name);
    storePresets(mine);
    fill('');
    say(`Deleted the preset “${name}”.`);
  };
  const exportFile = (): string | null => {
    if (!mine.length) {
      say('There are no presets of yours to export yet.');
      return null;
    }
    return serialisePresets(mine);
  };
  const importFile = (text: string) => {
    let added: UserPreset[];
    try {
      added = parsePresets(text);
    } catch (err) {
      if (!(err instanceof PresetFileError)) throw err;
      say(`Nothing imported: ${err.message}.`);
      return;
    }
    mine = mergePresets(mine, added);
    storePresets(mine);
    fill();
    say(`Imported ${added.length} preset${added.length === 1 ? '' : 's'}.`);
  };

  fill('');
  const initial = `std:${(standard.find((p) => (ct ? p.name === 'CT-Bone' : p.relative)) ?? standard[0]!).name}`;
  return { choose, initial, save, removeSelected, exportFile, importFile, markCustom: () => (select.value = '') };
}
