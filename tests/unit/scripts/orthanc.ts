// A real Orthanc with its DICOMweb plugin (Debian's orthanc and orthanc-dicomweb) for the tests:
// started as a plain process on a free loopback port with a JSON configuration in a temporary
// folder, loaded through its REST API, and stopped (and its folder removed) however the test ends.
import { spawn, type ChildProcess } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { run } from '../../../scripts/lib/run';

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

export function freePort(): Promise<number> {
  return new Promise((resolve, reject) => {
    const server = createServer();
    server.once('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const { port } = server.address() as { port: number };
      server.close(() => resolve(port));
    });
  });
}

const running = new Set<ChildProcess>();
process.once('exit', () => {
  for (const child of running) child.kill('SIGKILL');
});

/** Installs Debian's orthanc and orthanc-dicomweb when they are missing (as root), else says how. */
export async function ensureOrthanc(): Promise<void> {
  if (existsSync(ORTHANC) && existsSync(DICOMWEB_PLUGIN)) return;
  const packages = ['orthanc', 'orthanc-dicomweb'];
  if (process.getuid?.() !== 0) throw new Error(`the DICOMweb tests need Orthanc: sudo apt-get install -y ${packages.join(' ')}`);
  for (const args of [
    ['update', '-qq'],
    ['install', '-y', '-qq', '--no-install-recommends', ...packages],
  ]) {
    const result = await run('apt-get', args, { env: { DEBIAN_FRONTEND: 'noninteractive' } });
    if (result.code !== 0) throw new Error(`apt-get ${args.join(' ')} failed (exit ${result.code})`);
  }
}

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
  const child = spawn(ORTHANC, [join(dir, 'orthanc.json')], { stdio: ['ignore', 'ignore', 'pipe'] });
  running.add(child);
  let log = '';
  child.stderr!.on('data', (d: Buffer) => {
    log = (log + d.toString()).slice(-4000);
  });
  const origin = `http://127.0.0.1:${port}`;
  const auth = `Basic ${Buffer.from(`${ORTHANC_USER.user}:${ORTHANC_USER.password}`).toString('base64')}`;
  const stop = async () => {
    if (running.delete(child) && child.exitCode === null) {
      const exited = new Promise((resolve) => child.once('exit', resolve));
      child.kill('SIGTERM');
      const timer = setTimeout(() => child.kill('SIGKILL'), 5000);
      await exited;
      clearTimeout(timer);
    }
    rmSync(dir, { recursive: true, force: true });
  };
  try {
    const deadline = Date.now() + 60_000;
    for (;;) {
      if (child.exitCode !== null) throw new Error(`Orthanc exited (${child.exitCode}): ${log}`);
      const ok = await fetch(`${origin}/dicom-web/studies`, { headers: { Authorization: auth } })
        .then((r) => r.ok)
        .catch(() => false);
      if (ok) break;
      if (Date.now() > deadline) throw new Error(`Orthanc did not answer on ${origin} within 60 s: ${log}`);
      await new Promise((r) => setTimeout(r, 200));
    }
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
