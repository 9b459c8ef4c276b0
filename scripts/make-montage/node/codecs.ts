import { createRequire } from 'node:module';
import type { CodecModules } from '../../../converter/codecs/decode';

const require = createRequire(import.meta.url);
let loaded: Promise<CodecModules> | null = null;
const quiet = () => {};

/** The WebAssembly codecs for Node (loaded once per process, on the first compressed input). */
export function loadCodecs(): Promise<CodecModules> {
  loaded ??= (async () => {
    const load = async (module: string, name: string) => {
      type Factory = (module?: Record<string, unknown>) => Promise<Record<string, unknown>>;
      const factory = require(module) as Factory | { default: Factory };
      // Emscripten's output hooks: OpenJPEG writes "[INFO] ..." lines for every frame it decodes.
      const instance = await (typeof factory === 'function' ? factory : factory.default)({ print: quiet, printErr: quiet });
      return instance[name] as CodecModules['jpeg'];
    };
    const [jpeg, jpegLs, j2k, htj2k] = await Promise.all([
      load('@cornerstonejs/codec-libjpeg-turbo-8bit/decodewasmjs', 'JPEGDecoder'),
      load('@cornerstonejs/codec-charls/decodewasmjs', 'JpegLSDecoder'),
      load('@cornerstonejs/codec-openjpeg/decodewasmjs', 'J2KDecoder'),
      load('@cornerstonejs/codec-openjph/wasmjs', 'HTJ2KDecoder'),
    ]);
    return { jpeg, jpegLs, j2k, htj2k };
  })();
  return loaded;
}
