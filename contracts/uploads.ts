/** The upload's fixed terms, shared by the admin page and the Worker (plain values: the page loads no schema library). */

/** The header each object and the completion carry the upload's ticket in. */
export const UPLOAD_TICKET_HEADER = 'X-Upload-Ticket';
/** How long an upload and its ticket live; an unfinished one is removed, objects and all, after it. */
export const UPLOAD_TTL_MS = 6 * 3600_000;
/** The largest object (a page) an upload takes: a 4096² RGB page, uncompressible, with room to spare. */
export const MAX_UPLOAD_OBJECT_BYTES = 64 * 1024 * 1024;
/** The largest body that starts an upload (the manifest: a long histogram and thousands of pages). */
export const MAX_START_BODY_BYTES = 2 * 1024 * 1024;
/** The path an object is sent to (PUT, its bytes as the body): the only API path that takes a non-JSON body. */
export const UPLOAD_OBJECT_PATH = /^\/api\/admin\/uploads\/[A-Za-z0-9-]{1,64}\/objects\/(labels\/[0-9a-f]{24}\/)?[a-z0-9.-]{1,40}$/;
/** The most segmentations one upload carries beside its montage. */
export const MAX_UPLOAD_SEGMENTATIONS = 8;
/** The path an upload starts at (POST, a JSON body larger than the API's usual). */
export const UPLOAD_START_PATH = '/api/admin/uploads';
