/** Compiles and links a program; throws with the info log and the numbered source on failure. */
export function createProgram(gl: WebGL2RenderingContext, vertexSource: string, fragmentSource: string): WebGLProgram {
  const compile = (type: number, source: string) => {
    const shader = gl.createShader(type);
    if (!shader) throw new Error('could not create a shader (context lost?)');
    gl.shaderSource(shader, source);
    gl.compileShader(shader);
    if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS) && !gl.isContextLost()) {
      const numbered = source.split('\n').map((line, i) => `${String(i + 1).padStart(4)}  ${line}`).join('\n');
      throw new Error(`shader compile error: ${gl.getShaderInfoLog(shader)}\n${numbered}`);
    }
    return shader;
  };
  const program = gl.createProgram();
  if (!program) throw new Error('could not create a program (context lost?)');
  gl.attachShader(program, compile(gl.VERTEX_SHADER, vertexSource));
  gl.attachShader(program, compile(gl.FRAGMENT_SHADER, fragmentSource));
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS) && !gl.isContextLost()) throw new Error(`program link error: ${gl.getProgramInfoLog(program)}`);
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

/** Compile-time switches of a shader variant: each becomes `#define NAME value`. */
export type Defines = Record<string, number | boolean>;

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
