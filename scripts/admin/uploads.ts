import { auditStatement, type Store } from '../lib/store';

export interface UploadLine {
  id: string;
  title: string;
  username: string | null;
  verified: number;
  objects: number;
  expires_at: number;
}

/** The unfinished uploads from the admin page: whose, how far, until when. */
export function listUploads(store: Store): Promise<UploadLine[]> {
  return store.query<UploadLine>(
    'SELECT u.id, u.title, usr.username, (SELECT COUNT(*) FROM upload_objects o WHERE o.upload_id = u.id AND o.verified_at IS NOT NULL) AS verified, (SELECT COUNT(*) FROM upload_objects o WHERE o.upload_id = u.id) AS objects, u.expires_at FROM uploads u LEFT JOIN users usr ON usr.id = u.created_by WHERE u.dataset_id IS NULL ORDER BY u.created_at',
  );
}

/**
 * Removes unfinished uploads past their expiry (or every unfinished one with `all`), with the
 * objects they stored: what the Worker's hourly housekeeping does, for a local Worker whose crons
 * do not run, or at once.
 */
export async function pruneUploads(store: Store, options: { all?: boolean; now?: number } = {}): Promise<number> {
  const now = options.now ?? Date.now();
  const uploads = await store.query<{ id: string; object_prefix: string }>(
    `SELECT id, object_prefix FROM uploads WHERE dataset_id IS NULL${options.all ? '' : ' AND expires_at <= ?'}`,
    options.all ? [] : [now],
  );
  let removed = 0;
  // Objects first, then the row; one upload that fails is left for the next prune, the others go on.
  for (const upload of uploads) {
    try {
      const objects = await store.query<{ name: string }>('SELECT name FROM upload_objects WHERE upload_id = ?', [upload.id]);
      await store.deleteObjects([...objects.map((o) => `${upload.object_prefix}/${o.name}`), `${upload.object_prefix}/manifest.json`]);
      await store.batch([
        ['DELETE FROM uploads WHERE id = ?', [upload.id]],
        auditStatement(store, 'upload.prune', upload.id, { objects: objects.length }, 'cli'),
      ]);
      removed++;
    } catch (err) {
      console.error(`uploads prune: ${upload.id} not removed this time (${(err as Error).message})`);
    }
  }
  return removed;
}
