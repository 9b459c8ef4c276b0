// vtk.js (the volume mapper that VolView and Cornerstone3D build on) as the render benchmark's
// second peer: the same codes, transfer function, side, sample distance and coverage as Tessera.
import '@kitware/vtk.js/Rendering/Profiles/Volume';
import vtkGenericRenderWindow from '@kitware/vtk.js/Rendering/Misc/GenericRenderWindow';
import type vtkOpenGLRenderWindow from '@kitware/vtk.js/Rendering/OpenGL/RenderWindow';
import vtkImageData from '@kitware/vtk.js/Common/DataModel/ImageData';
import vtkDataArray from '@kitware/vtk.js/Common/Core/DataArray';
import vtkVolume from '@kitware/vtk.js/Rendering/Core/Volume';
import vtkVolumeMapper from '@kitware/vtk.js/Rendering/Core/VolumeMapper';
import vtkColorTransferFunction from '@kitware/vtk.js/Rendering/Core/ColorTransferFunction';
import vtkPiecewiseFunction from '@kitware/vtk.js/Common/DataModel/PiecewiseFunction';
import type { MontageManifest } from '../../../contracts/montage';
import type { StandardView } from '../raycaster/camera';
import { DEFAULT_PARAMS } from '../raycaster/render-params';
import type { TransferFunction } from '../raycaster/transfer-function';
import { checkDrawn, matchCoverage, peerStepMm, type BenchOptions, type Subject } from './bench-common';

/** Where the camera stands for each standard view (from the focal point), and which way is up: RAS world. */
const VTK_VIEWS: Record<StandardView, { from: [number, number, number]; up: [number, number, number] }> = {
  anterior: { from: [0, 1, 0], up: [0, 0, 1] },
  posterior: { from: [0, -1, 0], up: [0, 0, 1] },
  left: { from: [-1, 0, 0], up: [0, 0, 1] },
  right: { from: [1, 0, 0], up: [0, 0, 1] },
  superior: { from: [0, 0, 1], up: [0, 1, 0] },
  inferior: { from: [0, 0, -1], up: [0, 1, 0] },
};

/** The voxels of a NIfTI-1 file the benchmark wrote (x fastest), without a reader: its header says where they start and what they are. */
async function niftiVoxels(url: string): Promise<Uint8Array | Uint16Array> {
  const buffer = await (await fetch(url)).arrayBuffer();
  const header = new DataView(buffer);
  const offset = header.getFloat32(108, true);
  return header.getInt16(70, true) === 512 ? new Uint16Array(buffer, offset) : new Uint8Array(buffer, offset);
}

/** vtk.js on the NIfTI at `url`, zoomed to cover `target` of the canvas. */
export async function openVtk(
  url: string,
  o: BenchOptions,
  manifest: MontageManifest,
  target: number,
  tf: TransferFunction,
): Promise<Subject> {
  const host = document.getElementById('bench-vtk') as HTMLElement;
  host.style.width = `${o.width}px`;
  host.style.height = `${o.height}px`;
  // The render window (and its graphics context) first, as Tessera's and NiiVue's.
  const making = performance.now();
  const window = vtkGenericRenderWindow.newInstance({ background: [0, 0, 0], listenWindowResize: false });
  window.setContainer(host);
  // The WebGL2 back end (the Volume profile registers it; WebGPU is not asked for).
  const openGl = window.getApiSpecificRenderWindow() as vtkOpenGLRenderWindow;
  openGl.setSize(o.width, o.height);
  openGl.initialize();
  const started = performance.now();
  const contextMs = started - making;
  const voxels = await niftiVoxels(url);
  const image = vtkImageData.newInstance();
  image.setDimensions(manifest.dims);
  image.setSpacing(manifest.spacing);
  image.setOrigin([0, 0, 0]);
  image.getPointData().setScalars(vtkDataArray.newInstance({ numberOfComponents: 1, values: voxels }));
  // The transfer function's own points, in codes (the NIfTI holds the montage's codes).
  const code = (v: number) => (v - manifest.value.intercept) / manifest.value.slope;
  const colour = vtkColorTransferFunction.newInstance();
  const opacity = vtkPiecewiseFunction.newInstance();
  for (const p of tf) {
    colour.addRGBPoint(code(p.value), p.r, p.g, p.b);
    opacity.addPoint(code(p.value), p.a);
  }
  const mapper = vtkVolumeMapper.newInstance();
  mapper.setInputData(image);
  // One sample per voxel crossed, never adjusted: as Tessera and NiiVue here.
  const step = peerStepMm(manifest);
  mapper.setSampleDistance(step);
  mapper.setAutoAdjustSampleDistances(false);
  mapper.setMaximumSamplesPerRay(8192);
  const volume = vtkVolume.newInstance();
  volume.setMapper(mapper);
  const property = volume.getProperty();
  property.setRGBTransferFunction(0, colour);
  property.setScalarOpacity(0, opacity);
  // The TF's opacities are per voxel step, as in Tessera's tables.
  property.setScalarOpacityUnitDistance(0, step);
  property.setInterpolationTypeToLinear();
  const light = DEFAULT_PARAMS.lighting;
  property.setShade(o.lighting);
  property.setAmbient(light.ambient);
  property.setDiffuse(light.diffuse);
  property.setSpecular(light.specular);
  property.setSpecularPower(light.shininess);
  const renderer = window.getRenderer();
  renderer.addVolume(volume);
  const camera = renderer.getActiveCamera();
  const side = VTK_VIEWS[o.view];
  const centre = manifest.dims.map((n, a) => ((n - 1) * manifest.spacing[a]!) / 2) as [number, number, number];
  camera.setFocalPoint(...centre);
  camera.setPosition(...(centre.map((c, a) => c + side.from[a]! * 1000) as [number, number, number]));
  camera.setViewUp(...side.up);
  camera.setParallelProjection(o.projection === 'orthographic');
  renderer.resetCamera();
  const renderWindow = window.getRenderWindow();
  const draw = () => renderWindow.render();
  draw();
  // The canvas's existing context (getContext hands back the one vtk.js made).
  const gl = openGl.getCanvas()!.getContext('webgl2') as WebGL2RenderingContext;
  const pixel = new Uint8Array(4);
  gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
  const firstFrameMs = performance.now() - started;
  checkDrawn('vtk.js', gl);
  matchCoverage(gl, target, (f) => {
    camera.zoom(f);
    draw();
  });
  return { gl, draw, firstFrameMs, contextMs };
}
