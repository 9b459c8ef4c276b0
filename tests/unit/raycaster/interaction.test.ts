import { describe, expect, it } from 'vitest';
import { standardView } from '../../../site/src/raycaster/camera';
import { applyAction, FrameTimes, keyAction } from '../../../site/src/raycaster/interaction';

describe('camera input', () => {
  it('maps arrows to orbit, shift+arrows to pan, plus and minus to zoom, and ignores other keys', () => {
    expect(keyAction('ArrowLeft', false)).toEqual({ kind: 'orbit', dx: -24, dy: 0 });
    expect(keyAction('ArrowUp', true)).toEqual({ kind: 'pan', dx: 0, dy: -24 });
    expect(keyAction('+', false)).toEqual({ kind: 'zoom', factor: 1.1 });
    expect(keyAction('a', false)).toBeNull();
  });

  it('orbits at the same angle for the same drag relative to the canvas height', () => {
    const cam = standardView('anterior');
    const small = applyAction(cam, { kind: 'orbit', dx: 50, dy: 0 }, 100);
    const large = applyAction(cam, { kind: 'orbit', dx: 100, dy: 0 }, 200);
    small.orientation.forEach((q, i) => expect(q).toBeCloseTo(large.orientation[i]!, 9));
  });

  it('pans opposite to screen y (screen rows grow downwards)', () => {
    const moved = applyAction(standardView('anterior'), { kind: 'pan', dx: 10, dy: 10 }, 100);
    expect(moved.pan[0]).toBeGreaterThan(0);
    expect(moved.pan[1]).toBeLessThan(0);
  });
});

describe('frame times', () => {
  it('report the last frame and the average over the window, forgetting older frames', () => {
    const times = new FrameTimes(1000);
    times.add(0, 50);
    for (let t = 2000; t <= 3000; t += 100) times.add(t, t === 3000 ? 40 : 10);
    const s = times.summary();
    expect(s.frames).toBe(11);
    expect(s.lastMs).toBe(40);
    expect(s.fps).toBe(25);
    expect(s.averageMs).toBeCloseTo(140 / 11, 9);
    expect(s.averageFps).toBeCloseTo(1000 / (140 / 11), 6);
  });
});
