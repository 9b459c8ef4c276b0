/**
 * The PACS a deployment lets the admin page reach over DICOMweb: a deployment setting
 * (PACS_ORIGINS, origins separated by commas or spaces), checked here, so the admin page's CSP
 * names exactly those origins and never a wildcard. Plain values: the page loads no schema library.
 */

export class PacsOriginsError extends Error {
  override name = 'PacsOriginsError';
}

/** Origins from the setting's text: each http(s)://host[:port] with nothing after it; none for an empty text. */
export function parsePacsOrigins(text: string | undefined): string[] {
  const items = (text ?? '').split(/[\s,]+/).filter(Boolean);
  const origins = items.map((item) => {
    let url: URL;
    try {
      url = new URL(item);
    } catch {
      throw new PacsOriginsError(`PACS_ORIGINS: ${JSON.stringify(item)} is not an origin`);
    }
    if ((url.protocol !== 'https:' && url.protocol !== 'http:') || url.origin !== item.replace(/\/$/, '') || item.includes('*'))
      throw new PacsOriginsError(`PACS_ORIGINS: ${JSON.stringify(item)} must be an origin alone, such as https://pacs.example.org`);
    return url.origin;
  });
  return [...new Set(origins)];
}
