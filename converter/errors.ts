/** A problem with the input (or the options): the CLI prints its one-line message and exits 1. */
export class InputError extends Error {
  override name = 'InputError';
}

/** Throws an InputError with `message` unless `condition` holds. */
export function ensure(condition: unknown, message: string): asserts condition {
  if (!condition) throw new InputError(message);
}
