/**
 * What the converter reads from: one file, or a folder of many (a disc export), each file read by
 * byte ranges. The CLI serves it from the file system (node/input.ts); the browser's converter
 * worker serves it from the files a user picked or dropped (read with FileReaderSync). The readers
 * see only this, so they run the same in both.
 */
import { InputError } from './errors';
import type { Limits } from './volume';

export interface SourceFile {
  /** Its path inside the input, '/'-separated (a single file's is its name). */
  readonly path: string;
  readonly size: number;
  /** `length` bytes at `position` (an InputError when the file ends before them). */
  read(position: number, length: number): Uint8Array;
}

export interface InputSource {
  /** What the user named (a path or a folder's name), for messages. */
  readonly name: string;
  /** One volume file (`file`), or a folder of DICOM files (`files()`). */
  readonly kind: 'file' | 'folder';
  readonly file?: SourceFile;
  /** A folder's files (DICOMDIR and hidden files left out), sorted by path. */
  files(): SourceFile[];
  /** The file at `path` (relative to the input's folder), or null where there is none. */
  at(path: string): SourceFile | null;
}

/** The most files a folder may hold (a disc export holds a few thousand). */
export const MAX_FILES = 100_000;
/** How deep a folder is searched (disc exports nest patient / study / series folders). */
export const MAX_DEPTH = 8;

/** The last part of a path. */
export const baseName = (path: string) => path.slice(path.lastIndexOf('/') + 1);

/** Whether a folder's file is one to look at: no part of its path hidden, not the DICOMDIR index. */
export function isCandidate(path: string): boolean {
  const parts = path.split('/');
  return parts.length <= MAX_DEPTH + 1 && !parts.some((p) => p.startsWith('.')) && baseName(path).toUpperCase() !== 'DICOMDIR';
}

/** The order files are listed in, the same on every platform (by path, code unit by code unit). */
export const byPath = (a: SourceFile, b: SourceFile) => (a.path < b.path ? -1 : a.path > b.path ? 1 : 0);

/** A whole file, after checking its size against the limits. */
export function readWhole(file: SourceFile, limits: Limits): Uint8Array {
  if (file.size > limits.maxInflatedBytes)
    throw new InputError(`${baseName(file.path)} is ${file.size} bytes, over the limit of ${limits.maxInflatedBytes}`);
  return file.read(0, file.size);
}

/**
 * The path of a detached data file named in a header, beside the header, refusing names that climb
 * out of the header's folder (a header must not make the converter read arbitrary files).
 */
export function siblingPath(headerPath: string, name: string): string {
  const outside = () => new InputError(`the header names a data file outside its folder: ${name}`);
  if (name.startsWith('/') || /^[a-zA-Z]:[\\/]/.test(name) || name.includes('\\') || name.includes('\0')) throw outside();
  const parts = headerPath.split('/').slice(0, -1);
  const depth = parts.length;
  for (const part of name.split('/')) {
    if (part === '' || part === '.') continue;
    if (part === '..') {
      if (parts.length <= depth) throw outside();
      parts.pop();
    } else parts.push(part);
  }
  if (parts.length === depth) throw outside();
  return parts.join('/');
}

/** The detached data file a header names, or an InputError saying it is missing. */
export function siblingFile(source: InputSource, header: SourceFile, name: string): SourceFile {
  const path = siblingPath(header.path, name);
  const file = source.at(path);
  if (!file) throw new InputError(`${baseName(path)} does not exist or cannot be read`);
  return file;
}

/** A source whose reads are counted (the browser's byte progress). */
export function countingSource(source: InputSource, onBytes: (n: number) => void): InputSource {
  const wrap = (f: SourceFile): SourceFile => ({
    path: f.path,
    size: f.size,
    read: (position, length) => {
      const bytes = f.read(position, length);
      onBytes(bytes.length);
      return bytes;
    },
  });
  return {
    name: source.name,
    kind: source.kind,
    ...(source.file ? { file: wrap(source.file) } : {}),
    files: () => source.files().map(wrap),
    at: (path) => {
      const f = source.at(path);
      return f ? wrap(f) : null;
    },
  };
}

/** A source over files held in memory or handed in by a browser: `{ path, size, read }` each. */
export function listSource(name: string, entries: SourceFile[], main?: SourceFile): InputSource {
  const index = new Map(entries.map((e) => [e.path, e]));
  const sorted = entries.filter((e) => isCandidate(e.path)).sort(byPath);
  if (sorted.length > MAX_FILES) throw new InputError(`${name} holds more than ${MAX_FILES} files`);
  return {
    name,
    kind: main ? 'file' : 'folder',
    ...(main ? { file: main } : {}),
    files: () => sorted,
    at: (path) => index.get(path) ?? null,
  };
}

/** Names that are a volume file of their own (the rest of a picked set are its data files, or DICOM). */
export const VOLUME_FILE = /\.(nii|nii\.gz|hdr|hdr\.gz|mha|mhd|nrrd|nhdr)$/i;

/**
 * What a set of picked or dropped files is: one volume file (with its detached data file beside
 * it, for .mhd and .nhdr), or DICOM files (a series, or a disc's folder).
 */
export function chooseInput(name: string, entries: SourceFile[]): InputSource {
  if (entries.length === 0) throw new InputError('no file was chosen');
  const volumes = entries.filter((e) => VOLUME_FILE.test(e.path));
  if (entries.length === 1) return listSource(name, entries, entries[0]);
  if (volumes.length === 1) return listSource(name, entries, volumes[0]);
  if (volumes.length > 1)
    throw new InputError(
      `${volumes.length} volume files were chosen (${volumes
        .map((v) => baseName(v.path))
        .slice(0, 4)
        .join(', ')}); open one at a time`,
    );
  return listSource(name, entries);
}

/** A file held in memory (tests; a browser's file once read). */
export function memoryFile(path: string, bytes: Uint8Array): SourceFile {
  return {
    path,
    size: bytes.length,
    read(position, length) {
      if (position + length > bytes.length) throw new InputError(`${baseName(path)} ended early`);
      return bytes.subarray(position, position + length);
    },
  };
}

/** Bytes as Latin-1 text, one character per byte (text headers; the same in Node and the browser). */
export function latin1(bytes: Uint8Array): string {
  let out = '';
  for (let i = 0; i < bytes.length; i += 8192) out += String.fromCharCode(...bytes.subarray(i, i + 8192));
  return out;
}
