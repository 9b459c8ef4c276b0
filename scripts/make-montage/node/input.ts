import { closeSync, openSync, readdirSync, readSync, statSync } from 'node:fs';
import { basename, dirname, join, resolve } from 'node:path';
import { InputError } from '../../../converter/errors';
import { byPath, isCandidate, MAX_DEPTH, MAX_FILES, type InputSource, type SourceFile } from '../../../converter/source';

/** A file of the file system as a SourceFile, read by ranges. */
function fileAt(absolute: string, path: string, size: number): SourceFile {
  return {
    path,
    size,
    read(position, length) {
      const out = new Uint8Array(length);
      let fd: number;
      try {
        fd = openSync(absolute, 'r');
      } catch {
        throw new InputError(`${basename(absolute)} does not exist or cannot be read`);
      }
      try {
        let done = 0;
        while (done < length) {
          const n = readSync(fd, out, done, length - done, position + done);
          if (n === 0) throw new InputError(`${basename(absolute)} ended early`);
          done += n;
        }
      } finally {
        closeSync(fd);
      }
      return out;
    },
  };
}

/** A regular file's SourceFile, or null where there is none. */
function statFile(absolute: string, path: string): SourceFile | null {
  try {
    const stat = statSync(absolute);
    return stat.isFile() ? fileAt(absolute, path, stat.size) : null;
  } catch {
    return null;
  }
}

/** The CLI's input: a file, or a folder searched (to MAX_DEPTH) for its files. */
export function nodeSource(input: string): InputSource {
  let stat;
  try {
    stat = statSync(input);
  } catch {
    throw new InputError(`${input} does not exist or cannot be read`);
  }
  if (!stat.isDirectory()) {
    const folder = dirname(resolve(input));
    const file = fileAt(resolve(input), basename(input), stat.size);
    return {
      name: input,
      kind: 'file',
      file,
      files: () => [file],
      at: (path) => (path === file.path ? file : statFile(join(folder, path), path)),
    };
  }
  const root = resolve(input);
  let listed: SourceFile[] | undefined;
  const files = () => {
    if (listed) return listed;
    const out: SourceFile[] = [];
    const walk = (dir: string, prefix: string, depth: number) => {
      if (depth > MAX_DEPTH) return;
      for (const name of readdirSync(dir).sort()) {
        const path = prefix ? `${prefix}/${name}` : name;
        if (!isCandidate(path)) continue;
        const absolute = join(dir, name);
        const entry = statSync(absolute);
        if (entry.isDirectory()) walk(absolute, path, depth + 1);
        else if (entry.isFile()) {
          if (out.length >= MAX_FILES) throw new InputError(`${input} holds more than ${MAX_FILES} files`);
          out.push(fileAt(absolute, path, entry.size));
        }
      }
    };
    walk(root, '', 0);
    return (listed = out.sort(byPath));
  };
  return { name: input, kind: 'folder', files, at: (path) => statFile(join(root, path), path) };
}
