import { spawnSync } from 'node:child_process';
import { existsSync, readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { convert } from '../../../../scripts/make-montage/convert';
import { downsampledDims } from '../../../../converter/resample';
import { decodeMontage } from '../../converter/decode';
import { boxFilter } from '../../../../contracts/box-filter';
import { coarseManifest, montageFiles, patientBounds } from '../../../../contracts/montage';
import { codesOfPages } from '../../../../scripts/lib/montage-codes';
import { niftiBytes } from '../../converter/fixtures';
import { scratch } from '../../converter/helpers';

const file = scratch();
const ROOT = join(import.meta.dirname, '../../../..');

/** The chunk types of a PNG file, in order. */
function chunkTypes(png: Buffer): string[] {
  const types: string[] = [];
  for (let o = 8; o < png.length; ) {
    const length = png.readUInt32BE(o);
    types.push(png.toString('latin1', o + 4, o + 8));
    o += 12 + length;
  }
  return types;
}

const volume = (dims: number[], f: (x: number, y: number, z: number) => number) => {
  const data = new Int16Array(dims[0]! * dims[1]! * dims[2]!);
  for (let z = 0; z < dims[2]!; z++)
    for (let y = 0; y < dims[1]!; y++) for (let x = 0; x < dims[0]!; x++) data[x + dims[0]! * (y + dims[1]! * z)] = f(x, y, z);
  return data;
};

describe('converter output', () => {
  it('writes pages with only IHDR, IDAT and IEND chunks and no header text', async () => {
    const out = file('out');
    await convert(
      file(
        'd.nii',
        niftiBytes({
          dims: [8, 8, 8],
          datatype: 4,
          data: volume([8, 8, 8], (x, y, z) => x * y - z),
          descrip: 'Patient Jane Roe 1970-01-01',
        }),
      ),
      out,
    );
    for (const name of readdirSync(out)) {
      const bytes = readFileSync(join(out, name));
      expect(bytes.toString('latin1')).not.toMatch(/Jane|Roe|1970/);
      if (name.endsWith('.png')) expect(new Set(chunkTypes(bytes))).toEqual(new Set(['IHDR', 'IDAT', 'IEND']));
    }
    expect(readdirSync(out).sort()).toEqual(['manifest.json', 'page-000.png', 'thumbnail.png']);
  });

  it('writes an anterior MIP thumbnail that the manifest describes and checksums', async () => {
    const out = file('out');
    const { manifest } = await convert(
      file(
        't.nii',
        niftiBytes({
          dims: [12, 6, 24],
          datatype: 4,
          pixdim: [1, 1, 0.5],
          data: volume([12, 6, 24], (x, _y, z) => (x > 8 && z > 18 ? 1000 : 0)),
        }),
      ),
      out,
    );
    const bytes = readFileSync(join(out, 'thumbnail.png'));
    const sha = await import('node:crypto');
    expect(manifest.thumbnail).toEqual({
      file: 'thumbnail.png',
      width: 160,
      height: 160,
      bytes: bytes.length,
      sha256: sha.createHash('sha256').update(bytes).digest('hex'),
    });
    const { PNG } = await import('pngjs');
    const image = PNG.sync.read(bytes);
    // The bright block (patient's right, superior) is top-left; the opposite corner is dark.
    expect(image.data[0]).toBe(255);
    expect(image.data[(159 * 160 + 159) * 4]).toBe(0);
  });

  it('splits a volume over several pages within the page limit, and the round trip stays exact', async () => {
    const dims = [20, 10, 37];
    const data = volume(dims, (x, y, z) => x + 20 * y + 200 * z - 3000);
    const out = file('out');
    const { manifest } = await convert(file('p.nii', niftiBytes({ dims, datatype: 4, data })), out, { maxPageSide: 64 });
    expect(manifest.pages.length).toBeGreaterThan(1);
    for (const page of manifest.pages) expect(Math.max(page.width, page.height)).toBeLessThanOrEqual(64);
    expect(Array.from(decodeMontage(out).physical)).toEqual(Array.from(data));
    const sha = await import('node:crypto');
    for (const page of manifest.pages) {
      const bytes = readFileSync(join(out, page.file));
      expect(page.bytes).toBe(bytes.length);
      expect(page.sha256).toBe(sha.createHash('sha256').update(bytes).digest('hex'));
    }
  });

  it('writes a coarse level for a large volume: its codes box-filtered, on pages of their own, over the same box', async () => {
    const dims = [20, 10, 37];
    const data = volume(dims, (x, y, z) => x + 20 * y + 200 * z - 3000);
    const small = await convert(file('s.nii', niftiBytes({ dims, datatype: 4, data })), file('small'));
    expect(small.manifest.coarse).toBeUndefined();
    const out = file('coarse');
    const { manifest } = await convert(file('c.nii', niftiBytes({ dims, datatype: 4, data, pixdim: [0.7, 0.9, 1.5] })), out, {
      coarseAbove: 1000,
    });
    const coarse = coarseManifest(manifest)!;
    expect(coarse.dims).toEqual([10, 5, 19]);
    expect(coarse.pages.every((p) => /^coarse-\d{3}\.png$/.test(p.file))).toBe(true);
    expect(montageFiles(manifest)).toEqual(expect.arrayContaining([...manifest.pages, ...coarse.pages].map((p) => p.file)));
    const full = decodeMontage(out).codes;
    const expected = boxFilter((i) => full[i]!, manifest.dims, 2, true).codes;
    const codes = codesOfPages(
      coarse,
      coarse.pages.map((p) => readFileSync(join(out, p.file))),
    );
    expect(Array.from(codes)).toEqual(Array.from(expected));
    // The same box in patient space, so the coarse picture frames exactly as the full one.
    const [a, b] = [patientBounds(manifest), patientBounds(coarse)];
    for (const k of [0, 1, 2]) {
      expect(b.min[k]).toBeCloseTo(a.min[k]!, 9);
      expect(b.max[k]).toBeCloseTo(a.max[k]!, 9);
    }
    for (const page of coarse.pages)
      expect(page.sha256).toBe(
        (await import('node:crypto'))
          .createHash('sha256')
          .update(readFileSync(join(out, page.file)))
          .digest('hex'),
      );
  });

  it('downsamples with --max-dim, filtering instead of dropping voxels', async () => {
    expect(downsampledDims([512, 512, 300], 256)).toEqual([256, 256, 150]);
    const dims = [16, 16, 8];
    // A one-voxel checkerboard: point sampling would keep it at full contrast, a proper filter flattens it.
    const data = volume(dims, (x, y, z) => ((x + y + z) % 2 ? 1000 : 0));
    const out = file('out');
    const { manifest, notes } = await convert(file('c.nii', niftiBytes({ dims, datatype: 4, data, pixdim: [1, 1, 2] })), out, {
      maxDim: 8,
    });
    expect(manifest.dims).toEqual([8, 8, 4]);
    expect(manifest.spacing).toEqual([2, 2, 4]);
    expect(notes.join()).toMatch(/downsampled from 16×16×8 to 8×8×4/);
    const inner = decodeMontage(out).physical.filter((_, i) => i % 8 > 0 && i % 8 < 7);
    for (const v of inner) expect(Math.abs(v - 500)).toBeLessThan(200);
  });

  it('refuses to write into a folder that holds files', async () => {
    const out = file('out');
    const input = file('d.nii', niftiBytes({ dims: [2, 2, 2], datatype: 4, data: Int16Array.from([0, 1, 2, 3, 4, 5, 6, 7]) }));
    await convert(input, out);
    await expect(convert(input, out)).rejects.toThrow(/exists and is not empty/);
  });
});

describe('the command line', () => {
  // Each call starts tsx (a second or more on a busy 2-core machine), hence the tests' own timeouts.
  const cli = (...args: string[]) =>
    spawnSync(join(ROOT, 'node_modules/.bin/tsx'), [join(ROOT, 'scripts/make-montage/cli.ts'), ...args], { encoding: 'utf8' });

  it('prints a one-line JSON summary with --json', { timeout: 60_000 }, () => {
    const out = file('out');
    const result = cli(
      file('d.nii', niftiBytes({ dims: [3, 3, 3], datatype: 4, data: Int16Array.from({ length: 27 }, (_, i) => i) })),
      '--out',
      out,
      '--json',
    );
    expect(result.status).toBe(0);
    const lines = result.stdout.trim().split('\n');
    expect(lines).toHaveLength(1);
    expect(JSON.parse(lines[0]!)).toMatchObject({ dims: [3, 3, 3], encoding: 'gray8', pages: 1 });
  });

  it('exits non-zero with one line naming the problem, and leaves no output', { timeout: 60_000 }, () => {
    const out = file('out');
    const result = cli(file('bad.nii', new Uint8Array(400)), '--out', out);
    expect(result.status).toBe(1);
    expect(result.stderr.trim().split('\n')).toEqual(['make-montage: not a NIfTI file: sizeof_hdr is 0 (expected 348 or 540)']);
    expect(existsSync(out)).toBe(false);
  });

  it('checks its options', { timeout: 60_000 }, () => {
    expect(cli('x.nii', '--out', file('o'), '--bits', '12').stderr).toMatch(/--bits must be 8 or 16/);
    expect(cli('x.nii', '--out', file('o'), '--window', '5,1').stderr).toMatch(/--window must be LO,HI with LO < HI/);
    expect(cli('x.nii').stderr).toMatch(/usage: make-montage/);
    expect(cli('x.nii', '--out', file('o'), '--bits', '16', '--window', '0,100').stderr).toMatch(
      /--window makes 8-bit pages; it cannot be combined with --bits 16/,
    );
    expect(cli('x.nii', '--out', file('o'), '--colour', 'red').stderr).toMatch(
      /^make-montage: Unknown option '--colour'.*\nusage: make-montage/s,
    );
  });

  it('takes --window alone as 8-bit pages of that window', async () => {
    const out = file('windowed');
    const data = volume([6, 5, 4], (x, y, z) => -1000 + 300 * x + 10 * y + z);
    const { manifest } = await convert(file('w.nii', niftiBytes({ dims: [6, 5, 4], datatype: 4, data })), out, { window: [-500, 500] });
    expect(manifest.encoding.kind).toBe('gray8');
    expect(manifest.value.window).toMatchObject({ lo: -500, hi: 500, source: 'given' });
  });
});
