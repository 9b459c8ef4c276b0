import { describe, expect, it } from 'vitest';
import { withDefines } from '../../../site/src/raycaster/gl/program';
import fragmentSource from '../../../site/src/raycaster/gl/raycast.frag.glsl?raw';

describe('shader variants', () => {
  it('puts one #define per switch right after the #version line', () => {
    const out = withDefines('#version 300 es\nprecision highp float;\n', { MODE: 2, LIGHTING: true, SKIPPING: false });
    expect(out.split('\n').slice(0, 5)).toEqual([
      '#version 300 es',
      '#define MODE 2',
      '#define LIGHTING true',
      '#define SKIPPING false',
      'precision highp float;',
    ]);
  });

  it('refuses a source without its #version line first, and odd switch names or values', () => {
    expect(() => withDefines('precision highp float;\n#version 300 es\n', { MODE: 1 })).toThrow(/#version/);
    expect(() => withDefines('#version 300 es\n', { 'MODE 1\n#define X': 1 })).toThrow(/bad shader switch/);
    expect(() => withDefines('#version 300 es\n', { MODE: 0.5 })).toThrow(/integer/);
  });

  it('every switch the renderer sets has a default in the fragment shader', () => {
    for (const name of ['MODE', 'PREINTEGRATED', 'SIXTEEN_BIT', 'LIGHTING', 'SHININESS', 'SKIPPING', 'ENTRY', 'LABELS']) {
      expect(fragmentSource).toContain(`#ifndef ${name}\n#define ${name} `);
    }
    // The loop branches on the switches, not on uniforms that would cost a test per sample.
    expect(fragmentSource).not.toMatch(/uniform (bool|int) u(Mode|Preintegrated|SixteenBit|Lighting|Skip)\b/);
  });
});
