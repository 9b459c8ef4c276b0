// npm run make-montage -- <input> --out <dir> [--series N|UID] [--bits 8|16] [--window LO,HI] [--max-dim N] [--frame K] [--modality M] [--json]
import { runCli } from '../lib/cli';
import { MAKE_MONTAGE, parseCli } from './cli-args';
import { convert } from './convert';
import { describeSeries } from '../../converter/readers/dicom-series';
import { listSeriesIn } from '../../converter/read-input';
import { nodeSource } from './node/input';

async function main(argv: string[]): Promise<void> {
  const { input, out, json, listSeries, options } = parseCli(argv);
  if (listSeries) {
    const series = listSeriesIn(nodeSource(input));
    console.log(json ? JSON.stringify(series) : describeSeries(series));
    return;
  }
  const started = performance.now();
  const { manifest, notes, outDir } = await convert(input, out, options);
  const bytes = manifest.pages.reduce((n, p) => n + p.bytes, 0);
  const summary = {
    out: outDir,
    dims: manifest.dims,
    spacing: manifest.spacing,
    modality: manifest.modality,
    encoding: manifest.encoding.kind,
    pages: manifest.pages.length,
    bytes,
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
  }
}

runCli(MAKE_MONTAGE, main);
