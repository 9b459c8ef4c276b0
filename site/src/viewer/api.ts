/** The API as the pages use it: same origin, JSON, the error envelope turned into an Error. */
export class ApiFailure extends Error {
  constructor(
    readonly status: number,
    readonly code: string,
    message: string,
    readonly fields: Record<string, string> = {},
  ) {
    super(message);
    this.name = 'ApiFailure';
  }
}

export async function api<T>(method: string, path: string, body?: unknown, headers: Record<string, string> = {}): Promise<T> {
  const response = await fetch(path, {
    method,
    headers: { ...headers, Accept: 'application/json', ...(body === undefined ? {} : { 'Content-Type': 'application/json' }) },
    ...(body === undefined ? {} : { body: JSON.stringify(body) }),
    credentials: 'same-origin',
  });
  const data = (await response.json().catch(() => ({}))) as { error?: { code: string; message: string; fields?: Record<string, string> } };
  if (!response.ok) throw new ApiFailure(response.status, data.error?.code ?? 'error', data.error?.message ?? `The server answered ${response.status}.`, data.error?.fields);
  return data as T;
}

export interface DatasetSummary {
  id: string;
  title: string;
  description: string;
  modality: string;
  dims: [number, number, number] | null;
  spacing: [number, number, number] | null;
  /** In the list only: a signed URL of the anterior MIP thumbnail, when the montage has one. */
  thumbnail?: { url: string; width: number; height: number } | null;
}
