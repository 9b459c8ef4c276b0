import { describe, expect, it } from 'vitest';
import { FUNCTION_LINES_MAX, functionLengthsOf, houseFunctionLengths } from '../../../../scripts/lib/function-lengths';

describe('function lengths', () => {
  it('measures every function, method and arrow from its first line to its last, with its name', () => {
    const text = [
      'export function outer(a: number) {',
      '  const inner = (b: number) => {',
      '    return b;',
      '  };',
      '  return inner(a);',
      '}',
      'class C {',
      '  method() {',
      '    return 1;',
      '  }',
      '}',
      'const short = () => 2;',
    ].join('\n');
    const found = functionLengthsOf('x.ts', text).map((f) => `${f.name}@${f.where}:${f.lines}`);
    expect(found.sort()).toEqual(['inner@x.ts:2:3', 'method@x.ts:8:3', 'outer@x.ts:1:6', 'short@x.ts:12:1'].sort());
  });

  it(`holds every function of site/src, worker/src, converter/ and scripts/ to ${FUNCTION_LINES_MAX} lines`, () => {
    const all = houseFunctionLengths();
    expect(all.some((f) => f.where.startsWith('converter/'))).toBe(true);
    expect(all.some((f) => f.where.startsWith('site/src/'))).toBe(true);
    expect(all.filter((f) => f.lines > FUNCTION_LINES_MAX).map((f) => `${f.where} ${f.name}: ${f.lines} lines`)).toEqual([]);
  });
});
