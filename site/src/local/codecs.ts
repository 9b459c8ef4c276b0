/**
 * The WebAssembly codecs for compressed DICOM in the browser: the same Cornerstone builds the CLI
 * loads (node/codecs.ts), fetched from this site only when a study's transfer syntax needs them.
 */
import type { CodecModules } from '../../../converter/codecs/decode';
import jpegWasm from '@cornerstonejs/codec-libjpeg-turbo-8bit/decodewasm?url';
import jpegLsWasm from '@cornerstonejs/codec-charls/decodewasm?url';
import j2kWasm from '@cornerstonejs/codec-openjpeg/decodewasm?url';
import htj2kWasm from '@cornerstonejs/codec-openjph/wasm?url';

type Factory = (options: { locateFile: () => string; print: () => void; printErr: () => void }) => Promise<Record<string, unknown>>;
/** Emscripten's output hooks, silenced: OpenJPEG logs "[INFO] ..." lines for every frame it decodes. */
const quiet = () => {};

let loaded: Promise<CodecModules> | null = null;

export function loadBrowserCodecs(): Promise<CodecModules> {
  loaded ??= (async () => {
    const load = async (module: Promise<{ default: unknown }>, wasm: string, name: string) => {
      const factory = (await module).default as Factory;
      const instance = await factory({ locateFile: () => wasm, print: quiet, printErr: quiet });
      return instance[name] as CodecModules['jpeg'];
    };
    const [jpeg, jpegLs, j2k, htj2k] = await Promise.all([
      load(import('@cornerstonejs/codec-libjpeg-turbo-8bit/decodewasmjs'), jpegWasm, 'JPEGDecoder'),
      load(import('@cornerstonejs/codec-charls/decodewasmjs'), jpegLsWasm, 'JpegLSDecoder'),
      load(import('@cornerstonejs/codec-openjpeg/decodewasmjs'), j2kWasm, 'J2KDecoder'),
      load(import('@cornerstonejs/codec-openjph/wasmjs'), htj2kWasm, 'HTJ2KDecoder'),
    ]);
    return { jpeg, jpegLs, j2k, htj2k };
  })();
  return loaded;
}
