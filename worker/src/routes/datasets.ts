import type { Hono } from 'hono';
import { DatasetAnswer, DatasetListAnswer } from '../../../contracts/api/datasets';
import type { AppEnv } from '../app-env';
import { define } from '../auth/policy';
import { audit } from '../db/audit';
import { datasetById, datasetsFor, datasetSummary, manifestOf } from '../db/datasets';
import { ApiError } from '../errors';
import { segmentationManifestOf, segmentationsOf } from '../db/segmentations';
import { idParam } from '../http/guards';
import { signMontageUrl } from '../montage-urls';

/** The datasets a user may see, and one dataset with its manifest and freshly signed page URLs. */
export function datasetRoutes(app: Hono<AppEnv>): void {
  define(app, 'GET', '/api/datasets', { policy: { access: 'role', role: 'viewer' }, answer: DatasetListAnswer }, async (c, { send }) => {
    const { user } = c.var.session;
    const rows = await datasetsFor(c.env.DB, user.role === 'admin' ? null : user.id);
    // Each thumbnail through a signed URL like the pages (short-lived, bound to this user).
    const datasets = await Promise.all(
      rows.map(async (row) => {
        const manifest = manifestOf(row);
        const { thumbnail } = manifest;
        const summary = datasetSummary(row, manifest);
        if (!thumbnail) return { ...summary, thumbnail: null };
        const { url } = await signMontageUrl(
          c.env.MONTAGE_URL_KEY,
          { userId: user.id, tokenHash: c.var.session.tokenHash },
          row.id,
          row.object_prefix,
          thumbnail.file,
        );
        return { ...summary, thumbnail: { url, width: thumbnail.width, height: thumbnail.height } };
      }),
    );
    return send({ datasets });
  });

  define(
    app,
    'GET',
    '/api/datasets/:id',
    { policy: { access: 'role', role: 'viewer', dataset: true }, answer: DatasetAnswer },
    async (c, { send }) => {
      const { user } = c.var.session;
      const row = await datasetById(c.env.DB, idParam(c));
      if (!row) throw new ApiError(404, 'not_found', 'No such dataset.');
      const manifest = manifestOf(row);
      const sign = (file: string) =>
        signMontageUrl(c.env.MONTAGE_URL_KEY, { userId: user.id, tokenHash: c.var.session.tokenHash }, row.id, row.object_prefix, file);
      const files = [...manifest.pages, ...(manifest.coarse?.pages ?? [])];
      const pages = await Promise.all(files.map(async (p) => ({ file: p.file, url: (await sign(p.file)).url })));
      const manifestUrl = await sign('manifest.json');
      const segmentations = await Promise.all(
        (await segmentationsOf(c.env.DB, row.id)).map(async (s) => {
          const labels = segmentationManifestOf(s);
          const labelPages = await Promise.all(
            labels.pages.map(async (p) => ({ file: p.file, url: (await sign(`labels/${s.id}/${p.file}`)).url })),
          );
          return { id: s.id, title: s.title, createdAt: s.created_at, manifest: labels, pages: labelPages };
        }),
      );
      const labelFiles = segmentations.reduce((n, s) => n + s.pages.length, 0);
      await audit(c.env.DB, {
        actorId: user.id,
        action: 'montage.urls_issued',
        target: row.id,
        outcome: 'ok',
        detail: { files: pages.length + 1 + labelFiles },
      });
      return send({
        dataset: datasetSummary(row, manifest),
        manifest,
        pages,
        manifestUrl: manifestUrl.url,
        segmentations,
        expiresAt: manifestUrl.exp * 1000,
      });
    },
  );
}
