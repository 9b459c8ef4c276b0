/// <reference lib="webworker" />
/**
 * The converter in a Web Worker: the CLI's core (converter/core.ts) over the files the
 * user picked, read with FileReaderSync by byte ranges; the montage is kept in memory and handed
 * back to the page. Nothing is sent anywhere: the only requests a conversion can make are for
 * this site's own codec files, and only for a compressed DICOM study.
 */
import { convertSource, jsPlatform, type LabelSource } from '../../../converter/core';
import { InputError } from '../../../converter/errors';
import { listSeriesIn } from '../../../converter/read-input';
import { chooseInput, countingSource, listSource, type SourceFile, VOLUME_FILE } from '../../../converter/source';
import { DEFAULT_LIMITS } from '../../../converter/volume';
import { loadBrowserCodecs } from './codecs';
import { deflatePool } from './deflate-pool';
import type { ConvertMessage, ConvertRequest, PickedFile } from './messages';

const post = (message: ConvertMessage, transfer: Transferable[] = []) =>
  (self as unknown as DedicatedWorkerGlobalScope).postMessage(message, transfer);

/** A picked file read by ranges, synchronously (a worker may: FileReaderSync). */
function pickedFile(reader: FileReaderSync, { path, file }: PickedFile): SourceFile {
  return {
    path,
    size: file.size,
    read(position, length) {
      if (position + length > file.size) throw new InputError(`${file.name} ended early`);
      let buffer: ArrayBuffer;
      try {
        buffer = reader.readAsArrayBuffer(file.slice(position, position + length));
      } catch {
        throw new InputError(`${file.name} could not be read (was it moved or deleted?)`);
      }
      return new Uint8Array(buffer);
    },
  };
}

/**
 * A lone gzip file (a .nii.gz) inflated by the browser's own DecompressionStream (native, about
 * three times fflate's speed), within the converter's cap; the core then reads the plain bytes. Null
 * where that cannot be done (no DecompressionStream, not gzip, damaged, over the cap): the core
 * inflates it then, and says what is wrong in the CLI's words.
 */
async function inflatedNatively(picked: PickedFile, maxBytes: number): Promise<PickedFile | null> {
  if (typeof DecompressionStream === 'undefined') return null;
  const head = new Uint8Array(await picked.file.slice(0, 2).arrayBuffer());
  if (head[0] !== 0x1f || head[1] !== 0x8b) return null;
  const parts: Uint8Array<ArrayBuffer>[] = [];
  let total = 0;
  try {
    const reader = picked.file.stream().pipeThrough(new DecompressionStream('gzip')).getReader();
    for (;;) {
      const { done, value } = await reader.read();
      if (done) break;
      total += value.length;
      if (total > maxBytes) {
        await reader.cancel();
        return null;
      }
      parts.push(value);
    }
  } catch {
    return null;
  }
  const path = picked.path.replace(/\.gz$/i, '');
  return { path, file: new File(parts, path.slice(path.lastIndexOf('/') + 1)) };
}

/** The label map picked beside the study, read as the study is; several files are a folder of masks (a file a segment). */
function labelSource(reader: FileReaderSync, labels: NonNullable<ConvertRequest['labels']>): LabelSource {
  const entries = labels.files.map((f) => pickedFile(reader, f));
  // One volume file (with its detached data, a .hdr's .img) is a label map; several are masks.
  const volumes = entries.filter((e) => VOLUME_FILE.test(e.path)).length;
  const source = volumes <= 1 ? chooseInput(entries[0]!.path, entries) : listSource(`${volumes} masks`, entries);
  return { source, ...(labels.names !== undefined ? { names: labels.names } : {}) };
}

async function run(request: ConvertRequest): Promise<void> {
  const started = performance.now();
  if (request.files.length === 1) {
    const inflated = await inflatedNatively(request.files[0]!, DEFAULT_LIMITS.maxInflatedBytes);
    if (inflated) request = { ...request, files: [inflated] };
  }
  const reader = new FileReaderSync();
  const total = request.files.reduce((n, f) => n + f.file.size, 0);
  let bytes = 0;
  let lastSaid = 0;
  const source = countingSource(
    chooseInput(
      request.name,
      request.files.map((f) => pickedFile(reader, f)),
    ),
    (n) => {
      bytes += n;
      // Several times a second at most, and always at the end.
      const now = performance.now();
      if (now - lastSaid > 100 || bytes >= total) {
        lastSaid = now;
        post({ type: 'read', bytes: Math.min(bytes, total), total });
      }
    },
  );
  if (source.kind === 'folder' && request.series === undefined) {
    const series = listSeriesIn(source, DEFAULT_LIMITS);
    if (series.length > 1 && series.filter((s) => s.volume).length !== 1) {
      post({ type: 'series', series });
      return;
    }
  }
  const files: Array<{ name: string; bytes: ArrayBuffer }> = [];
  const pool = deflatePool();
  let result;
  try {
    result = await convertSource(
      source,
      request.series !== undefined ? { series: request.series } : {},
      jsPlatform(loadBrowserCodecs, pool.deflate),
      {
        write: ({ name, bytes: data }) =>
          void files.push({
            name,
            bytes: data.buffer.byteLength === data.byteLength ? (data.buffer as ArrayBuffer) : (data.slice().buffer as ArrayBuffer),
          }),
        onRead: (dims) => post({ type: 'volume', dims }),
        onSlices: (done, of) => post({ type: 'slices', done, total: of }),
      },
      request.labels ? [labelSource(reader, request.labels)] : [],
    );
  } finally {
    pool.close();
  }
  const { manifest, segmentations, notes } = result;
  post(
    { type: 'done', manifest, segmentations, files, notes, ms: Math.round(performance.now() - started) },
    files.map((f) => f.bytes),
  );
}

self.addEventListener('message', (event: MessageEvent<ConvertRequest>) => {
  run(event.data).catch((err: unknown) => {
    // The CLI's own words for a problem with the input; nothing of the converter's inside otherwise.
    post({
      type: 'error',
      message:
        err instanceof InputError
          ? err.message
          : 'the converter failed on this input (an internal error); the command-line converter may say more',
    });
    if (!(err instanceof InputError)) console.error(err);
  });
});
