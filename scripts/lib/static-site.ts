import { createReadStream, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { extname, join, normalize } from 'node:path';
import { freePort } from './dev-server';

const TYPES: Record<string, string> = {
  '.html': 'text/html',
  '.js': 'text/javascript',
  '.css': 'text/css',
  '.png': 'image/png',
  '.json': 'application/json',
  '.wasm': 'application/wasm',
  '.nii': 'application/octet-stream',
};

/**
 * Serves a built site (site/dist) on a free local port for the benchmarks, with `extra` answering
 * the paths it knows (a file to send, or its bytes held in memory) before the site's own files.
 * Bytes held in memory go out as they are: a file streamed from disk costs this process a buffer a
 * megabyte, and the collections they bring, on the cores the browser it serves is measured on.
 */
export function serveStatic(
  siteDir: string,
  extra: (pathname: string) => string | Uint8Array | null = () => null,
): Promise<{ port: number; close: () => void }> {
  const server = createServer((req, res) => {
    const url = new URL(req.url ?? '/', 'http://x');
    const given = extra(url.pathname);
    if (given instanceof Uint8Array) {
      res.writeHead(200, {
        'Content-Type': TYPES[extname(url.pathname)] ?? 'application/octet-stream',
        'Content-Length': given.byteLength,
      });
      res.end(given);
      return;
    }
    let path = given ?? join(siteDir, normalize(url.pathname).replace(/^(\.\.[/\\])+/, ''));
    // One look at the file serves both the answer and its Content-Length.
    let found = statSync(path, { throwIfNoEntry: false });
    if (given === null && found?.isDirectory()) found = statSync((path = join(path, 'index.html')), { throwIfNoEntry: false });
    if (!found?.isFile()) {
      res.writeHead(404).end();
      return;
    }
    res.writeHead(200, { 'Content-Type': TYPES[extname(path)] ?? 'application/octet-stream', 'Content-Length': found.size });
    createReadStream(path, { highWaterMark: 1 << 20 }).pipe(res);
  });
  return freePort().then(
    (port) => new Promise((resolve) => server.listen(port, '127.0.0.1', () => resolve({ port, close: () => server.close() }))),
  );
}
