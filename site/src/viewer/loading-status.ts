/**
 * What the viewer says while a study loads and once it has: the progress bar and its spoken value,
 * the status line (coarse preview, full resolution, reduced resolution, a lossy source, a link that
 * could not be read), and every failure in plain words.
 */
import type { MontageManifest } from '../../../contracts/montage';
import type { LevelProgress } from '../raycaster/dom/progressive';
import { ContextLostError } from '../raycaster/gl/program';
import { PageFetchError, PageIntegrityError } from '../raycaster/dom/loader';
import { WebGL2UnavailableError } from '../raycaster/renderer';
import { ApiFailure } from '../ui/api';

export interface LoadingStatus {
  /** A level's download progressed. */
  progress(p: LevelProgress): void;
  /** The page is set up: from now on the status line says how the full resolution is coming. */
  setUp(): void;
  /** The status line once loading is over: the renderer's notice, a lossy source, a link problem, or "Ready.". */
  settled(notice: string | null, linkProblem: string | null): string;
}

export function createLoadingStatus(status: HTMLElement, bar: HTMLProgressElement, manifest: MontageManifest): LoadingStatus {
  let setUp = false;
  const sayLoading = () => {
    if (!setUp) return;
    const coarse = document.body.dataset['volumeLevel'] === 'coarse';
    status.textContent = `${coarse ? 'Coarse preview shown; loading' : 'Loading'} the full resolution: ${Math.round(bar.value * 100)} %`;
  };
  // A lossy-compressed source is said every time the status settles, as a reduced resolution is.
  const lossy = manifest.lossyCompression
    ? `Lossy-compressed source (${manifest.lossyCompression}): fine detail may differ from the original acquisition.`
    : null;
  return {
    progress(p) {
      bar.value = p.totalBytes ? p.loadedBytes / p.totalBytes : 1;
      bar.setAttribute(
        'aria-valuetext',
        `${p.level === 'coarse' ? 'Coarse preview' : 'Full resolution'}: ${Math.round(bar.value * 100)} %`,
      );
      if (p.level === 'full') sayLoading();
    },
    setUp() {
      setUp = true;
      // Until the full resolution is in (the status settles just after, when it already is).
      sayLoading();
    },
    settled: (notice, linkProblem) => [notice, lossy, linkProblem].filter(Boolean).join(' ') || 'Ready.',
  };
}

/** A failure to open or show a study, in words for the reader. */
export function explain(err: unknown): string {
  if (err instanceof WebGL2UnavailableError)
    return 'This browser cannot show 3D here: WebGL2 is missing or turned off. Use a current Chrome, Edge, Firefox or Safari with hardware acceleration on.';
  if (err instanceof ApiFailure && err.status === 401) return 'Sign in first (on the start page).';
  if (err instanceof ApiFailure && err.status === 404) return 'No such dataset, or it has not been shared with you.';
  if (err instanceof PageIntegrityError) return `${err.message}. Reload the page; if it happens again, tell an administrator.`;
  if (err instanceof ContextLostError)
    return `The study could not be shown: ${err.message}. A smaller "Graphics memory for the study" may help.`;
  if (err instanceof PageFetchError) return `The study could not be downloaded (${err.message}). Reload the page to try again.`;
  return (err as Error).message;
}
