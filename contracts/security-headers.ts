/**
 * Content-Security-Policy for every page and answer: only this origin's own scripts (and
 * WebAssembly compiled from this origin's files: the converter's codecs; still no eval), styles,
 * images and connections; no plugins, no framing, no inline script.
 */
export function contentSecurityPolicy(connect: readonly string[] = []): string {
  return [
    "default-src 'self'",
    "script-src 'self' 'wasm-unsafe-eval'",
    "style-src 'self'",
    "img-src 'self' blob: data:",
    ["connect-src 'self'", ...connect].join(' '),
    "worker-src 'self' blob:",
    "object-src 'none'",
    "base-uri 'none'",
    "form-action 'self'",
    "frame-ancestors 'none'",
  ].join('; ');
}

/** The policy of every page but the admin page (which may also reach the deployment's PACS: contracts/pacs.ts). */
export const CONTENT_SECURITY_POLICY = contentSecurityPolicy();

/** The admin page's own paths: served through the Worker, whose CSP adds the configured PACS origins to connect-src. */
export const ADMIN_PAGE_PATHS = ['/admin', '/admin/', '/admin/index.html'];

/** Headers set on every response, static pages (via site/dist/_headers) and Worker answers alike (a contract of the site build and the Worker). */
export const SECURITY_HEADERS: Readonly<Record<string, string>> = {
  'Content-Security-Policy': CONTENT_SECURITY_POLICY,
  'Strict-Transport-Security': 'max-age=63072000; includeSubDomains',
  'X-Content-Type-Options': 'nosniff',
  'Referrer-Policy': 'no-referrer',
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Resource-Policy': 'same-origin',
  'Permissions-Policy': 'camera=(), microphone=(), geolocation=(), payment=()',
  'X-Frame-Options': 'DENY',
};

/** Renders SECURITY_HEADERS in the `_headers` format that Workers static assets honour. */
export function staticHeadersFile(): string {
  const lines = Object.entries(SECURITY_HEADERS).map(([name, value]) => `  ${name}: ${value}`);
  return `/*\n${lines.join('\n')}\n`;
}
