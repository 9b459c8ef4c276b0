// Worker test helpers: real users, sessions, datasets and grants in the test's own D1 and R2.
import { env, exports } from 'cloudflare:workers';
import { hashPassword } from '../../worker/src/auth/password';
import type { Role } from '../../contracts/api/users';
import type { MontageManifest } from '../../contracts/montage';
import type { SegmentationManifest } from '../../contracts/segmentation';
import { createSession } from '../../worker/src/auth/sessions';
import { sealSecret } from '../../worker/src/auth/totp';
import { newInvite } from '../../worker/src/auth/invites';
import type { InvitePurpose } from '../../contracts/api/admin';

export const ORIGIN = 'http://tessera.test';
export const PASSWORD = 'correct horse battery staple';

let hashed: Promise<string> | undefined;
/** One real PBKDF2 hash of PASSWORD, reused by every test user (hashing is deliberately slow). */
export const passwordHash = () => (hashed ??= hashPassword(PASSWORD, env.PASSWORD_PEPPER));

export interface TestUser {
  id: string;
  username: string;
  role: Role;
}

/** A valid view (as a feedback entry stores it): the one the scripts make feedback with. */
export { SAMPLE_VIEW as TEST_VIEW } from '../../scripts/lib/sample-view';

let counter = 0;
/** Inserts a user with PASSWORD; options make it disabled, TOTP-enrolled or on a one-time password. */
export async function addUser(
  role: Role,
  options: { disabled?: boolean; totpSecret?: string; mustChange?: boolean; username?: string } = {},
): Promise<TestUser> {
  const id = crypto.randomUUID();
  const username = options.username ?? `${role}-${++counter}-${id.slice(0, 6)}`;
  const now = Date.now();
  await env.DB.prepare(
    'INSERT INTO users (id, username, display_name, email, phone, role, password_hash, must_change_password, disabled, totp_secret, totp_enabled, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)',
  )
    .bind(
      id,
      username,
      `Dr ${username}`,
      `${username}@example.org`,
      '+41 21 555 01 02',
      role,
      await passwordHash(),
      options.mustChange ? 1 : 0,
      options.disabled ? 1 : 0,
      options.totpSecret ? await sealSecret(options.totpSecret, env.TOTP_KEY) : null,
      options.totpSecret ? 1 : 0,
      now,
      now,
    )
    .run();
  return { id, username, role };
}

/** A live session cookie for a user, made directly (no sign-in round trip). */
export async function sessionCookie(user: TestUser, mfa = user.role === 'admin'): Promise<string> {
  return `__Host-tessera=${await createSession(env.DB, user.id, mfa, 'vitest')}`;
}

/** A complete manifest (it parses with the contract's schema) of a 4×4×2 CT on one page of `bytes` bytes (and a 2×2×1 coarse level on one of `coarseBytes`). */
export function testManifest(bytes: number, coarseBytes?: number): MontageManifest {
  return {
    ...(coarseBytes
      ? {
          coarse: {
            dims: [2, 2, 1],
            pages: [
              {
                file: 'coarse-000.png',
                sha256: '1'.repeat(64),
                bytes: coarseBytes,
                firstSlice: 0,
                sliceCount: 1,
                columns: 1,
                rows: 1,
                width: 2,
                height: 2,
              },
            ],
          },
        }
      : {}),
    format: 'tessera-montage',
    version: 1,
    dims: [4, 4, 2],
    spacing: [1, 1, 1],
    orientation: {
      frame: 'RAS',
      axes: [
        [1, 0, 0],
        [0, 1, 0],
        [0, 0, 1],
      ],
      origin: [0, 0, 0],
    },
    modality: 'CT',
    encoding: { kind: 'gray16', channels: 'rg-high-low' },
    value: { slope: 1, intercept: -1024, unit: 'HU' },
    histogram: { min: -1024, max: 3071, counts: [32] },
    pages: [
      { file: 'page-000.png', sha256: '0'.repeat(64), bytes, firstSlice: 0, sliceCount: 2, columns: 2, rows: 1, width: 8, height: 4 },
    ],
  };
}

/** A dataset row with a real manifest and its objects in R2 (with a coarse level when asked). */
export async function addDataset(
  title = 'Test volume',
  options: { coarse?: boolean } = {},
): Promise<{ id: string; prefix: string; page: Uint8Array; coarse?: Uint8Array }> {
  const id = crypto.randomUUID();
  const prefix = `datasets/${crypto.randomUUID().replaceAll('-', '')}`;
  const page = crypto.getRandomValues(new Uint8Array(5000));
  const coarse = options.coarse ? crypto.getRandomValues(new Uint8Array(300)) : undefined;
  const manifest = testManifest(page.length, coarse?.length);
  await env.MONTAGES.put(`${prefix}/page-000.png`, page);
  if (coarse) await env.MONTAGES.put(`${prefix}/coarse-000.png`, coarse);
  await env.MONTAGES.put(`${prefix}/manifest.json`, JSON.stringify(manifest));
  const now = Date.now();
  await env.DB.prepare(
    'INSERT INTO datasets (id, title, description, modality, object_prefix, manifest, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?)',
  )
    .bind(id, title, 'A test study.', 'CT', prefix, JSON.stringify(manifest), now, now)
    .run();
  return { id, prefix, page, ...(coarse ? { coarse } : {}) };
}

export async function grant(user: TestUser, datasetId: string): Promise<void> {
  await env.DB.prepare('INSERT INTO dataset_grants (dataset_id, user_id, granted_at) VALUES (?, ?, ?)')
    .bind(datasetId, user.id, Date.now())
    .run();
}

/** A request to the Worker as the site's own page would send it (same Origin, JSON body). */
export function call(
  method: string,
  path: string,
  options: { cookie?: string; body?: unknown; headers?: Record<string, string> } = {},
): Promise<Response> {
  const headers: Record<string, string> = { Origin: ORIGIN, 'Sec-Fetch-Site': 'same-origin', ...options.headers };
  if (options.cookie) headers['Cookie'] = options.cookie;
  let body: string | undefined;
  if (options.body !== undefined) {
    body = typeof options.body === 'string' ? options.body : JSON.stringify(options.body);
    headers['Content-Type'] ??= 'application/json';
  }
  return exports.default.fetch(new Request(`${ORIGIN}${path}`, { method, headers, ...(body !== undefined ? { body } : {}) }));
}

/** Signs in through the API; returns the response and the session cookie it set. */
export async function signIn(username: string, password = PASSWORD, totp?: string): Promise<{ response: Response; cookie: string | null }> {
  const response = await call('POST', '/api/session', { body: { username, password, ...(totp ? { totp } : {}) } });
  const session = response.headers.getSetCookie().find((c) => c.startsWith('__Host-tessera='));
  return { response, cookie: session?.split(';')[0] ?? null };
}

/** A live one-time invitation for a user, made as the admin route makes it; returns its code. */
export async function addInvite(user: TestUser, purpose: InvitePurpose, now = Date.now()): Promise<string> {
  const { invite, statements } = await newInvite(env.DB, user.id, purpose, 'vitest', now);
  await env.DB.batch(statements);
  return invite.code;
}

/**
 * A request whose body (JSON, or the bytes given) arrives only when `release` is called (a slow client): the Worker has
 * read the session and the user row by then, and waits on the body, as a request in flight does.
 */
export function heldCall(
  method: string,
  path: string,
  options: { cookie: string; body: unknown; headers?: Record<string, string> },
): { response: Promise<Response>; release: () => void } {
  let release!: () => void;
  const bytes = options.body instanceof Uint8Array ? options.body : new TextEncoder().encode(JSON.stringify(options.body));
  const body = new ReadableStream<Uint8Array>({
    start(controller) {
      release = () => {
        controller.enqueue(bytes);
        controller.close();
      };
    },
  });
  // With its length said up front, as a browser sends it: the Worker checks the size and reads the body only when the route asks.
  const headers = {
    Origin: ORIGIN,
    'Sec-Fetch-Site': 'same-origin',
    Cookie: options.cookie,
    'Content-Type': 'application/json',
    'Content-Length': String(bytes.length),
    ...options.headers,
  };
  const response = exports.default.fetch(new Request(`${ORIGIN}${path}`, { method, headers, body, duplex: 'half' } as RequestInit));
  return { response, release: () => release() };
}

/** A segmentation manifest (it parses with the contract's schema) on the test dataset's 4×4×2 grid, one label page of `bytes` bytes. */
export function testSegmentationManifest(bytes: number): SegmentationManifest {
  return {
    format: 'tessera-labels',
    version: 1,
    dims: [4, 4, 2],
    encoding: { kind: 'label8' },
    unit: 'HU',
    source: 'labelmap',
    segments: [
      {
        value: 1,
        name: 'Liver',
        colour: [200, 120, 80],
        voxels: 6,
        volumeMl: 0.006,
        centroidRas: [1, 1.5, 0.5],
        box: { min: [-0.5, -0.5, -0.5], max: [2.5, 3.5, 1.5] },
        mean: 54.5,
        sd: 12.25,
      },
    ],
    pages: [
      { file: 'page-000.png', sha256: '2'.repeat(64), bytes, firstSlice: 0, sliceCount: 2, columns: 2, rows: 1, width: 8, height: 4 },
    ],
    notes: [],
  };
}

/** A segmentation row of a dataset with its objects in R2 (under `<prefix>/labels/<id>/`). */
export async function addSegmentation(
  dataset: { id: string; prefix: string },
  title = 'AI model v1',
): Promise<{ id: string; page: Uint8Array; manifest: SegmentationManifest }> {
  const id = [...crypto.getRandomValues(new Uint8Array(12))].map((b) => b.toString(16).padStart(2, '0')).join('');
  const page = crypto.getRandomValues(new Uint8Array(700));
  const manifest = testSegmentationManifest(page.length);
  await env.MONTAGES.put(`${dataset.prefix}/labels/${id}/page-000.png`, page);
  await env.MONTAGES.put(`${dataset.prefix}/labels/${id}/manifest.json`, JSON.stringify(manifest));
  await env.DB.prepare('INSERT INTO segmentations (id, dataset_id, title, manifest, created_at) VALUES (?, ?, ?, ?, ?)')
    .bind(id, dataset.id, title, JSON.stringify(manifest), Date.now())
    .run();
  return { id, page, manifest };
}
