import { z } from 'zod';

/** `GET /api/admin/pacs`: the PACS origins this deployment lets the admin page reach (its CSP allows these only). */
export const PacsAnswer = z.object({ origins: z.array(z.string()) });
export type PacsList = z.infer<typeof PacsAnswer>;
