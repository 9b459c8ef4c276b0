/** An admin's one-use recovery codes (only their hashes are stored). */

/** Spends an unused code; true when it was there and unused. */
export async function spendRecoveryCode(db: D1Database, userId: string, codeHash: string, now = Date.now()): Promise<boolean> {
  const used = await db
    .prepare('UPDATE recovery_codes SET used_at = ? WHERE user_id = ? AND code_hash = ? AND used_at IS NULL')
    .bind(now, userId, codeHash)
    .run();
  return (used.meta.changes ?? 0) === 1;
}

export function deleteRecoveryCodesStatement(db: D1Database, userId: string): D1PreparedStatement {
  return db.prepare('DELETE FROM recovery_codes WHERE user_id = ?').bind(userId);
}

/** The statements that replace a user's codes with new ones. */
export function replaceRecoveryCodesStatements(db: D1Database, userId: string, hashes: readonly string[]): D1PreparedStatement[] {
  return [
    deleteRecoveryCodesStatement(db, userId),
    ...hashes.map((h) => db.prepare('INSERT INTO recovery_codes (user_id, code_hash) VALUES (?, ?)').bind(userId, h)),
  ];
}
