/** One append-only audit record. `detail` never holds a password, token or hash. */
export interface AuditEvent {
  actorId: string | null;
  action: string;
  target?: string;
  outcome: 'ok' | 'denied' | 'failed';
  detail?: Record<string, unknown>;
}

/** The statement that records an event, to run alone or inside a batch with the change it records. */
export function auditStatement(db: D1Database, event: AuditEvent, now = Date.now()): D1PreparedStatement {
  return db
    .prepare('INSERT INTO audit_log (at, actor_id, action, target, outcome, detail) VALUES (?, ?, ?, ?, ?, ?)')
    .bind(now, event.actorId, event.action, event.target ?? '', event.outcome, JSON.stringify(event.detail ?? {}));
}

/**
 * The audit row of a change that may not happen (an insert that can be refused in the statement
 * itself): written only when the statement just before it in the batch changed a row.
 */
export function auditIfChangedStatement(db: D1Database, event: AuditEvent, now = Date.now()): D1PreparedStatement {
  return db
    .prepare('INSERT INTO audit_log (at, actor_id, action, target, outcome, detail) SELECT ?, ?, ?, ?, ?, ? WHERE changes() = 1')
    .bind(now, event.actorId, event.action, event.target ?? '', event.outcome, JSON.stringify(event.detail ?? {}));
}

/** Records an event now. */
export async function audit(db: D1Database, event: AuditEvent): Promise<void> {
  await auditStatement(db, event).run();
}

export interface AuditFilter {
  /** Entries with a seq below this (the previous page's `next`). */
  before: number;
  since: number;
  /** Entries before this time (exclusive). */
  until: number;
  action: string | null;
  actorId: string | null;
  outcome: string | null;
  /** Entries whose target contains this text. */
  target: string | null;
  limit: number;
}

/** One page of the log, newest first, and the cursor of the next page (null on the last). */
export async function auditPage(db: D1Database, f: AuditFilter) {
  const { results } = await db
    .prepare(
      `SELECT seq, at, actor_id AS actorId, action, target, outcome, detail FROM audit_log
       WHERE seq < ?1 AND at >= ?2 AND at < ?7 AND (?3 IS NULL OR action = ?3) AND (?4 IS NULL OR actor_id = ?4) AND (?5 IS NULL OR outcome = ?5)
         AND (?8 IS NULL OR instr(target, ?8) > 0)
       ORDER BY seq DESC LIMIT ?6`,
    )
    .bind(f.before, f.since, f.action, f.actorId, f.outcome, f.limit + 1, f.until, f.target)
    .all<{
      seq: number;
      at: number;
      actorId: string | null;
      action: string;
      target: string;
      outcome: AuditEvent['outcome'];
      detail: string;
    }>();
  const entries = results.slice(0, f.limit).map((r) => ({ ...r, detail: JSON.parse(r.detail) as Record<string, unknown> }));
  return { entries, next: results.length > f.limit ? entries.at(-1)!.seq : null };
}
