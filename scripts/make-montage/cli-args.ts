/** The converter's command line, parsed and checked in one step. */
import { parseArgs } from 'node:util';
import type { ConvertOptions } from './convert';
import { InputError } from './errors';

const USAGE = 'usage: make-montage <input> --out <dir> [--bits 8|16] [--window LO,HI] [--max-dim N] [--frame K] [--modality CT|MR|...] [--json]';

/** Parses the command line into the input, the output folder and the conversion options. */
export function parseCli(argv: string[]): { input: string; out: string; json: boolean; options: ConvertOptions } {
  let parsed;
  try {
    parsed = parseArgs({
      args: argv,
      allowPositionals: true,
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
  } catch (err) {
    throw new InputError(`${(err as Error).message}\n${USAGE}`);
  }
  const { values, positionals } = parsed;
  if (positionals.length !== 1 || !values.out) throw new InputError(USAGE);
  const options: ConvertOptions = {};
  if (values.bits !== undefined) {
    if (values.bits !== '8' && values.bits !== '16') throw new InputError('--bits must be 8 or 16');
    options.bits = values.bits === '8' ? 8 : 16;
  }
  if (values.window !== undefined) {
    const parts = values.window.split(',').map(Number);
    if (parts.length !== 2 || !parts.every(Number.isFinite) || !(parts[1]! > parts[0]!)) throw new InputError('--window must be LO,HI with LO < HI');
    options.window = [parts[0]!, parts[1]!];
  }
  const integer = (name: string, text: string | undefined, min: number) => {
    if (text === undefined) return undefined;
    const n = Number(text);
    if (!Number.isInteger(n) || n < min) throw new InputError(`--${name} must be an integer of at least ${min}`);
    return n;
  };
  const maxDim = integer('max-dim', values['max-dim'], 1);
  if (maxDim !== undefined) options.maxDim = maxDim;
  const frame = integer('frame', values.frame, 0);
  if (frame !== undefined) options.frame = frame;
  if (values.modality !== undefined) {
    if (!/^[A-Z]{2,4}$/.test(values.modality)) throw new InputError('--modality must be a DICOM modality code such as CT or MR');
    options.modality = values.modality;
  }
  return { input: positionals[0]!, out: values.out, json: values.json ?? false, options };
}
