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

/** Records an event now. */
export async function audit(db: D1Database, event: AuditEvent): Promise<void> {
  await auditStatement(db, event).run();
}
