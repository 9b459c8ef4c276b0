/** A file name from a title: letters, digits and dashes only, or the fallback when nothing is left. */
export function fileName(title: string, fallback: string): string {
  return title.replace(/[^A-Za-z0-9-]+/g, '-').replace(/^-|-$/g, '') || fallback;
}

/** Saves a URL (data:, blob: or same-origin) under a name, as a click on a download link does. */
export function download(href: string, name: string): void {
  const link = document.createElement('a');
  link.href = href;
  link.download = name;
  link.click();
}
