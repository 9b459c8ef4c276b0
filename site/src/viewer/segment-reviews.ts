/**
 * This study's verdicts on its segments, kept fresh: loaded at once, fetched again when the room
 * says they changed (and every so often, should the room be out of reach), and given or withdrawn
 * by the reader where their role lets them (the Worker decides; the page only offers).
 */
import type { SessionInfo } from '../../../contracts/api/session';
import type { VerdictEntry, VerdictList } from '../../../contracts/api/verdicts';
import type { Verdict } from '../../../contracts/verdicts';
import { api } from '../ui/api';

/** How often verdicts are fetched again without the room's word. */
export const VERDICTS_POLL_MS = 15_000;

export interface SegmentReviews {
  /** The reader may give verdicts (clinicians and admins; the grant is the Worker's to check). */
  readonly canReview: boolean;
  readonly verdicts: readonly VerdictEntry[];
  /** Gives (or changes) the reader's verdict, with a comment and a mark of the study showing where (or none). */
  set(segmentation: string, value: number, verdict: Verdict, comment: string, mark?: string | null): Promise<void>;
  withdraw(segmentation: string, value: number): Promise<void>;
  refresh(): Promise<void>;
}

export async function startReviews(datasetId: string, onChange: () => void): Promise<SegmentReviews> {
  const base = `/api/datasets/${encodeURIComponent(datasetId)}`;
  const me = await api<SessionInfo>('GET', '/api/session');
  let verdicts: VerdictEntry[] = [];
  const refresh = async () => {
    verdicts = (await api<VerdictList>('GET', `${base}/verdicts`)).verdicts;
    onChange();
  };
  const path = (segmentation: string, value: number) =>
    `${base}/segmentations/${encodeURIComponent(segmentation)}/segments/${encodeURIComponent(String(value))}/verdict`;
  await refresh();
  const poll = async () => {
    await refresh().catch(() => undefined);
    setTimeout(poll, VERDICTS_POLL_MS);
  };
  setTimeout(poll, VERDICTS_POLL_MS);
  return {
    canReview: me.user.role !== 'viewer',
    get verdicts() {
      return verdicts;
    },
    async set(segmentation, value, verdict, comment, mark = null) {
      await api('PUT', path(segmentation, value), { verdict, comment, mark });
      await refresh();
    },
    async withdraw(segmentation, value) {
      await api('DELETE', path(segmentation, value));
      await refresh();
    },
    refresh,
  };
}
