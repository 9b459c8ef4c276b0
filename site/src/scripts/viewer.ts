import type { StandardView } from '../raycaster/camera';
import { createInteractiveView } from '../raycaster/interactive-view';
import { loadMontagePages } from '../raycaster/loader';
import type { MontageManifest } from '../raycaster/montage-layout';
import { PRESETS, placeRelative, type Preset } from '../raycaster/presets';
import type { Mode } from '../raycaster/render-params';
import { api, ApiFailure, type DatasetSummary } from '../viewer/api';
import { createTfEditor } from '../viewer/tf-editor';
import type { TransferFunction } from '../raycaster/transfer-function';

const status = document.getElementById('status') as HTMLElement;
const progress = document.getElementById('progress') as HTMLProgressElement;
const canvas = document.getElementById('view') as HTMLCanvasElement;

interface DatasetAnswer {
  dataset: DatasetSummary;
  manifest: MontageManifest;
  pages: Array<{ file: string; url: string }>;
}

function presetPoints(manifest: MontageManifest, preset: Preset): TransferFunction {
  const tf = preset.relative ? placeRelative(preset.tf, manifest.histogram) : preset.tf;
  // Presets span the scanner's whole range (e.g. -3024..3071 HU); the editor shows the volume's.
  const { min, max } = manifest.histogram;
  return tf.map((p) => ({ ...p, value: Math.min(max, Math.max(min, p.value)) })).filter((p, i, all) => i === 0 || p.value > all[i - 1]!.value);
}

const input = (id: string) => document.getElementById(id) as HTMLInputElement;

/** Lighting, quality, clip, projection, reset and screenshot controls. */
function wireControls(view: ReturnType<typeof createInteractiveView>, title: string): void {
  const lighting = () => ({
    enabled: input('lighting').checked,
    ambient: Number(input('ambient').value),
    diffuse: Number(input('diffuse').value),
    specular: Number(input('specular').value),
    shininess: Number(input('shininess').value),
  });
  const current = view.renderer.params.lighting;
  input('lighting').checked = current.enabled;
  input('ambient').value = String(current.ambient);
  input('diffuse').value = String(current.diffuse);
  input('specular').value = String(current.specular);
  input('shininess').value = String(current.shininess);
  for (const id of ['lighting', 'ambient', 'diffuse', 'specular', 'shininess']) input(id).addEventListener('input', () => view.setParams({ lighting: lighting() }));
  input('samples').addEventListener('input', () => view.setParams({ stepVoxels: 1 / Number(input('samples').value) }));
  const clip = () => {
    const v = (id: string) => Number(input(id).value) / 100;
    const pair = (a: string, b: string) => [Math.min(v(a), v(b)), Math.max(v(a), v(b))] as const;
    const [x0, x1] = pair('clip-x0', 'clip-x1');
    const [y0, y1] = pair('clip-y0', 'clip-y1');
    const [z0, z1] = pair('clip-z0', 'clip-z1');
    view.setParams({ clip: { min: [x0, y0, z0], max: [x1, y1, z1], plane: null } });
  };
  for (const id of ['clip-x0', 'clip-x1', 'clip-y0', 'clip-y1', 'clip-z0', 'clip-z1']) input(id).addEventListener('input', clip);
  const projection = document.getElementById('projection') as HTMLSelectElement;
  projection.addEventListener('change', () => view.setCamera({ ...view.renderer.camera, projection: projection.value as 'perspective' | 'orthographic' }));
  document.getElementById('reset')!.addEventListener('click', () => {
    projection.value = 'perspective';
    view.view('anterior');
  });
  document.getElementById('screenshot')!.addEventListener('click', () => {
    view.redraw();
    const link = document.createElement('a');
    link.download = `${title.replace(/[^A-Za-z0-9-]+/g, '-').replace(/^-|-$/g, '') || 'tessera'}.png`;
    link.href = canvas.toDataURL('image/png');
    link.click();
  });
}

async function main(): Promise<void> {
  const id = new URLSearchParams(location.search).get('id');
  if (!id) throw new Error('No dataset was chosen. Go back to the list and pick one.');
  const answer = await api<DatasetAnswer>('GET', `/api/datasets/${encodeURIComponent(id)}`);
  const { dataset, manifest } = answer;
  document.title = `${dataset.title} · Tessera`;
  (document.getElementById('title') as HTMLElement).textContent = dataset.title;
  (document.getElementById('meta') as HTMLElement).textContent = [dataset.modality, dataset.dims?.join(' × '), dataset.spacing?.map((s) => `${s.toFixed(2)}`).join(' × ') + ' mm'].filter(Boolean).join(' · ');
  (document.getElementById('description') as HTMLElement).textContent = dataset.description || 'No description.';
  const urls = new Map(answer.pages.map((p) => [p.file, p.url]));
  status.textContent = 'Loading the study…';
  const pages = await loadMontagePages(manifest, (file) => urls.get(file)!, (p) => {
    progress.value = p.totalBytes ? p.loadedBytes / p.totalBytes : 1;
  });
  progress.hidden = true;
  const view = createInteractiveView(canvas, (stats) => {
    (document.getElementById('fps') as HTMLElement).textContent = `${stats.fps.toFixed(1)} fps now, ${stats.averageFps.toFixed(1)} fps over 5 s`;
  });
  view.setMontage(manifest, pages);
  const select = document.getElementById('preset') as HTMLSelectElement;
  const presets = PRESETS.filter((p) => (manifest.modality === 'CT' ? !p.relative : true));
  for (const preset of presets) select.append(new Option(preset.relative ? `${preset.name} (placed on this volume's range)` : preset.name, preset.name));
  const initial = presets.find((p) => (manifest.modality === 'CT' ? p.name === 'CT-Bone' : p.relative)) ?? presets[0]!;
  select.value = initial.name;
  const editor = createTfEditor({
    canvas: document.getElementById('tf-canvas') as HTMLCanvasElement,
    colour: document.getElementById('tf-colour') as HTMLInputElement,
    logScale: document.getElementById('tf-log') as HTMLInputElement,
    domain: { min: manifest.histogram.min, max: manifest.histogram.max },
    histogram: manifest.histogram,
    unit: manifest.value.unit,
    // The rendering follows every edit live (the tables rebuild in a few milliseconds).
    onChange: (tf) => view.setTransferFunction(tf),
  });
  const applyPreset = (preset: Preset) => {
    const tf = presetPoints(manifest, preset);
    editor.set(tf);
    view.setTransferFunction(tf);
    view.setParams({ lighting: preset.lighting });
    input('lighting').checked = preset.lighting.enabled;
    input('ambient').value = String(preset.lighting.ambient);
    input('diffuse').value = String(preset.lighting.diffuse);
    input('specular').value = String(preset.lighting.specular);
    input('shininess').value = String(preset.lighting.shininess);
  };
  applyPreset(initial);
  select.addEventListener('change', () => applyPreset(presets.find((p) => p.name === select.value)!));
  const mode = document.getElementById('mode') as HTMLSelectElement;
  mode.addEventListener('change', () => view.setParams({ mode: mode.value as Mode }));
  for (const button of document.querySelectorAll<HTMLButtonElement>('[data-view]')) {
    button.addEventListener('click', () => view.view(button.dataset['view'] as StandardView));
  }
  wireControls(view, dataset.title);
  view.redraw();
  status.textContent = view.renderer.notice ?? 'Ready.';
  document.body.dataset['viewerReady'] = 'true';
}

main().catch((err: unknown) => {
  progress.hidden = true;
  const message = err instanceof ApiFailure && err.status === 401 ? 'Sign in first (on the start page).' : err instanceof ApiFailure && err.status === 404 ? 'No such dataset, or it has not been shared with you.' : (err as Error).message;
  status.textContent = message;
  document.body.dataset['viewerReady'] = 'error';
});
