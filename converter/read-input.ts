import type { CodecModules } from './codecs/decode';
import { InputError } from './errors';
import { isGzip, JS_INFLATERS, type Inflaters } from './inflate';
import { readDicomFile, readDicomSeries, wasmSyntax } from './readers/dicom';
import { isDicom, listDicomSeries, type SeriesInfo } from './readers/dicom-series';
import { isMetaImage, readMetaImage } from './readers/metaimage';
import { isNrrd, readNrrd } from './readers/nrrd';
import { readNifti, sniffNifti } from './readers/nifti';
import type { ReadContext } from './read-context';
import { baseName, readWhole, siblingPath, type InputSource, type SourceFile } from './source';
import { DEFAULT_LIMITS, type Limits, type Volume } from './volume';

export interface ReadOptions {
  limits: Limits;
  frame?: number;
  /** The WebAssembly codecs for compressed DICOM (loadCodecs); null: compressed frames other than RLE and JPEG lossless are refused. */
  codecs?: CodecModules | null;
  /** The series of a folder holding several (its number in --list-series, or its UID). */
  series?: string;
  /** gzip and zlib inflation (the core's own by default; the CLI hands in node:zlib's). */
  inflaters?: Inflaters;
}

/**
 * Whether an input holds DICOM files whose transfer syntax needs a WebAssembly codec (JPEG,
 * JPEG-LS, JPEG 2000): only then are they loaded (they cost a few hundred milliseconds and tens
 * of megabytes). Reads each file's first bytes only; anything unreadable is left to the reader.
 */
export function needsWasmCodecs(source: InputSource): boolean {
  const wasm = (file: SourceFile) => {
    try {
      const head = file.read(0, Math.min(file.size, 4096));
      return isDicom(head) && wasmSyntax(head);
    } catch {
      return false;
    }
  };
  try {
    return source.kind === 'folder' ? source.files().some(wasm) : wasm(source.file!);
  } catch {
    return false;
  }
}

/**
 * Reads any supported input: a folder holding one DICOM series, or a file recognised by its
 * content (NIfTI-1/2 plain or gzipped, DICOM, MetaImage .mha/.mhd, NRRD), never by its name alone.
 */
export function readInput(source: InputSource, options: ReadOptions): Volume {
  const { limits } = options;
  const inflaters = options.inflaters ?? JS_INFLATERS;
  if (source.kind === 'folder') return readDicomSeries(source, limits, options.codecs ?? null, options.series, options.frame);
  if (options.series !== undefined) throw new InputError('--series applies to a folder of DICOM files (a disc export), not to one file');
  const file = source.file!;
  const name = baseName(file.path).toLowerCase();
  const raw = readWhole(file, limits);
  const claimsNifti = /\.nii(\.gz)?$/.test(name);
  if (claimsNifti && name.endsWith('.gz') && !isGzip(raw)) throw new InputError(`${baseName(file.path)} is named .gz but is not gzip data`);
  const bytes = isGzip(raw) ? inflaters.gunzip(raw, limits.maxInflatedBytes) : raw;
  const context = { source, file, limits, inflaters, ...(options.frame !== undefined ? { frame: options.frame } : {}) };
  const nifti = sniffNifti(bytes);
  if (nifti?.pair && !/\.hdr$/.test(name.replace(/\.gz$/, '')))
    throw new InputError(
      `${baseName(file.path)} holds the header of a .hdr/.img pair (${nifti.analyze ? 'Analyze 7.5' : 'NIfTI "ni1"'}): give it as a .hdr beside its .img`,
    );
  if (nifti?.pair) return readNifti(bytes, limits, options.frame, pairImage(context, nifti.analyze ? 'an Analyze 7.5' : 'a NIfTI'));
  if (nifti || claimsNifti) return readNifti(bytes, limits, options.frame);
  if (isDicom(bytes)) return readDicomFile(bytes, limits, options.frame, options.codecs ?? null);
  if (isNrrd(bytes)) return readNrrd(bytes, context);
  if (isMetaImage(bytes)) return readMetaImage(bytes, context);
  if (/\.dcm$/.test(name)) throw new InputError(`${baseName(file.path)} is not a DICOM file (no DICM preamble)`);
  throw new InputError(`${baseName(file.path)} is not a volume this converter reads (NIfTI, DICOM, MetaImage, NRRD)`);
}

/** The voxels of a NIfTI .hdr/.img pair: the .img (or .img.gz) beside the header, by the header's name. */
function pairImage({ source, file, limits, inflaters }: ReadContext, kind: string): Uint8Array {
  const stem = baseName(file.path).replace(/\.hdr(\.gz)?$/i, '');
  const img = /\.HDR(\.GZ)?$/.test(baseName(file.path)) ? 'IMG' : 'img';
  for (const name of [`${stem}.${img}`, `${stem}.${img}.gz`, `${stem}.${img}.GZ`]) {
    const found = source.at(siblingPath(file.path, name));
    if (!found) continue;
    const raw = readWhole(found, limits);
    return isGzip(raw) ? inflaters.gunzip(raw, limits.maxInflatedBytes) : raw;
  }
  throw new InputError(`this is the header of ${kind} .hdr/.img pair, and ${stem}.${img} is not beside it (give both files)`);
}

/** The series of a folder of DICOM files (--list-series), within the default limits. */
export function listSeriesIn(source: InputSource, limits: Limits = DEFAULT_LIMITS): SeriesInfo[] {
  if (source.kind !== 'folder') throw new InputError('--list-series takes a folder of DICOM files (a disc export)');
  return listDicomSeries(source, limits);
}
