// npm run make-montage -- <input> --out <dir> [--labels FILE [--label-names FILE]] [--series N|UID] [--bits 8|16] [--window LO,HI] [--max-dim N] [--frame K] [--modality M] [--json]
// npm run make-montage -- --list-segments FILE [--label-names FILE] [--grid STUDY]
// npm run make-montage -- --dicomweb URL --study UID [--series N|UID] --out <dir> | --list-series
import { runCli } from '../lib/cli';
import { MAKE_MONTAGE, parseCli } from './cli-args';
import { convert, listSegments } from './convert';
import { describeSeries } from '../../converter/readers/dicom-series';
import { listSeriesIn } from '../../converter/read-input';
import { nodeSource } from './node/input';
import { describeDicomWebSeries, dicomWebSource, listDicomWebSeries } from '../../converter/dicomweb/series';
import { dicomWebAuthFromEnv } from './node/credentials';

async function main(argv: string[]): Promise<void> {
  const { input, dicomweb, out, json, listSeries, listSegments: list, labels, options } = parseCli(argv);
  if (list) {
    const { segments, notes } = await listSegments(list.labels, list.grid);
    for (const note of notes) console.error(`note: ${note}`);
    const rows = segments.map(({ value, name, colour, property, voxels, volumeMl, centroidRas }) => ({
      value,
      name,
      colour,
      ...(property ? { property } : {}),
      voxels,
      volumeMl,
      centroidRas,
    }));
    console.log(JSON.stringify({ segments: rows }));
    return;
  }
  if (listSeries && dicomweb) {
    const series = await listDicomWebSeries(dicomweb, dicomWebAuthFromEnv());
    console.log(json ? JSON.stringify(series) : describeDicomWebSeries(series));
    return;
  }
  if (listSeries) {
    const series = listSeriesIn(nodeSource(input));
    console.log(json ? JSON.stringify(series) : describeSeries(series));
    return;
  }
  const started = performance.now();
  let source: Parameters<typeof convert>[0] = input;
  const fetched: string[] = [];
  if (dicomweb) {
    // The series is chosen among the study's on the server; the instances fetched are that series alone.
    const remote = await dicomWebSource(
      { ...dicomweb, ...(options.series !== undefined ? { series: options.series } : {}) },
      dicomWebAuthFromEnv(),
    );
    source = remote.source;
    fetched.push(...remote.notes);
    delete options.series;
  }
  const converted = await convert(source, out, options, labels);
  const { manifest, segmentations, outDir } = converted;
  const notes = [...fetched, ...converted.notes];
  const bytes = manifest.pages.reduce((n, p) => n + p.bytes, 0);
  const summary = {
    out: outDir,
    dims: manifest.dims,
    spacing: manifest.spacing,
    modality: manifest.modality,
    encoding: manifest.encoding.kind,
    pages: manifest.pages.length,
    bytes,
    segments: segmentations.map((s) => s.segments.length),
    ms: Math.round(performance.now() - started),
    notes,
  };
  if (json) {
    console.log(JSON.stringify(summary));
  } else {
    for (const note of notes) console.log(`note: ${note}`);
    console.log(
      `wrote ${outDir}: ${manifest.dims.join('×')} voxels, ${manifest.spacing.map((s) => s.toFixed(3)).join('×')} mm, ${manifest.encoding.kind}, ${manifest.pages.length} page(s), ${bytes} bytes`,
    );
    for (const [k, s] of segmentations.entries())
      console.log(`wrote ${outDir}/labels/${k + 1}: ${s.segments.length} segment(s), ${s.encoding.kind}`);
  }
}

runCli(MAKE_MONTAGE, main);
