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
