/**
 * What R2 allows, for the Worker and the scripts alike: at most 1,000 keys in one delete (Miniflare's
 * local R2 has no such limit, so the Worker's tests hold it to this one with a bucket that refuses more).
 */
export const R2_DELETE_LIMIT = 1000;
