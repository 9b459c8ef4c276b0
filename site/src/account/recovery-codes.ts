import { download } from '../ui/download';

/** The text file of recovery codes a user saves: what they are, for whom, one code per line. */
export function recoveryCodesText(username: string, codes: readonly string[], now = new Date()): string {
  return [
    `Tessera recovery codes for ${username}`,
    `Made ${now.toISOString().slice(0, 16).replace('T', ' ')} UTC. Each works once, instead of a code from your authenticator app.`,
    'Keep them somewhere safe, away from your password. Making new ones ends these.',
    '',
    ...codes,
    '',
  ].join('\n');
}

/** Shows the codes in a list and makes the button download them as a text file. */
export function showRecoveryCodes(list: HTMLOListElement, button: HTMLButtonElement, username: string, codes: readonly string[]): void {
  list.replaceChildren(...codes.map((code) => Object.assign(document.createElement('li'), { textContent: code })));
  button.onclick = () => {
    const url = URL.createObjectURL(new Blob([recoveryCodesText(username, codes)], { type: 'text/plain' }));
    download(url, `tessera-recovery-codes-${username.replace(/[^A-Za-z0-9._-]/g, '_')}.txt`);
    setTimeout(() => URL.revokeObjectURL(url), 10_000);
  };
}
