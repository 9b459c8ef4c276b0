import { R2_DELETE_LIMIT } from '../../contracts/storage';

/** Every key under a prefix (a dataset's or an upload's folder), listed page by page. */
async function keysUnder(bucket: R2Bucket, prefix: string): Promise<string[]> {
  const keys: string[] = [];
  let cursor: string | undefined;
  for (;;) {
    const page = await bucket.list({ prefix: `${prefix}/`, ...(cursor ? { cursor } : {}) });
    keys.push(...page.objects.map((o) => o.key));
    if (!page.truncated) return keys;
    cursor = page.cursor;
  }
}

/**
 * Deletes every object under a prefix, as R2 lists them (so also one that no table or manifest
 * knows of), in calls of at most R2_DELETE_LIMIT keys. Returns how many keys it deleted.
 */
export async function deleteFolder(bucket: R2Bucket, prefix: string): Promise<number> {
  const keys = await keysUnder(bucket, prefix);
  for (let i = 0; i < keys.length; i += R2_DELETE_LIMIT) await bucket.delete(keys.slice(i, i + R2_DELETE_LIMIT));
  return keys.length;
}
