/** The converter's command line, parsed and checked in one step. */
import { defineCli, integerOption, parseCommandLine, UsageError } from '../lib/cli';
import type { ConvertOptions } from './convert';

export const MAKE_MONTAGE = defineCli({
  name: 'make-montage',
  usage: `usage: make-montage <input> --out <dir> [--bits 8|16] [--window LO,HI] [--max-dim N] [--frame K] [--modality CT|MR|...] [--json]
  <input>        a .nii/.nii.gz, a folder holding one DICOM series, a multi-frame DICOM file, a .mha/.mhd or an .nrrd
  --out DIR      the folder to write (must not exist yet)
  --bits 8|16    page depth; 16 keeps every stored integer, 8 stores a window (default: 8 when the values fit a byte)
  --window LO,HI the physical window of 8-bit pages (implies --bits 8)
  --max-dim N    downsample so that no side exceeds N voxels
  --frame K      the frame of a 4D input (0-based)
  --modality M   a DICOM modality code when the input does not say (CT, MR, ...)
  --json         one line of JSON on stdout instead of the summary`,
  internalError: 'internal error while converting; nothing was written (set DEBUG=1 for details)',
  options: {
    out: { type: 'string' },
    bits: { type: 'string' },
    window: { type: 'string' },
    'max-dim': { type: 'string' },
    frame: { type: 'string' },
    modality: { type: 'string' },
    json: { type: 'boolean', default: false },
  },
});

/** Parses the command line into the input, the output folder and the conversion options. */
export function parseCli(argv: string[]): { input: string; out: string; json: boolean; options: ConvertOptions } {
  const { values, positionals } = parseCommandLine(MAKE_MONTAGE, argv);
  if (positionals.length !== 1 || !values.out) throw new UsageError('name one input and --out');
  const options: ConvertOptions = {};
  if (values.bits !== undefined) {
    if (values.bits !== '8' && values.bits !== '16') throw new UsageError('--bits must be 8 or 16');
    options.bits = values.bits === '8' ? 8 : 16;
  }
  if (values.window !== undefined) {
    const parts = values.window.split(',').map(Number);
    if (parts.length !== 2 || !parts.every(Number.isFinite) || !(parts[1]! > parts[0]!)) throw new UsageError('--window must be LO,HI with LO < HI');
    if (options.bits === 16) throw new UsageError('--window makes 8-bit pages; it cannot be combined with --bits 16 (16-bit pages keep every value)');
    options.window = [parts[0]!, parts[1]!];
  }
  const maxDim = integerOption('max-dim', values['max-dim'], 1);
  if (maxDim !== undefined) options.maxDim = maxDim;
  const frame = integerOption('frame', values.frame, 0);
  if (frame !== undefined) options.frame = frame;
  if (values.modality !== undefined) {
    if (!/^[A-Z]{2,4}$/.test(values.modality)) throw new UsageError('--modality must be a DICOM modality code such as CT or MR');
    options.modality = values.modality;
  }
  return { input: positionals[0]!, out: values.out, json: values.json ?? false, options };
}
