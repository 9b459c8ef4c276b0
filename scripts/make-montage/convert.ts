import { randomBytes } from 'node:crypto';
import { existsSync, mkdirSync, readdirSync, renameSync, rmSync, writeFileSync } from 'node:fs';
import { basename, dirname, join, resolve } from 'node:path';
import { MAX_PAGE_SIDE, type MontageManifest } from '../../contracts/montage';
import { readManifest } from '../../contracts/montage-schema';
import { convertSource, prepareVolume as prepareFrom, type ConvertOptions } from '../../converter/core';
import { InputError } from '../../converter/errors';
import { nodeSource } from './node/input';
import { NODE_PLATFORM } from './node/platform';
import type { Limits, Volume } from '../../converter/volume';
import type { CodecModules } from '../../converter/codecs/decode';

export type { ConvertOptions } from '../../converter/core';

export interface ConvertResult {
  manifest: MontageManifest;
  notes: string[];
  outDir: string;
}

/** A path's volume, made ready for pages (core.prepareVolume over the file system). */
export function prepareVolume(input: string, options: ConvertOptions, limits: Limits, codecs: CodecModules | null = null): Volume {
  return prepareFrom(nodeSource(input), options, limits, codecs, NODE_PLATFORM.inflaters);
}

/**
 * Converts a volume file or DICOM folder into `outDir`: page PNGs and manifest.json (the core,
 * core.ts, over the file system and node:zlib). Everything is written into a temporary folder
 * beside outDir and renamed at the end, so a failure leaves nothing.
 */
export async function convert(input: string, outDir: string, options: ConvertOptions = {}): Promise<ConvertResult> {
  const target = resolve(outDir);
  if (existsSync(target) && readdirSync(target).length > 0)
    throw new InputError(`${outDir} exists and is not empty; choose a new output folder`);
  const source = nodeSource(input);
  mkdirSync(dirname(target), { recursive: true });
  const temp = join(dirname(target), `.${basename(target)}.partial-${randomBytes(4).toString('hex')}`);
  mkdirSync(temp);
  try {
    const { manifest, notes } = await convertSource(source, options, NODE_PLATFORM, {
      write: ({ name, bytes }) => {
        // The producer holds itself to the contract the Worker and the viewer read it by.
        if (name === 'manifest.json') readManifest(JSON.parse(new TextDecoder().decode(bytes)), options.maxPageSide ?? MAX_PAGE_SIDE);
        writeFileSync(join(temp, name), bytes);
      },
    });
    if (existsSync(target)) rmSync(target, { recursive: true });
    renameSync(temp, target);
    return { manifest, notes, outDir: target };
  } catch (err) {
    rmSync(temp, { recursive: true, force: true });
    throw err;
  }
}
