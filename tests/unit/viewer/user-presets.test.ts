import { describe, expect, it } from 'vitest';
import {
  loadStoredPresets,
  mergePresets,
  parsePresets,
  PresetFileError,
  serialisePresets,
  storePresets,
  type UserPreset,
} from '../../../site/src/viewer/user-presets';

const preset = (name: string, a = 0.5): UserPreset => ({
  name,
  tf: [
    { value: -1000, r: 0, g: 0, b: 0, a: 0 },
    { value: 400, r: 1, g: 0.8, b: 0.6, a },
  ],
  lighting: { enabled: true, ambient: 0.2, diffuse: 0.8, specular: 0.3, shininess: 30 },
});

class MemoryStorage implements Storage {
  private map = new Map<string, string>();
  get length() {
    return this.map.size;
  }
  clear() {
    this.map.clear();
  }
  getItem(key: string) {
    return this.map.get(key) ?? null;
  }
  key(i: number) {
    return [...this.map.keys()][i] ?? null;
  }
  removeItem(key: string) {
    this.map.delete(key);
  }
  setItem(key: string, value: string) {
    this.map.set(key, value);
  }
}

describe('user presets', () => {
  it('round-trip through the exported file', () => {
    const list = [preset('Lungs'), preset('Bone, mine', 0.9)];
    expect(parsePresets(serialisePresets(list))).toEqual(list);
  });

  it('refuse a wrong or damaged file with the reason, naming the preset', () => {
    const good = JSON.parse(serialisePresets([preset('A')]));
    const cases: Array<[string, RegExp]> = [
      ['not json', /not JSON/],
      ['{"format":"other"}', /not a Tessera presets file/],
      [JSON.stringify({ ...good, version: 2 }), /another version/],
      [JSON.stringify({ ...good, presets: [{ name: 'X' }] }), /preset 1 needs/],
      [JSON.stringify({ ...good, presets: [{ ...good.presets[0], name: '' }] }), /name must be/],
      [
        JSON.stringify({
          ...good,
          presets: [
            {
              ...good.presets[0],
              tf: [
                { value: 0, r: 2, g: 0, b: 0, a: 0 },
                { value: 1, r: 0, g: 0, b: 0, a: 0 },
              ],
            },
          ],
        }),
        /preset 1 \(A\): .*outside 0\.\.1/,
      ],
      [
        JSON.stringify({
          ...good,
          presets: [
            {
              ...good.presets[0],
              tf: [
                { value: 0, r: 0, g: 0, b: 0, a: '1' },
                { value: 1, r: 0, g: 0, b: 0, a: 0 },
              ],
            },
          ],
        }),
        /five numbers/,
      ],
      [
        JSON.stringify({
          ...good,
          presets: [{ ...good.presets[0], lighting: { enabled: 'yes', ambient: 0, diffuse: 0, specular: 0, shininess: 1 } }],
        }),
        /lighting/,
      ],
    ];
    for (const [text, reason] of cases) expect(() => parsePresets(text), text.slice(0, 60)).toThrow(reason);
    expect(() => parsePresets('[]')).toThrow(PresetFileError);
  });

  it('merge by name in any case, sorted', () => {
    const merged = mergePresets([preset('beta'), preset('Alpha')], [preset('BETA', 0.1), preset('gamma')]);
    expect(merged.map((p) => p.name)).toEqual(['Alpha', 'BETA', 'gamma']);
    expect(merged[1]!.tf[1]!.a).toBe(0.1);
  });

  it('persist in storage, and a damaged store reads as empty', () => {
    const storage = new MemoryStorage();
    expect(loadStoredPresets(storage)).toEqual([]);
    storePresets([preset('Kept')], storage);
    expect(loadStoredPresets(storage).map((p) => p.name)).toEqual(['Kept']);
    storage.setItem(storage.key(0)!, '{broken');
    expect(loadStoredPresets(storage)).toEqual([]);
  });
});
