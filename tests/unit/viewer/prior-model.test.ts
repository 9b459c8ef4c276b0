import { describe, expect, it } from 'vitest';
import type { Vec3 } from '../../../contracts/montage';
import { memberName, priorChoices, priorPoint, relinkedOffset, todayPoint } from '../../../site/src/viewer/prior-model';

const dot = (a: readonly number[], b: readonly number[]) => a[0]! * b[0]! + a[1]! * b[1]! + a[2]! * b[2]!;

describe('the prior beside today’s study', () => {
  const crosshair: Vec3 = [12.5, -30.25, 48];
  const offset: Vec3 = [1, -2, 3];
  // A turned plane's normal, so no axis is special.
  const normal: Vec3 = [0, Math.SQRT1_2, Math.SQRT1_2];

  it('shows the crosshair plus the offset, and a click in it gives today’s crosshair back exactly', () => {
    const p = priorPoint(crosshair, offset, normal, null);
    expect(p).toEqual([13.5, -32.25, 51]);
    expect(todayPoint(p, offset, crosshair, normal, true)).toEqual(crosshair);
  });

  it('unlinked, holds the prior’s place along its normal while today’s crosshair scrolls, and moves today only in the plane', () => {
    const held = 10;
    const scrolled: Vec3 = [crosshair[0], crosshair[1] + 7, crosshair[2] - 4];
    for (const c of [crosshair, scrolled]) {
      const p = priorPoint(c, offset, normal, held);
      expect(dot(p, normal)).toBeCloseTo(held, 12);
      // In the plane it still follows the crosshair.
      const inPlane = [p[0] - c[0] - offset[0], p[1] - c[1] - offset[1], p[2] - c[2] - offset[2]];
      expect(Math.hypot(...inPlane.map((v, k) => v - dot(inPlane, normal) * normal[k]!))).toBeCloseTo(0, 12);
    }
    const picked = priorPoint(crosshair, offset, normal, held);
    const today = todayPoint([picked[0] + 5, picked[1], picked[2]], offset, crosshair, normal, false);
    expect(dot(today, normal)).toBeCloseTo(dot(crosshair, normal), 12);
    expect(today[0]).toBeCloseTo(crosshair[0] + 5, 12);
  });

  it('linked again, keeps the prior where it was by folding the held place into the offset', () => {
    const held = -3.5;
    const before = priorPoint(crosshair, offset, normal, held);
    const after = priorPoint(crosshair, relinkedOffset(crosshair, offset, normal, held), normal, null);
    for (let k = 0; k < 3; k++) expect(after[k]).toBeCloseTo(before[k]!, 12);
  });

  it('offers the other members the reader may see, by the admin’s label and date, and none outside a group', () => {
    const members = [
      { datasetId: 'p', title: 'Prior', modality: 'CT', label: 'CT 2024-11', date: '2024-11-02', current: false },
      { datasetId: 't', title: 'Today', modality: 'CT', label: 'CT 2025-03', date: '2025-03-14', current: true },
    ];
    expect(priorChoices({ members }).map(memberName)).toEqual(['CT 2024-11 (2024-11-02)']);
    expect(priorChoices({ members: [] })).toEqual([]);
    expect(priorChoices({ members: [members[0]!] })).toEqual([]);
  });
});
