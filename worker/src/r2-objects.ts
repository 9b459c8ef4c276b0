/**
 * Deleting R2 objects as R2 allows: at most 1,000 keys a call (R2's limit; Miniflare's local R2
 * has none, so the tests hold the Worker to it with a bucket that refuses more).
 */
export const R2_DELETE_LIMIT = 1000;

/** Every key under a prefix (a dataset's or an upload's folder), listed page by page. */
export async function keysUnder(bucket: R2Bucket, prefix: string): Promise<string[]> {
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
 * Deletes the named keys and whatever else lies under the prefix (an object stored that no table
 * knows of), in calls of at most R2_DELETE_LIMIT keys. Returns how many keys it deleted.
 */
export async function deleteFolder(bucket: R2Bucket, prefix: string, known: readonly string[] = []): Promise<number> {
  const keys = [...new Set([...known, ...(await keysUnder(bucket, prefix))])];
  for (let i = 0; i < keys.length; i += R2_DELETE_LIMIT) await bucket.delete(keys.slice(i, i + R2_DELETE_LIMIT));
  return keys.length;
}
