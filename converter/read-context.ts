import type { Inflaters } from './inflate';
import type { InputSource, SourceFile } from './source';
import type { Limits } from './volume';

/** What a reader of a header format needs besides the file's bytes: where its data file may lie, the limits, the inflaters. */
export interface ReadContext {
  source: InputSource;
  /** The header's own file (a detached data file is looked for beside it). */
  file: SourceFile;
  limits: Limits;
  frame?: number;
  inflaters: Inflaters;
}
