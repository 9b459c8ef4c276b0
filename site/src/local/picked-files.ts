import { VOLUME_FILE } from '../../../converter/source';
import type { ConvertRequest, PickedFile } from './messages';

/** The label map or DICOM SEG, or the masks (a file a segment), and its names file's text, chosen beside a study, if any. */
export async function chosenLabels(labels: HTMLInputElement, names: HTMLInputElement): Promise<ConvertRequest['labels'] | undefined> {
  const files = Array.from(labels.files ?? [], (file) => ({ path: file.name, file }));
  if (!files.length) return undefined;
  const text = names.files?.[0] ? await names.files[0].text() : undefined;
  return { files, ...(text !== undefined ? { names: text } : {}) };
}

/** What the segmentation chosen in `labels` is called: its (volume) file's name, or how many masks. */
export function labelsTitle(labels: HTMLInputElement): string {
  const files = Array.from(labels.files ?? []);
  const volumes = files.filter((f) => VOLUME_FILE.test(f.name));
  if (volumes.length > 1) return `${volumes.length} masks`;
  return (volumes[0] ?? files[0])?.name ?? 'Label map';
}

/**
 * What a file input holds: each file with its path inside the picked folder (the folder's own
 * name dropped, so paths read as the CLI's do inside the folder), or a lone file by its name.
 */
export function fromInput(list: FileList): { name: string; files: PickedFile[] } {
  const files = Array.from(list, (file) => {
    const relative = file.webkitRelativePath;
    return { path: relative ? relative.slice(relative.indexOf('/') + 1) : file.name, file };
  });
  const first = list[0];
  const folder = first?.webkitRelativePath ? first.webkitRelativePath.split('/')[0]! : null;
  return { name: folder ?? (files.length === 1 ? files[0]!.file.name : `${files.length} files`), files };
}

function entryFile(entry: FileSystemFileEntry): Promise<File> {
  return new Promise((resolve, reject) => entry.file(resolve, reject));
}

/** A directory's entries (readEntries answers in batches until it answers none). */
async function entriesOf(dir: FileSystemDirectoryEntry): Promise<FileSystemEntry[]> {
  const reader = dir.createReader();
  const all: FileSystemEntry[] = [];
  for (;;) {
    const batch = await new Promise<FileSystemEntry[]>((resolve, reject) => reader.readEntries(resolve, reject));
    if (batch.length === 0) return all;
    all.push(...batch);
  }
}

/** What was dropped: files, or one folder walked to its files (paths inside it), as fromInput gives them. */
export async function fromDrop(data: DataTransfer): Promise<{ name: string; files: PickedFile[] }> {
  const entries = Array.from(data.items, (item) => item.webkitGetAsEntry?.() ?? null).filter((e): e is FileSystemEntry => e !== null);
  if (entries.length === 0) return fromInput(data.files);
  const files: PickedFile[] = [];
  const walk = async (entry: FileSystemEntry, prefix: string, depth: number): Promise<void> => {
    if (entry.isFile) files.push({ path: `${prefix}${entry.name}`, file: await entryFile(entry as FileSystemFileEntry) });
    else if (entry.isDirectory && depth < 9)
      for (const child of await entriesOf(entry as FileSystemDirectoryEntry)) await walk(child, `${prefix}${entry.name}/`, depth + 1);
  };
  const lone = entries.length === 1 && entries[0]!.isDirectory ? (entries[0] as FileSystemDirectoryEntry) : null;
  if (lone) {
    for (const child of await entriesOf(lone)) await walk(child, '', 1);
    return { name: lone.name, files };
  }
  for (const entry of entries) await walk(entry, '', 0);
  return { name: files.length === 1 ? files[0]!.file.name : `${files.length} files`, files };
}
