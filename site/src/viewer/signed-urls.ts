import type { DatasetDetail } from '../../../contracts/api/datasets';
import { api } from '../ui/api';

type SignedFiles = DatasetDetail['pages'];

/**
 * Signed URLs of some of a dataset's files (`filesOf` picks them from the dataset's answer), asked
 * for again (once per load) when one has expired.
 */
export function signedUrls(
  id: string,
  first: DatasetDetail,
  filesOf: (a: DatasetDetail) => SignedFiles,
): (file: string, attempt: number) => Promise<string> {
  let fresh: Promise<Map<string, string>> | undefined;
  const initial = new Map(filesOf(first).map((p) => [p.file, p.url]));
  return async (file, attempt) => {
    if (attempt === 0) return initial.get(file)!;
    fresh ??= api<DatasetDetail>('GET', `/api/datasets/${encodeURIComponent(id)}`).then(
      (a) => new Map(filesOf(a).map((p) => [p.file, p.url])),
    );
    return (await fresh).get(file) ?? initial.get(file)!;
  };
}
