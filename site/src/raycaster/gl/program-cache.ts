import { finishProgram, programReady, startProgram, uniformLocations, withDefines, type Defines, type StartedProgram } from './program';

export interface CachedProgram {
  program: WebGLProgram;
  uniforms: Map<string, WebGLUniformLocation>;
  /** The variant's switches as `NAME=value` pairs. */
  key: string;
}

export interface ProgramCache {
  /** The variant for these switches, compiled now if it is not yet (throws if it does not compile). */
  get(defines: Defines): CachedProgram;
  /**
   * The variant if it is ready, else null: it compiles in the background where the browser can
   * (KHR_parallel_shader_compile), and one that fails is never tried again.
   */
  ifReady(defines: Defines): CachedProgram | null;
  dispose(): void;
}

const keyOf = (defines: Defines) =>
  Object.entries(defines)
    .map(([name, value]) => `${name}=${String(value)}`)
    .join(' ');

/**
 * One program per combination of a shader's compile-time switches, compiled when first used and
 * kept least recently used, at most `max`.
 */
export function createProgramCache(gl: WebGL2RenderingContext, vertexSource: string, fragmentSource: string, max: number): ProgramCache {
  // The map's order is the order of last use.
  const programs = new Map<string, CachedProgram>();
  const pending = new Map<string, StartedProgram | 'failed'>();
  const start = (defines: Defines) => startProgram(gl, vertexSource, withDefines(fragmentSource, defines));
  const keep = (key: string, found: CachedProgram) => {
    programs.delete(key);
    programs.set(key, found);
    for (const [old, { program }] of programs) {
      if (programs.size <= max) break;
      gl.deleteProgram(program);
      programs.delete(old);
    }
    return found;
  };
  const adopt = (key: string, started: StartedProgram): CachedProgram => {
    const program = finishProgram(gl, started);
    return { program, uniforms: uniformLocations(gl, program), key };
  };
  return {
    get(defines) {
      const key = keyOf(defines);
      return keep(key, programs.get(key) ?? adopt(key, start(defines)));
    },
    ifReady(defines) {
      const key = keyOf(defines);
      const found = programs.get(key);
      if (found) return keep(key, found);
      const started = pending.get(key) ?? start(defines);
      pending.set(key, started);
      if (started === 'failed' || !programReady(gl, started)) return null;
      try {
        const ready = adopt(key, started);
        pending.delete(key);
        return keep(key, ready);
      } catch {
        // The general variant still draws the same picture; do not try this one again.
        pending.set(key, 'failed');
        return null;
      }
    },
    dispose() {
      for (const { program } of programs.values()) gl.deleteProgram(program);
      for (const started of pending.values()) if (started !== 'failed') gl.deleteProgram(started.program);
    },
  };
}
