/** The converter's command line, parsed and checked in one step. */
import { defineCli, integerOption, parseCommandLine, UsageError } from '../lib/cli';
import type { ConvertOptions, LabelFiles } from './convert';

export const MAKE_MONTAGE = defineCli({
  name: 'make-montage',
  usage: `usage: make-montage <input> --out <dir> [--series N|UID] [--bits 8|16] [--window LO,HI] [--max-dim N] [--frame K] [--modality CT|MR|...] [--json]
       make-montage <study> --labels FILE [--label-names FILE] --out <dir> [options as above]
       make-montage <folder> --list-series [--json]
       make-montage --dicomweb URL --study UID [--series N|UID] --out <dir> [options as above]
       make-montage --dicomweb URL --study UID --list-series [--json]
       make-montage --list-segments FILE [--label-names FILE] [--grid STUDY]
  <input>        a .nii/.nii.gz (or a .hdr beside its .img), a folder of DICOM files (a disc export, any syntax listed in the README), a multi-frame DICOM file, a .mha/.mhd or an .nrrd
  --out DIR      the folder to write (must not exist yet)
  --dicomweb URL a PACS's DICOMweb root (QIDO-RS and WADO-RS), with --study: the study's series is retrieved and converted
                 (credentials from DICOMWEB_TOKEN, or DICOMWEB_USER and DICOMWEB_PASSWORD; never from an argument)
  --study UID    the study on the DICOMweb server
  --series N|UID the series of a folder holding several (needed unless only one is a volume)
  --list-series  print each series of the folder (UID, modality, description, size, slices) and stop
  --bits 8|16    page depth; 16 keeps every stored integer, 8 stores a window (default: 8 when the values fit a byte)
  --window LO,HI the physical window of 8-bit pages (implies --bits 8)
  --max-dim N    downsample so that no side exceeds N voxels
  --frame K      the volume of a 4D input (0-based): a 4D NIfTI, NRRD or MetaImage, a DICOM series of echoes or time points, a multi-frame file whose positions repeat
  --modality M   a DICOM modality code when the input does not say (CT, MR, ...)
  --labels FILE  a label map (NIfTI, MetaImage or NRRD of integer labels), a 3D Slicer .seg.nrrd, a DICOM SEG, an RT structure set or a folder of masks (one file a segment), to convert onto the study's grid as a segmentation
  --label-names FILE  names and colours of its labels: ITK-SNAP label descriptions, a 3D Slicer colour table, or JSON {"1": "liver"}
  --list-segments FILE  print the label map's segments as one JSON object ({"segments": [...]}) and stop
  --grid STUDY   with --list-segments: place the labels on this study's grid first (volumes and centroids there)
  --json         one line of JSON on stdout instead of the summary`,
  internalError: 'internal error while converting; nothing was written (set DEBUG=1 for details)',
  options: {
    out: { type: 'string' },
    bits: { type: 'string' },
    window: { type: 'string' },
    'max-dim': { type: 'string' },
    frame: { type: 'string' },
    modality: { type: 'string' },
    series: { type: 'string' },
    'list-series': { type: 'boolean', default: false },
    labels: { type: 'string' },
    'label-names': { type: 'string' },
    'list-segments': { type: 'string' },
    grid: { type: 'string' },
    dicomweb: { type: 'string' },
    study: { type: 'string' },
    json: { type: 'boolean', default: false },
  },
});

export interface ParsedCli {
  input: string;
  /** --dicomweb and --study: the input is that study's series on a DICOMweb server. */
  dicomweb?: { url: string; study: string };
  out: string;
  json: boolean;
  listSeries: boolean;
  /** --list-segments: the label map to list (and --grid, the study to place it on). */
  listSegments?: { labels: LabelFiles; grid?: string };
  labels: LabelFiles[];
  options: ConvertOptions;
}

/** Parses the command line into the input, the output folder and the conversion options. */
export function parseCli(argv: string[]): ParsedCli {
  const { values, positionals } = parseCommandLine(MAKE_MONTAGE, argv);
  const json = values.json ?? false;
  const names = values['label-names'];
  if (values['list-segments'] !== undefined) {
    if (positionals.length !== 0 || values.out || values.labels)
      throw new UsageError('--list-segments takes its label map, no input, --labels or --out');
    const labels = { labels: values['list-segments'], ...(names !== undefined ? { names } : {}) };
    return {
      input: '',
      out: '',
      json,
      listSeries: false,
      listSegments: { labels, ...(values.grid !== undefined ? { grid: values.grid } : {}) },
      labels: [],
      options: {},
    };
  }
  if (values.grid !== undefined) throw new UsageError('--grid goes with --list-segments');
  const dicomweb = dicomWebInput(values.dicomweb, values.study, positionals);
  const inputs = dicomweb ? 0 : 1;
  const input = dicomweb ? '' : (positionals[0] ?? '');
  if (values['list-series']) {
    if (positionals.length !== inputs || values.out)
      throw new UsageError('--list-series takes one folder (or --dicomweb and --study) and no --out');
    return { input, ...(dicomweb ? { dicomweb } : {}), out: '', json, listSeries: true, labels: [], options: {} };
  }
  if (positionals.length !== inputs || !values.out) throw new UsageError('name one input (or --dicomweb and --study) and --out');
  if (names !== undefined && values.labels === undefined) throw new UsageError('--label-names goes with --labels');
  const labels = values.labels !== undefined ? [{ labels: values.labels, ...(names !== undefined ? { names } : {}) }] : [];
  const options: ConvertOptions = {};
  if (values.bits !== undefined) {
    if (values.bits !== '8' && values.bits !== '16') throw new UsageError('--bits must be 8 or 16');
    options.bits = values.bits === '8' ? 8 : 16;
  }
  if (values.window !== undefined) {
    const parts = values.window.split(',').map(Number);
    if (parts.length !== 2 || !parts.every(Number.isFinite) || !(parts[1]! > parts[0]!))
      throw new UsageError('--window must be LO,HI with LO < HI');
    if (options.bits === 16)
      throw new UsageError('--window makes 8-bit pages; it cannot be combined with --bits 16 (16-bit pages keep every value)');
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
  if (values.series !== undefined) {
    if (!/^([1-9][0-9]{0,4}|[0-9]+(\.[0-9]+)+)$/.test(values.series))
      throw new UsageError('--series must be a number from --list-series or a series UID');
    options.series = values.series;
  }
  return { input, ...(dicomweb ? { dicomweb } : {}), out: values.out, json, listSeries: false, labels, options };
}

/** --dicomweb with --study (and no input path), checked; undefined without them. */
function dicomWebInput(url: string | undefined, study: string | undefined, positionals: string[]): ParsedCli['dicomweb'] {
  if (url === undefined && study === undefined) return undefined;
  if (url === undefined || study === undefined) throw new UsageError('--dicomweb and --study go together');
  if (positionals.length) throw new UsageError('--dicomweb takes no input path');
  if (!/^https?:\/\/[^\s]+$/.test(url)) throw new UsageError('--dicomweb must be an http(s) URL');
  if (!/^[0-9]+(\.[0-9]+)+$/.test(study) || study.length > 64) throw new UsageError('--study must be a study instance UID');
  return { url, study };
}
