import type { ErrorEnvelope } from '../../../contracts/api/errors';
import { activityHeaders } from './activity';

/**
 * The API as the pages use it: same origin, JSON, the error envelope turned into an Error. The
 * answers' types come from the shared schemas in contracts/api, which the Worker builds them with.
 */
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
    headers: {
      ...activityHeaders(),
      ...headers,
      Accept: 'application/json',
      ...(body === undefined ? {} : { 'Content-Type': 'application/json' }),
    },
    ...(body === undefined ? {} : { body: JSON.stringify(body) }),
    credentials: 'same-origin',
  });
  const data = (await response.json().catch(() => ({}))) as Partial<ErrorEnvelope>;
  if (!response.ok)
    throw new ApiFailure(
      response.status,
      data.error?.code ?? 'error',
      data.error?.message ?? `The server answered ${response.status}.`,
      data.error?.fields,
    );
  return data as T;
}
