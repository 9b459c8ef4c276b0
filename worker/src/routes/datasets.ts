import type { Hono } from 'hono';
import type { AppEnv } from '../app-env';
import { audit } from '../audit';
import { define } from '../auth/policy';
import { datasetById, datasetsFor, datasetSummary } from '../db/datasets';
import { ApiError } from '../errors';
import { idParam } from '../http/guards';
import { signMontageUrl } from '../montage-urls';

/** The datasets a user may see, and one dataset with its manifest and freshly signed page URLs. */
export function datasetRoutes(app: Hono<AppEnv>): void {
  define(app, 'GET', '/api/datasets', { access: 'role', role: 'viewer' }, async (c) => {
    const { user } = c.var.session;
    const rows = await datasetsFor(c.env.DB, user.role === 'admin' ? null : user.id);
    // Each thumbnail through a signed URL like the pages (short-lived, bound to this user).
    const datasets = await Promise.all(
      rows.map(async (row) => {
        const thumbnail = (JSON.parse(row.manifest) as { thumbnail?: { file: string; width: number; height: number } }).thumbnail;
        const summary = datasetSummary(row);
        if (!thumbnail || thumbnail.file !== 'thumbnail.png') return { ...summary, thumbnail: null };
        const { url } = await signMontageUrl(c.env.MONTAGE_URL_KEY, user.id, row.id, row.object_prefix, thumbnail.file);
        return { ...summary, thumbnail: { url, width: thumbnail.width, height: thumbnail.height } };
      }),
    );
    return c.json({ datasets });
  });

  define(app, 'GET', '/api/datasets/:id', { access: 'role', role: 'viewer', dataset: true }, async (c) => {
    const { user } = c.var.session;
    const row = await datasetById(c.env.DB, idParam(c));
    if (!row) throw new ApiError(404, 'not_found', 'No such dataset.');
    const manifest = JSON.parse(row.manifest) as { pages: Array<{ file: string }> };
    const sign = (file: string) => signMontageUrl(c.env.MONTAGE_URL_KEY, user.id, row.id, row.object_prefix, file);
    const pages = await Promise.all(manifest.pages.map(async (p) => ({ file: p.file, url: (await sign(p.file)).url })));
    const manifestUrl = await sign('manifest.json');
    await audit(c.env.DB, { actorId: user.id, action: 'montage.urls_issued', target: row.id, outcome: 'ok', detail: { files: pages.length + 1 } });
    return c.json({ dataset: datasetSummary(row), manifest, pages, manifestUrl: manifestUrl.url, expiresAt: manifestUrl.exp * 1000 });
  });
}
