import { statSync } from 'node:fs';
import type { CodecModules } from './codecs/decode';
import { basename } from 'node:path';
import { InputError } from './errors';
import { readBounded, readRange } from './files';
import { gunzipCapped, isGzip } from './gzip';
import { dicomFilesUnder, isDicom, listDicomSeries, readDicomFile, readDicomSeries, wasmSyntax, type SeriesInfo } from './readers/dicom';
import { isMetaImage, readMetaImage } from './readers/metaimage';
import { isNrrd, readNrrd } from './readers/nrrd';
import { readNifti, sniffNifti } from './readers/nifti';
import { DEFAULT_LIMITS, type Limits, type Volume } from './volume';

export interface ReadOptions {
  limits: Limits;
  frame?: number;
  /** The WebAssembly codecs for compressed DICOM (loadCodecs); null: compressed frames other than RLE and JPEG lossless are refused. */
  codecs?: CodecModules | null;
  /** The series of a folder holding several (its number in --list-series, or its UID). */
  series?: string;
}

/**
 * Whether an input holds DICOM files whose transfer syntax needs a WebAssembly codec (JPEG,
 * JPEG-LS, JPEG 2000): only then are they loaded (they cost a few hundred milliseconds and tens
 * of megabytes). Reads each file's first bytes only; anything unreadable is left to the reader.
 */
export function needsWasmCodecs(path: string): boolean {
  const wasm = (file: string) => {
    try {
      const head = readRange(file, 0, Math.min(statSync(file).size, 4096));
      return isDicom(head) && wasmSyntax(head);
    } catch {
      return false;
    }
  };
  try {
    return statSync(path).isDirectory() ? dicomFilesUnder(path).some(wasm) : wasm(path);
  } catch {
    return false;
  }
}

/**
 * Reads any supported input: a folder holding one DICOM series, or a file recognised by its
 * content (NIfTI-1/2 plain or gzipped, DICOM, MetaImage .mha/.mhd, NRRD), never by its name alone.
 */
export function readInput(path: string, options: ReadOptions): Volume {
  let stat;
  try {
    stat = statSync(path);
  } catch {
    throw new InputError(`${path} does not exist or cannot be read`);
  }
  if (stat.isDirectory()) return readDicomSeries(path, options.limits, options.codecs ?? null, options.series);
  if (options.series !== undefined) throw new InputError('--series applies to a folder of DICOM files (a disc export), not to one file');
  const name = basename(path).toLowerCase();
  const raw = readBounded(path, options.limits);
  const claimsNifti = /\.nii(\.gz)?$/.test(name);
  if (claimsNifti && name.endsWith('.gz') && !isGzip(raw)) throw new InputError(`${basename(path)} is named .gz but is not gzip data`);
  const bytes = isGzip(raw) ? gunzipCapped(raw, options.limits.maxInflatedBytes) : raw;
  if (sniffNifti(bytes) || claimsNifti) return readNifti(bytes, options.limits, options.frame);
  if (isDicom(bytes)) return readDicomFile(bytes, options.limits, options.frame, options.codecs ?? null);
  if (isNrrd(bytes)) return readNrrd(bytes, path, options.limits, options.frame);
  if (isMetaImage(bytes)) return readMetaImage(bytes, path, options.limits, options.frame);
  if (/\.dcm$/.test(name)) throw new InputError(`${basename(path)} is not a DICOM file (no DICM preamble)`);
  throw new InputError(`${basename(path)} is not a volume this converter reads (NIfTI, DICOM, MetaImage, NRRD)`);
}

/** The series of a folder of DICOM files (--list-series), within the default limits. */
export function listSeriesIn(path: string, limits: Limits = DEFAULT_LIMITS): SeriesInfo[] {
  let stat;
  try {
    stat = statSync(path);
  } catch {
    throw new InputError(`${path} does not exist or cannot be read`);
  }
  if (!stat.isDirectory()) throw new InputError('--list-series takes a folder of DICOM files (a disc export)');
  return listDicomSeries(path, limits);
}
