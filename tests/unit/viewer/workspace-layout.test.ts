import { describe, expect, it } from 'vitest';
import { DEFAULT_LAYOUT, layoutViews, toggleMaximised, type ViewBox } from '../../../site/src/viewer/workspace-layout';

const inside = (b: ViewBox, w: number, h: number) => b.x >= 0 && b.y >= 0 && b.x + b.width <= w + 1 && b.y + b.height <= h + 1;
const overlap = (a: ViewBox, b: ViewBox) => a.x < b.x + b.width && b.x < a.x + a.width && a.y < b.y + b.height && b.y < a.y + a.height;

describe('workspace layouts', () => {
  it('2×2: the 3D view and the three planes, in four equal boxes that do not overlap', () => {
    const boxes = layoutViews(DEFAULT_LAYOUT, 1000, 700);
    expect(boxes.map((b) => b.view)).toEqual(['3d', 'axial', 'coronal', 'sagittal']);
    for (const b of boxes) {
      expect(inside(b, 1000, 700)).toBe(true);
      expect(Math.abs(b.width - 499)).toBeLessThanOrEqual(1);
    }
    for (let i = 0; i < 4; i++) for (let j = i + 1; j < 4; j++) expect(overlap(boxes[i]!, boxes[j]!)).toBe(false);
  });

  it('1+3: the main view large, three others beside it (below it when the area is tall)', () => {
    const wide = layoutViews({ layout: '1+3', main: 'axial', maximised: null }, 1200, 600);
    expect(wide[0]!.view).toBe('axial');
    expect(wide.slice(1).map((b) => b.view)).toEqual(['3d', 'coronal', 'sagittal']);
    expect(wide[0]!.width * wide[0]!.height).toBeGreaterThan(3 * wide[1]!.width * wide[1]!.height);
    const tall = layoutViews({ layout: '1+3', main: '3d', maximised: null }, 500, 900);
    expect(tall[1]!.y).toBeGreaterThan(tall[0]!.y + tall[0]!.height - 1);
    for (const b of wide) expect(inside(b, 1200, 600)).toBe(true);
    for (const b of tall) expect(inside(b, 500, 900)).toBe(true);
  });

  it('single view, the montage as main view, and maximising one view and back', () => {
    expect(layoutViews({ layout: 'single', main: 'slices', maximised: null }, 800, 600)).toEqual([
      { view: 'slices', x: 0, y: 0, width: 800, height: 600 },
    ]);
    expect(layoutViews({ layout: '2x2', main: 'slices', maximised: null }, 800, 600)[0]!.view).toBe('slices');
    const maximised = toggleMaximised(DEFAULT_LAYOUT, 'coronal');
    expect(layoutViews(maximised, 800, 600)).toEqual([{ view: 'coronal', x: 0, y: 0, width: 800, height: 600 }]);
    expect(toggleMaximised(maximised, 'coronal')).toEqual(DEFAULT_LAYOUT);
  });
});
