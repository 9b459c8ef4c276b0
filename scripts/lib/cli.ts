// One way for every command-line tool here (make-montage, dataset:*, admin) to read its arguments
// and to fail: Node's parseArgs with --help on each, one error shape ("<tool>: <message>" on stderr,
// exit 1, and the usage after a mistake in the arguments), never a stack trace.
import { parseArgs, type ParseArgsConfig } from 'node:util';
import { InputError } from '../../converter/errors';

type Options = NonNullable<ParseArgsConfig['options']>;

/** A mistake in the arguments: printed with the tool's usage. */
export class UsageError extends InputError {
  override name = 'UsageError';
}

export interface CliSpec<O extends Options> {
  /** The tool's name, as its messages start. */
  name: string;
  /** The usage text --help prints (first line: the synopsis). */
  usage: string;
  options: O;
  /** What an unexpected failure says (no internals); the default suits most tools. */
  internalError?: string;
}

/** A tool's spec, its option types kept exact (so parsed values are typed by them). */
export function defineCli<O extends Options>(spec: CliSpec<O>): CliSpec<O> {
  return spec;
}

/** Parses argv by the spec; an unknown option or a missing value is a UsageError. */
export function parseCommandLine<O extends Options>(spec: CliSpec<O>, argv: string[]) {
  try {
    return parseArgs({ args: argv, allowPositionals: true, strict: true, options: spec.options });
  } catch (err) {
    throw new UsageError((err as Error).message.split('\n')[0]!);
  }
}

/** An integer option of at least `min`, or undefined when it was not given. */
export function integerOption(name: string, text: string | undefined, min: number): number | undefined {
  if (text === undefined) return undefined;
  const n = Number(text);
  if (!Number.isInteger(n) || n < min) throw new UsageError(`--${name} must be an integer of at least ${min}`);
  return n;
}

/** The text an error is reported with: an InputError's own message; anything else says only that it was internal. */
export function describeFailure(err: unknown, spec: { usage: string; internalError?: string }): string {
  if (err instanceof UsageError) return `${err.message}\n${spec.usage}`;
  if (err instanceof InputError) return err.message;
  return spec.internalError ?? 'internal error (set DEBUG=1 for details)';
}

/** Runs a tool's main with --help (or -h) answered from its usage, and every failure in the one shape. */
export function runCli(
  spec: { name: string; usage: string; internalError?: string },
  main: (argv: string[]) => Promise<void>,
  argv = process.argv.slice(2),
): void {
  if (argv.includes('--help') || argv.includes('-h')) {
    console.log(spec.usage);
    return;
  }
  main(argv).catch((err: unknown) => {
    console.error(`${spec.name}: ${describeFailure(err, spec)}`);
    if (process.env['DEBUG'] && !(err instanceof InputError)) console.error(err);
    process.exitCode = 1;
  });
}

/**
 * For tools whose work runs at the top level (the benchmarks): --help prints the usage and exits 0;
 * a mistake in the arguments prints "<tool>: <message>" and the usage, and exits 1, before anything
 * is started. `check` validates the parsed values further (throwing UsageError the same way).
 */
export function parseToolArgs<O extends Options, T>(
  spec: CliSpec<O>,
  check: (parsed: ReturnType<typeof parseCommandLine<O>>) => T,
  argv = process.argv.slice(2),
): T {
  if (argv.includes('--help') || argv.includes('-h')) {
    console.log(spec.usage);
    process.exit(0);
  }
  try {
    return check(parseCommandLine(spec, argv));
  } catch (err) {
    if (!(err instanceof UsageError)) throw err;
    console.error(`${spec.name}: ${describeFailure(err, spec)}`);
    process.exit(1);
  }
}
