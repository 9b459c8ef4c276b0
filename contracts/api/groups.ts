import { z } from 'zod';
import { IdSchema } from './users';

/**
 * Patient groups: datasets an admin links as one patient's (today's study and its priors). The
 * link and the order are the admin's statement: each member has the admin's label ("CT 2025-03")
 * and study date. A reader sees only the members they hold a grant on, never the others (not
 * even their titles or how many there are).
 */

/** A calendar date, YYYY-MM-DD (a real day: 2025-02-30 is refused). */
export const StudyDateSchema = z
  .string()
  .regex(/^\d{4}-\d{2}-\d{2}$/, 'a date as YYYY-MM-DD.')
  .refine((s) => {
    const d = new Date(`${s}T00:00:00Z`);
    return !Number.isNaN(d.getTime()) && d.toISOString().slice(0, 10) === s;
  }, 'not a calendar date.');

export const GroupMemberBody = z.object({
  datasetId: IdSchema,
  label: z.string().trim().min(1, 'a label, such as "CT 2025-03".').max(80),
  date: StudyDateSchema,
});
export type GroupMemberInput = z.infer<typeof GroupMemberBody>;

/** The most datasets one group links. */
export const MAX_GROUP_MEMBERS = 20;

/** `POST /api/admin/groups` and `PUT /api/admin/groups/:id`: the members, each dataset and each label once. */
export const GroupBody = z.object({
  members: z
    .array(GroupMemberBody)
    .min(2, 'a group links at least two datasets.')
    .max(MAX_GROUP_MEMBERS)
    .superRefine((members, ctx) => {
      const ids = new Set(members.map((m) => m.datasetId));
      const labels = new Set(members.map((m) => m.label));
      if (ids.size !== members.length) ctx.addIssue({ code: 'custom', message: 'a dataset is named twice.' });
      if (labels.size !== members.length) ctx.addIssue({ code: 'custom', message: 'two members have the same label.' });
    }),
});
export type GroupInput = z.infer<typeof GroupBody>;

const MemberSchema = z.object({ datasetId: z.string(), title: z.string(), label: z.string(), date: z.string() });
export const GroupSchema = z.object({ id: z.string(), members: z.array(MemberSchema), updatedAt: z.number() });
export type PatientGroup = z.infer<typeof GroupSchema>;

export const GroupsAnswer = z.object({ groups: z.array(GroupSchema) });
export const GroupAnswer = z.object({ group: GroupSchema });

/**
 * `GET /api/datasets/:id/group`: the members of the dataset's group that the reader may see
 * (itself included), oldest study first; none when it is in no group.
 */
export const DatasetGroupAnswer = z.object({
  members: z.array(MemberSchema.extend({ modality: z.string(), current: z.boolean() })),
});
export type DatasetGroup = z.infer<typeof DatasetGroupAnswer>;
