/**
 * A study's series on a DICOMweb server as the converter's input: listed (no patient identifier),
 * chosen (the one named, else the only volume series with a note, else a refusal that lists
 * them, as for a disc), its instances retrieved into memory and read as a folder of DICOM files.
 */
import { InputError } from '../errors';
import { listSource, memoryFile, type InputSource } from '../source';
import { dicomWebClient, retrieveSeries, type DicomWebAuth, type SeriesHit } from './client';

/** Modalities of series that hold no image volume (reports, presentation states, segmentations, key objects). */
const NOT_IMAGES = new Set(['SR', 'PR', 'KO', 'SEG', 'RTSTRUCT', 'RTPLAN', 'DOC', 'REG']);

/** A series of the list is a volume when it is an image series of at least three instances. */
const isVolume = (s: SeriesHit) => !NOT_IMAGES.has(s.modality) && (s.instances ?? 0) >= 3;

/** One line per series, as --list-series prints it for a disc. */
export function describeDicomWebSeries(list: SeriesHit[]): string {
  return list
    .map(
      (s, i) =>
        `  ${i + 1}. ${s.uid}  ${s.modality || '??'}  ${s.description ? `"${s.description}"` : '(no description)'}  ${s.instances ?? '?'} instance${s.instances === 1 ? '' : 's'}${isVolume(s) ? '' : ' (not a volume)'}`,
    )
    .join('\n');
}

export interface DicomWebInput {
  url: string;
  study: string;
  /** A series UID, or its number in --list-series. */
  series?: string;
}

export async function listDicomWebSeries(input: DicomWebInput, auth: DicomWebAuth): Promise<SeriesHit[]> {
  return dicomWebClient({ base: input.url, auth }).series(input.study);
}

/** The chosen series' instances as an input the converter reads, with what the user should know. */
export async function dicomWebSource(
  input: DicomWebInput,
  auth: DicomWebAuth,
  onInstance?: (done: number, total: number) => void,
): Promise<{ source: InputSource; notes: string[] }> {
  const client = dicomWebClient({ base: input.url, auth });
  const list = await client.series(input.study);
  if (list.length === 0) throw new InputError('the study holds no series');
  const notes: string[] = [];
  let chosen: SeriesHit | undefined;
  if (input.series !== undefined) {
    chosen = list.find((s, i) => s.uid === input.series || String(i + 1) === input.series);
    if (!chosen) throw new InputError(`the study has no series ${input.series}; it holds:\n${describeDicomWebSeries(list)}`);
  } else {
    const volumes = list.filter(isVolume);
    if (list.length === 1) chosen = list[0];
    else if (volumes.length === 1) {
      chosen = volumes[0];
      notes.push(`series ${list.indexOf(chosen!) + 1} of ${list.length} read (${chosen!.uid}), the only volume; the others were left out`);
    } else
      throw new InputError(
        `the study holds ${list.length} series; choose one with --series N (or its UID):\n${describeDicomWebSeries(list)}`,
      );
  }
  const instances = await retrieveSeries(client, input.study, chosen!.uid, { ...(onInstance ? { onInstance } : {}) });
  const files = instances.map((x, k) => memoryFile(`instance-${String(k + 1).padStart(5, '0')}.dcm`, x.bytes));
  return { source: listSource(`series ${chosen!.uid}`, files), notes };
}
