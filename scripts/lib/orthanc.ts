// A real Orthanc with its DICOMweb plugin (Debian's orthanc and orthanc-dicomweb), for the tests
// and the e2e server: started as a plain process on a free loopback port with a JSON configuration
// in a temporary folder, loaded through its REST API, and stopped (its folder removed) however the
// caller ends; and Debian's nginx in front of it as a hospital's reverse proxy would be, answering
// the browser's CORS preflight and checking a bearer token (Orthanc has none).
import type { ChildProcess } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { freePort } from './dev-server';
import { run } from './run';
import { spawnSupervised, stopGroup } from './supervise';

export const ORTHANC = '/usr/sbin/Orthanc';
export const DICOMWEB_PLUGIN = '/usr/share/orthanc/plugins/libOrthancDicomWeb.so';
export const ORTHANC_USER = { user: 'tessera', password: 'orthanc-test-password' };

export interface RunningOrthanc {
  /** http://127.0.0.1:PORT */
  origin: string;
  /** The DICOMweb root. */
  dicomweb: string;
  /** Loads DICOM files (POST /instances), returning their Orthanc ids. */
  load(files: Uint8Array[]): Promise<string[]>;
  stop(): Promise<void>;
}

export { freePort };

/**
 * Starts a server supervised as wrangler dev is (lib/supervise.ts): in a group of its own (nginx's
 * workers end with it), ended with its starter however that ends, SIGKILL included.
 */
function startServer(command: string, args: string[]): { child: ChildProcess; log: () => string } {
  const child = spawnSupervised(command, args, { stdio: ['ignore', 'ignore', 'pipe'] });
  let log = '';
  child.stderr!.on('data', (d: Buffer) => {
    log = (log + d.toString()).slice(-4000);
  });
  return { child, log: () => log };
}

/** Stops a server's group (SIGTERM, then SIGKILL after 5 s) and removes its folder. */
async function stopServer(child: ChildProcess, dir: string): Promise<void> {
  if (child.exitCode === null && child.signalCode === null) {
    const exited = new Promise((resolve) => child.once('exit', resolve));
    stopGroup(child);
    const timer = setTimeout(() => stopGroup(child, 'SIGKILL'), 5000);
    await exited;
    clearTimeout(timer);
  }
  rmSync(dir, { recursive: true, force: true });
}

/** Waits until `ready` answers true, or the child exits, or a minute passes. */
async function waitFor(child: ChildProcess, ready: () => Promise<boolean>, what: string, log: () => string): Promise<void> {
  const deadline = Date.now() + 60_000;
  for (;;) {
    if (child.exitCode !== null) throw new Error(`${what} exited (${child.exitCode}): ${log()}`);
    if (await ready().catch(() => false)) return;
    if (Date.now() > deadline) throw new Error(`${what} did not answer within 60 s: ${log()}`);
    await new Promise((r) => setTimeout(r, 200));
  }
}

/** Installs Debian packages when `present` is false (as root), else says how. */
async function ensurePackages(present: boolean, packages: string[]): Promise<void> {
  if (present) return;
  if (process.getuid?.() !== 0)
    throw new Error(`the DICOMweb tests need ${packages.join(' and ')}: sudo apt-get install -y ${packages.join(' ')}`);
  for (const args of [
    ['update', '-qq'],
    ['install', '-y', '-qq', '--no-install-recommends', ...packages],
  ]) {
    const result = await run('apt-get', args, { env: { DEBIAN_FRONTEND: 'noninteractive' } });
    if (result.code !== 0) throw new Error(`apt-get ${args.join(' ')} failed (exit ${result.code})`);
  }
}

export const ensureOrthanc = () => ensurePackages(existsSync(ORTHANC) && existsSync(DICOMWEB_PLUGIN), ['orthanc', 'orthanc-dicomweb']);
export const NGINX = '/usr/sbin/nginx';

/** Starts Orthanc and waits until QIDO-RS answers (a few seconds). */
export async function startOrthanc(): Promise<RunningOrthanc> {
  await ensureOrthanc();
  const dir = mkdtempSync(join(tmpdir(), 'tessera-orthanc-'));
  const port = await freePort();
  const config = {
    Name: 'TesseraTest',
    StorageDirectory: join(dir, 'storage'),
    IndexDirectory: join(dir, 'index'),
    HttpPort: port,
    DicomServerEnabled: false,
    RemoteAccessAllowed: false,
    AuthenticationEnabled: true,
    RegisteredUsers: { [ORTHANC_USER.user]: ORTHANC_USER.password },
    Plugins: [DICOMWEB_PLUGIN],
    DicomWeb: { Enable: true, Root: '/dicom-web/' },
  };
  writeFileSync(join(dir, 'orthanc.json'), JSON.stringify(config));
  const { child, log } = startServer(ORTHANC, [join(dir, 'orthanc.json')]);
  const origin = `http://127.0.0.1:${port}`;
  const auth = `Basic ${Buffer.from(`${ORTHANC_USER.user}:${ORTHANC_USER.password}`).toString('base64')}`;
  const stop = () => stopServer(child, dir);
  try {
    await waitFor(
      child,
      async () => (await fetch(`${origin}/dicom-web/studies`, { headers: { Authorization: auth } })).ok,
      `Orthanc on ${origin}`,
      log,
    );
  } catch (err) {
    await stop();
    throw err;
  }
  return {
    origin,
    dicomweb: `${origin}/dicom-web`,
    async load(files) {
      const ids: string[] = [];
      for (const bytes of files) {
        const response = await fetch(`${origin}/instances`, {
          method: 'POST',
          headers: { Authorization: auth },
          body: bytes as Uint8Array<ArrayBuffer>,
        });
        if (!response.ok) throw new Error(`Orthanc refused an instance: ${response.status} ${await response.text()}`);
        ids.push(((await response.json()) as { ID: string }).ID);
      }
      return ids;
    },
    stop,
  };
}

export interface CorsProxy {
  /** http://127.0.0.1:PORT, the origin the browser reaches the PACS at. */
  origin: string;
  stop(): Promise<void>;
}

/**
 * nginx in front of Orthanc, as a hospital's reverse proxy: it answers the CORS preflight and adds
 * the headers for `allowOrigin` alone, lets through only requests bearing `token`, and speaks to
 * Orthanc with Orthanc's own user (the browser never holds it). These are the lines the README gives.
 */
export async function startCorsProxy(o: { port: number; orthanc: RunningOrthanc; allowOrigin: string; token: string }): Promise<CorsProxy> {
  await ensurePackages(existsSync(NGINX), ['nginx-light']);
  const dir = mkdtempSync(join(tmpdir(), 'tessera-nginx-'));
  const basic = Buffer.from(`${ORTHANC_USER.user}:${ORTHANC_USER.password}`).toString('base64');
  const config = `${process.getuid?.() === 0 ? 'user root;\n' : ''}worker_processes 1;
pid ${dir}/nginx.pid;
error_log ${dir}/error.log warn;
events { worker_connections 64; }
http {
  access_log off;
  client_body_temp_path ${dir}/body;
  proxy_temp_path ${dir}/proxy;
  fastcgi_temp_path ${dir}/fastcgi;
  uwsgi_temp_path ${dir}/uwsgi;
  scgi_temp_path ${dir}/scgi;
  server {
    listen 127.0.0.1:${o.port};
    add_header Access-Control-Allow-Origin "${o.allowOrigin}" always;
    add_header Access-Control-Allow-Methods "GET, OPTIONS" always;
    add_header Access-Control-Allow-Headers "Authorization, Accept" always;
    add_header Access-Control-Expose-Headers "Content-Type, Content-Length" always;
    add_header Vary "Origin" always;
    location /dicom-web/ {
      if ($request_method = OPTIONS) { return 204; }
      if ($http_authorization != "Bearer ${o.token}") { return 401; }
      proxy_set_header Authorization "Basic ${basic}";
      proxy_buffering off;
      proxy_pass ${o.orthanc.origin};
    }
  }
}
`;
  writeFileSync(join(dir, 'nginx.conf'), config);
  const { child, log } = startServer(NGINX, ['-p', dir, '-c', join(dir, 'nginx.conf'), '-g', 'daemon off;']);
  const origin = `http://127.0.0.1:${o.port}`;
  const stop = () => stopServer(child, dir);
  try {
    await waitFor(
      child,
      async () => (await fetch(`${origin}/dicom-web/studies`, { method: 'OPTIONS' })).status === 204,
      `nginx on ${origin}`,
      log,
    );
  } catch (err) {
    await stop();
    throw err;
  }
  return { origin, stop };
}
