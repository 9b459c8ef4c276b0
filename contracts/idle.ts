/**
 * The header the site's pages send with every API call: whole seconds since the person last used
 * the page. The Worker moves the session's idle timer by it, so a page's background reads (polls)
 * do not keep an unattended session alive (site/src/ui/activity.ts, worker/src/auth/sessions.ts). A
 * module of its own, with no schema library, so that the site's pages can import it.
 */
export const IDLE_HEADER = 'X-Tessera-Idle';
