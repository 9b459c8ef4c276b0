/**
 * A DICOMweb client over fetch, for the CLI (Node) and the admin page (the browser) alike: QIDO-RS
 * to search studies and list a study's series and a series' instances, WADO-RS to retrieve each
 * instance (multipart/related application/dicom, read as it streams with bounded sizes). Its own
 * rather than dicomweb-client 0.11.3: that one works through XMLHttpRequest (no Node without a
 * polyfill) and buffers whole answers (no streaming, no per-instance progress, no size limit).
 *
 * Credentials (basic or bearer) go to the DICOMweb server and nowhere else. Errors are InputErrors
 * in plain words (a refused login, a missing study, a server that is not DICOMweb, a cut transfer).
 */
import { InputError } from '../errors';
import { multipartBoundary, multipartReader } from './multipart';

export type DicomWebAuth = { kind: 'none' } | { kind: 'basic'; user: string; password: string } | { kind: 'bearer'; token: string };

export interface DicomWebOptions {
  /** The server's DICOMweb root, e.g. https://pacs.example.org/dicom-web */
  base: string;
  auth?: DicomWebAuth;
  /** Per request (headers and body), default 60 s. */
  timeoutMs?: number;
  /** The largest instance taken (default 2 GiB − 1). */
  maxInstanceBytes?: number;
  /** Stops every request when it aborts (an admin's Cancel). */
  signal?: AbortSignal;
}

/** A study as QIDO-RS lists it (what the admin page shows to choose; none of it goes to Tessera's Worker). */
export interface StudyHit {
  uid: string;
  patientName: string;
  patientId: string;
  date: string;
  accession: string;
  description: string;
  modalities: string[];
}

export interface SeriesHit {
  uid: string;
  modality: string;
  description: string;
  number: number | null;
  instances: number | null;
}

export interface StudyQuery {
  patientName?: string;
  patientId?: string;
  accession?: string;
  /** YYYYMMDD each; either may be left out. */
  dateFrom?: string;
  dateTo?: string;
  modality?: string;
}

/** The attributes read from DICOM JSON, by tag. */
const T = {
  StudyDate: '00080020',
  AccessionNumber: '00080050',
  Modality: '00080060',
  ModalitiesInStudy: '00080061',
  StudyDescription: '00081030',
  SeriesDescription: '0008103E',
  SOPInstanceUID: '00080018',
  PatientName: '00100010',
  PatientID: '00100020',
  StudyInstanceUID: '0020000D',
  SeriesInstanceUID: '0020000E',
  SeriesNumber: '00200011',
  InstanceNumber: '00200013',
  NumberOfSeriesRelatedInstances: '00201209',
} as const;

type DicomJson = Record<string, { vr?: string; Value?: unknown[] }>;

const first = (item: DicomJson, tag: string): unknown => item[tag]?.Value?.[0];
function text(item: DicomJson, tag: string): string {
  const v = first(item, tag);
  if (v && typeof v === 'object' && 'Alphabetic' in v) return String((v as { Alphabetic: unknown }).Alphabetic ?? '');
  return v === undefined || v === null ? '' : String(v);
}
function integer(item: DicomJson, tag: string): number | null {
  const v = Number(first(item, tag));
  return Number.isInteger(v) ? v : null;
}

const UID = /^[0-9.]{1,64}$/;
/** A UID as a path segment (refused unless it is one: a UID is digits and dots). */
export function uidSegment(uid: string, what: string): string {
  if (!UID.test(uid)) throw new InputError(`${what} ${JSON.stringify(uid.slice(0, 70))} is not a DICOM UID`);
  return uid;
}

const RETRY_STATUS = (status: number) => status === 408 || status === 429 || status >= 500;

/** The server's root URL, checked: http(s), with no credentials inside it. */
function rootOf(base: string): URL {
  let root: URL;
  try {
    root = new URL(base.endsWith('/') ? base : `${base}/`);
  } catch {
    throw new InputError(`${base} is not a URL`);
  }
  if (root.protocol !== 'https:' && root.protocol !== 'http:') throw new InputError(`${base} is not an http(s) URL`);
  if (root.username || root.password) throw new InputError('give the DICOMweb credentials apart from the URL, not inside it');
  return root;
}

function authHeader(auth: DicomWebAuth = { kind: 'none' }): Record<string, string> {
  if (auth.kind === 'basic') return { Authorization: `Basic ${btoa(`${auth.user}:${auth.password}`)}` };
  if (auth.kind === 'bearer') return { Authorization: `Bearer ${auth.token}` };
  return {};
}

/** An InputError for a non-2xx answer, in plain words; `retry` where trying again may help. */
function statusError(status: number, what: string): InputError {
  if (status === 401) return new InputError('the DICOMweb server refused the credentials (401): check the user and password, or the token');
  if (status === 403) return new InputError('the DICOMweb server forbids this (403)');
  if (status === 404) return new InputError(`the DICOMweb server has no ${what} (404)`);
  return Object.assign(new InputError(`the DICOMweb server answered ${status} for ${what}`), { retry: RETRY_STATUS(status) });
}

type Get = (path: string, accept: string, what: string) => Promise<{ response: Response; done: () => void }>;

/** One GET under the root, with the timeout and the caller's signal; an error in plain words for anything but 2xx. */
function requester(o: DicomWebOptions, root: URL, timeoutMs: number): Get {
  return async (path, accept, what) => {
    if (o.signal?.aborted) throw new InputError('the import was cancelled');
    const timeout = new AbortController();
    const timer = setTimeout(() => timeout.abort(), timeoutMs);
    const onAbort = () => timeout.abort();
    o.signal?.addEventListener('abort', onAbort);
    const done = () => {
      clearTimeout(timer);
      o.signal?.removeEventListener('abort', onAbort);
    };
    let response: Response;
    try {
      response = await fetch(new URL(path, root), {
        headers: { Accept: accept, ...authHeader(o.auth) },
        signal: timeout.signal,
        redirect: 'follow',
        credentials: 'omit',
      });
    } catch (err) {
      done();
      if (o.signal?.aborted) throw new InputError('the import was cancelled');
      if (timeout.signal.aborted) throw new InputError(`the DICOMweb server at ${root.origin} did not answer within ${timeoutMs / 1000} s`);
      throw new InputError(
        `the DICOMweb server at ${root.origin} cannot be reached (${(err as Error).message || 'the connection failed'})`,
      );
    }
    if (response.ok) return { response, done };
    done();
    await response.body?.cancel().catch(() => undefined);
    throw statusError(response.status, what);
  };
}

/** A QIDO-RS answer: DICOM JSON (an empty body, 204, is none). */
async function qido(get: Get, root: URL, path: string, params: Record<string, string>, what: string): Promise<DicomJson[]> {
  const query = new URLSearchParams(Object.entries(params).filter(([, v]) => v !== ''));
  const { response, done } = await get(`${path}${query.size ? `?${query}` : ''}`, 'application/dicom+json, application/json', what);
  try {
    const body = response.status === 204 ? '' : await response.text();
    if (!body.trim()) return [];
    let parsed: unknown;
    try {
      parsed = JSON.parse(body);
    } catch {
      throw new InputError(`${root.href} does not answer as a DICOMweb server (its QIDO-RS answer is not DICOM JSON)`);
    }
    if (!Array.isArray(parsed) || parsed.some((p) => !p || typeof p !== 'object'))
      throw new InputError(`${root.href} does not answer as a DICOMweb server (its QIDO-RS answer is not a list of datasets)`);
    return parsed as DicomJson[];
  } finally {
    done();
  }
}

/** One instance (WADO-RS), in the transfer syntax the server stores it in; its bytes, bounded as they stream. */
async function retrieveOnce(get: Get, root: URL, maxInstanceBytes: number, path: string, signal?: AbortSignal): Promise<Uint8Array> {
  // What the server stores (the converter decodes every syntax the README lists). One media range only: Orthanc 1.10,
  // given a second (explicit VR little endian as a fallback), transcodes to it.
  const accept = 'multipart/related; type="application/dicom"; transfer-syntax=*';
  const { response, done } = await get(path, accept, 'such instance');
  try {
    const boundary = multipartBoundary(response.headers.get('Content-Type') ?? '');
    if (!boundary) throw new InputError(`${root.href} does not answer as a DICOMweb server (its WADO-RS answer is not multipart/related)`);
    const slack = 64 * 1024;
    if (Number(response.headers.get('Content-Length') ?? NaN) > maxInstanceBytes + slack)
      throw new InputError(`an instance is larger than ${maxInstanceBytes} bytes`);
    const reader = multipartReader(boundary, { maxPartBytes: maxInstanceBytes, maxTotalBytes: maxInstanceBytes + slack });
    const stream = response.body?.getReader();
    if (!stream) throw new InputError('the DICOMweb answer has no body');
    const parts = [];
    for (;;) {
      let chunk: ReadableStreamReadResult<Uint8Array>;
      try {
        chunk = await stream.read();
      } catch {
        if (signal?.aborted) throw new InputError('the import was cancelled');
        throw Object.assign(new InputError('the transfer of an instance was interrupted'), { retry: true });
      }
      if (chunk.done) break;
      parts.push(...reader.push(chunk.value));
    }
    try {
      reader.end();
    } catch (err) {
      throw Object.assign(err as InputError, { retry: true });
    }
    if (parts.length !== 1) throw new InputError(`the DICOMweb server sent ${parts.length} parts for one instance`);
    return parts[0]!.body;
  } finally {
    done();
  }
}

export function dicomWebClient(o: DicomWebOptions) {
  const root = rootOf(o.base);
  const timeoutMs = o.timeoutMs ?? 60_000;
  const maxInstanceBytes = o.maxInstanceBytes ?? 2 ** 31 - 1;
  const get = requester(o, root, timeoutMs);
  const query = (path: string, params: Record<string, string>, what: string) => qido(get, root, path, params, what);
  const retrieveOne = (study: string, series: string, instance: string) =>
    retrieveOnce(
      get,
      root,
      maxInstanceBytes,
      `studies/${uidSegment(study, 'the study')}/series/${uidSegment(series, 'the series')}/instances/${uidSegment(instance, 'the instance')}`,
      o.signal,
    );
  return {
    base: root.href,
    /** Studies matching the query (at most `limit`). */
    async searchStudies(q: StudyQuery, limit = 100): Promise<StudyHit[]> {
      const date = q.dateFrom || q.dateTo ? `${q.dateFrom ?? ''}-${q.dateTo ?? ''}` : '';
      const found = await query(
        'studies',
        {
          PatientName: q.patientName ?? '',
          PatientID: q.patientId ?? '',
          AccessionNumber: q.accession ?? '',
          StudyDate: date,
          ModalitiesInStudy: q.modality ?? '',
          includefield: [T.StudyDescription, T.ModalitiesInStudy, T.AccessionNumber, T.StudyDate, T.PatientName, T.PatientID].join(','),
          limit: String(limit),
        },
        'such study',
      );
      return found.map((s) => ({
        uid: text(s, T.StudyInstanceUID),
        patientName: text(s, T.PatientName),
        patientId: text(s, T.PatientID),
        date: text(s, T.StudyDate),
        accession: text(s, T.AccessionNumber),
        description: text(s, T.StudyDescription),
        modalities: (s[T.ModalitiesInStudy]?.Value ?? []).map(String),
      }));
    },
    /** A study's series, by series number then description. */
    async series(study: string): Promise<SeriesHit[]> {
      const found = await query(
        `studies/${uidSegment(study, 'the study')}/series`,
        { includefield: [T.SeriesDescription, T.SeriesNumber, T.NumberOfSeriesRelatedInstances, T.Modality].join(',') },
        'such study',
      );
      return found
        .map((s) => ({
          uid: text(s, T.SeriesInstanceUID),
          modality: text(s, T.Modality),
          description: text(s, T.SeriesDescription),
          number: integer(s, T.SeriesNumber),
          instances: integer(s, T.NumberOfSeriesRelatedInstances),
        }))
        .sort(
          (a, b) =>
            (a.number ?? Infinity) - (b.number ?? Infinity) || a.description.localeCompare(b.description) || a.uid.localeCompare(b.uid),
        );
    },
    /** A series' instances' UIDs, by instance number. */
    async instances(study: string, series: string): Promise<string[]> {
      const found = await query(
        `studies/${uidSegment(study, 'the study')}/series/${uidSegment(series, 'the series')}/instances`,
        { includefield: T.InstanceNumber },
        'such series',
      );
      return found
        .map((i) => ({ uid: text(i, T.SOPInstanceUID), n: integer(i, T.InstanceNumber) ?? 0 }))
        .sort((a, b) => a.n - b.n || a.uid.localeCompare(b.uid))
        .map((i) => i.uid);
    },
    /** One instance, tried again (up to `attempts` in all) after a failure that may pass. */
    async retrieve(study: string, series: string, instance: string, attempts = 3): Promise<Uint8Array> {
      for (let attempt = 1; ; attempt++) {
        try {
          return await retrieveOne(study, series, instance);
        } catch (err) {
          const retry = (err as { retry?: boolean }).retry === true;
          if (!retry || attempt >= attempts || o.signal?.aborted) throw err;
          await new Promise((resolve) => setTimeout(resolve, 250 * 2 ** (attempt - 1)));
        }
      }
    },
  };
}

export type DicomWebClient = ReturnType<typeof dicomWebClient>;

/**
 * Every instance of a series, a few at a time (`onInstance` after each), in instance order; the
 * first failure that retrying did not cure stops the others.
 */
export async function retrieveSeries(
  client: DicomWebClient,
  study: string,
  series: string,
  options: { concurrency?: number; onInstance?: (done: number, total: number, bytes: number) => void } = {},
): Promise<Array<{ uid: string; bytes: Uint8Array }>> {
  const uids = await client.instances(study, series);
  if (uids.length === 0) throw new InputError('the series holds no instance');
  const out = new Array<{ uid: string; bytes: Uint8Array }>(uids.length);
  let next = 0;
  let done = 0;
  let failed = false;
  const lane = async () => {
    while (next < uids.length && !failed) {
      const k = next++;
      try {
        out[k] = { uid: uids[k]!, bytes: await client.retrieve(study, series, uids[k]!) };
      } catch (err) {
        failed = true;
        throw err;
      }
      options.onInstance?.(++done, uids.length, out[k]!.bytes.length);
    }
  };
  await Promise.all(Array.from({ length: Math.min(options.concurrency ?? 4, uids.length) }, lane));
  return out;
}
