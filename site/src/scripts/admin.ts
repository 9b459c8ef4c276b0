import type { SessionInfo } from '../../../contracts/api/session';
import { api } from '../ui/api';
import { mountAudit } from '../admin/audit-section';
import { createContext } from '../admin/context';
import { mountDatasets } from '../admin/datasets-section';
import { byId } from '../ui/dom';
import { mountGrants } from '../admin/grants-section';
import { mountUsers } from '../admin/users-section';
import { mountUpload } from '../admin/upload-section';
import { mountPacsImport } from '../admin/pacs-section';
import { mountGroups } from '../admin/groups-section';

/** The admin page: users, grants, datasets, patient groups and the audit log, all through /api/admin/*. Admins with their second factor only. */
async function main(): Promise<void> {
  const status = byId('admin-status');
  let session: SessionInfo;
  try {
    session = await api<SessionInfo>('GET', '/api/session');
  } catch {
    location.assign('/');
    return;
  }
  if (session.user.role !== 'admin' || !session.mfa) {
    status.textContent =
      session.user.role === 'admin'
        ? 'Set up two-factor sign-in on the home page first: admin rights need it.'
        : 'This page is for admins only.';
    for (const section of document.querySelectorAll<HTMLElement>('main section, main nav')) section.hidden = true;
    return;
  }
  const redraws: Array<() => void> = [];
  const ctx = createContext(session.user, () => redraws.forEach((draw) => draw()));
  redraws.push(mountUsers(ctx), mountGrants(ctx), mountDatasets(ctx), mountGroups(ctx));
  mountUpload(ctx);
  mountPacsImport(ctx);
  const audit = mountAudit(ctx);
  await ctx.act(async () => (await ctx.reload(), 'Ready.'));
  await audit.load();
  document.body.dataset['adminReady'] = 'true';
}

void main();
