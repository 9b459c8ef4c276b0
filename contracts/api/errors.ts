import { z } from 'zod';

/** The one error envelope every failure answers with. */
export const ErrorAnswer = z.object({
  error: z.object({ code: z.string().regex(/^[a-z_]+$/), message: z.string().min(1), fields: z.record(z.string(), z.string()).optional() }),
});
export type ErrorEnvelope = z.infer<typeof ErrorAnswer>;
