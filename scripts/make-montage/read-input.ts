import { statSync } from 'node:fs';
import { basename } from 'node:path';
import { InputError } from './errors';
import { readBounded } from './files';
import { gunzipCapped, isGzip } from './gzip';
import { isDicom, readDicomFile, readDicomSeries } from './readers/dicom';
import { isMetaImage, readMetaImage } from './readers/metaimage';
import { isNrrd, readNrrd } from './readers/nrrd';
import { readNifti, sniffNifti } from './readers/nifti';
import type { Limits, Volume } from './volume';

export interface ReadOptions {
  limits: Limits;
  frame?: number;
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
  if (stat.isDirectory()) return readDicomSeries(path, options.limits);
  const name = basename(path).toLowerCase();
  const raw = readBounded(path, options.limits);
  const claimsNifti = /\.nii(\.gz)?$/.test(name);
  if (claimsNifti && name.endsWith('.gz') && !isGzip(raw)) throw new InputError(`${basename(path)} is named .gz but is not gzip data`);
  const bytes = isGzip(raw) ? gunzipCapped(raw, options.limits.maxInflatedBytes) : raw;
  if (sniffNifti(bytes) || claimsNifti) return readNifti(bytes, options.limits, options.frame);
  if (isDicom(bytes)) return readDicomFile(bytes, options.limits, options.frame);
  if (isNrrd(bytes)) return readNrrd(bytes, path, options.limits, options.frame);
  if (isMetaImage(bytes)) return readMetaImage(bytes, path, options.limits, options.frame);
  if (/\.dcm$/.test(name)) throw new InputError(`${basename(path)} is not a DICOM file (no DICM preamble)`);
  throw new InputError(`${basename(path)} is not a volume this converter reads (NIfTI, DICOM, MetaImage, NRRD)`);
}
