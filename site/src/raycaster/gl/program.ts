import type { Defines } from '../shader-inputs';

/** Compiles and links a program; throws with the info log and the numbered source on failure. */
export function createProgram(gl: WebGL2RenderingContext, vertexSource: string, fragmentSource: string): WebGLProgram {
  const started = startProgram(gl, vertexSource, fragmentSource);
  return finishProgram(gl, started);
}

export interface StartedProgram {
  program: WebGLProgram;
  shaders: Array<{ shader: WebGLShader; source: string }>;
}

/**
 * Starts compiling and linking without asking how it went, which is what would wait for it: with
 * KHR_parallel_shader_compile the driver works on it meanwhile (see programReady).
 */
export function startProgram(gl: WebGL2RenderingContext, vertexSource: string, fragmentSource: string): StartedProgram {
  const program = gl.createProgram();
  if (!program || gl.isContextLost()) throw new ContextLostError();
  const shaders = (
    [
      [gl.VERTEX_SHADER, vertexSource],
      [gl.FRAGMENT_SHADER, fragmentSource],
    ] as const
  ).map(([type, source]) => {
    const shader = gl.createShader(type);
    if (!shader) throw new ContextLostError();
    gl.shaderSource(shader, source);
    gl.compileShader(shader);
    gl.attachShader(program, shader);
    return { shader, source };
  });
  gl.linkProgram(program);
  return { program, shaders };
}

/** Whether a started program can be finished without waiting (always, without the extension). */
export function programReady(gl: WebGL2RenderingContext, started: StartedProgram): boolean {
  const parallel = gl.getExtension('KHR_parallel_shader_compile');
  return !parallel || Boolean(gl.getProgramParameter(started.program, parallel.COMPLETION_STATUS_KHR));
}

/** The graphics context is gone (the driver reset it, often for want of memory). */
export class ContextLostError extends Error {
  override name = 'ContextLostError';
  constructor() {
    super('the graphics context was lost (the device may be out of graphics memory); reload the page to try again');
  }
}

/**
 * The linked program; throws with the info log (and the numbered source) on failure, or
 * ContextLostError when the context is gone: a lost context fails every compile with an empty
 * log, which is no compile error, and a real one always says what is wrong.
 */
export function finishProgram(gl: WebGL2RenderingContext, { program, shaders }: StartedProgram): WebGLProgram {
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
    if (gl.isContextLost()) throw new ContextLostError();
    for (const { shader, source } of shaders) {
      if (gl.getShaderParameter(shader, gl.COMPILE_STATUS)) continue;
      const log = gl.getShaderInfoLog(shader)?.trim();
      if (!log || gl.isContextLost()) throw new ContextLostError();
      const numbered = source
        .split('\n')
        .map((line, i) => `${String(i + 1).padStart(4)}  ${line}`)
        .join('\n');
      throw new Error(`shader compile error: ${log}\n${numbered}`);
    }
    const log = gl.getProgramInfoLog(program)?.trim();
    if (!log || gl.isContextLost()) throw new ContextLostError();
    throw new Error(`program link error: ${log}`);
  }
  for (const { shader } of shaders) gl.deleteShader(shader);
  return program;
}

/** The locations of every active uniform, by name. */
export function uniformLocations(gl: WebGL2RenderingContext, program: WebGLProgram): Map<string, WebGLUniformLocation> {
  const map = new Map<string, WebGLUniformLocation>();
  const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS) as number;
  for (let i = 0; i < count; i++) {
    const info = gl.getActiveUniform(program, i);
    if (!info) continue;
    const name = info.name.replace(/\[0\]$/, '');
    const location = gl.getUniformLocation(program, info.name);
    if (location) map.set(name, location);
  }
  return map;
}

export type { Defines } from '../shader-inputs';

/** The source with one `#define` per switch right after its `#version` line (which must stay first). */
export function withDefines(source: string, defines: Defines): string {
  const newline = source.indexOf('\n');
  if (!source.startsWith('#version') || newline < 0) throw new Error('shader source must start with its #version line');
  const lines = Object.entries(defines).map(([name, value]) => {
    if (!/^[A-Z][A-Z0-9_]*$/.test(name)) throw new Error(`bad shader switch name: ${name}`);
    if (typeof value === 'number' && !Number.isInteger(value)) throw new Error(`shader switch ${name} must be an integer`);
    return `#define ${name} ${String(value)}\n`;
  });
  return source.slice(0, newline + 1) + lines.join('') + source.slice(newline + 1);
}

/** The source with each `#include "name"` line replaced by that chunk (GLSL ES has no includes of its own). */
export function withIncludes(source: string, chunks: Record<string, string>): string {
  return source.replace(/^#include "([^"]+)"$/gm, (_, name: string) => {
    const chunk = Object.hasOwn(chunks, name) ? chunks[name] : undefined;
    if (chunk === undefined) throw new Error(`shader include not found: ${name}`);
    return chunk;
  });
}
