import { z } from 'zod';

/** Result of probing one storage binding. */
export const ProbeSchema = z.object({ ok: z.boolean(), ms: z.number(), detail: z.string().optional() });
export type ProbeResult = z.infer<typeof ProbeSchema>;

/** `GET /api/health`: 200 when both stores answer, 503 otherwise. */
export const HealthAnswer = z.object({ status: z.enum(['ok', 'degraded']), d1: ProbeSchema, r2: ProbeSchema });
export type Health = z.infer<typeof HealthAnswer>;
