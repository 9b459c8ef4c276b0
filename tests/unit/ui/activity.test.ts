import { describe, expect, it } from 'vitest';
import { createActivityClock, KEEP_ALIVE_MS } from '../../../site/src/ui/activity';

describe('the activity clock', () => {
  it('says how long the person has been away, whatever the page’s own calls', () => {
    const clock = createActivityClock(0);
    expect(clock.idleSeconds(0)).toBe(0);
    for (let t = 2000; t <= 40 * 60_000; t += 2000) clock.called(t);
    expect(clock.idleSeconds(40 * 60_000)).toBe(2400);
    clock.input(40 * 60_000 + 500);
    expect(clock.idleSeconds(40 * 60_000 + 1500)).toBe(1);
  });

  it('asks for one keep-alive call on input after a quiet minute, not on every input', () => {
    const clock = createActivityClock(0);
    expect(clock.input(1000)).toBe(false);
    expect(clock.input(KEEP_ALIVE_MS - 1)).toBe(false);
    expect(clock.input(KEEP_ALIVE_MS)).toBe(true);
    expect(clock.input(KEEP_ALIVE_MS + 10)).toBe(false);
    clock.called(2 * KEEP_ALIVE_MS);
    expect(clock.input(2 * KEEP_ALIVE_MS + 100)).toBe(false);
    expect(clock.input(3 * KEEP_ALIVE_MS + 100)).toBe(true);
  });
});
