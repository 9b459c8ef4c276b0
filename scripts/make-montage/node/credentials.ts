// The DICOMweb credentials of the CLI, from the environment only (never an argument, which a
// shell history or `ps` would show).
import type { DicomWebAuth } from '../../../converter/dicomweb/client';
import { InputError } from '../../../converter/errors';

/** Credentials from the environment only (never an argument, which a shell history or `ps` would show). */
export function dicomWebAuthFromEnv(env: NodeJS.ProcessEnv = process.env): DicomWebAuth {
  const token = env['DICOMWEB_TOKEN'];
  const user = env['DICOMWEB_USER'];
  const password = env['DICOMWEB_PASSWORD'];
  if (token && (user || password)) throw new InputError('set DICOMWEB_TOKEN or DICOMWEB_USER and DICOMWEB_PASSWORD, not both');
  if (token) return { kind: 'bearer', token };
  if (user !== undefined || password !== undefined) {
    if (!user || password === undefined) throw new InputError('DICOMWEB_USER and DICOMWEB_PASSWORD go together');
    return { kind: 'basic', user, password };
  }
  return { kind: 'none' };
}
