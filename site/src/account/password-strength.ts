/**
 * A password's strength for the meter beside the field, 0 to 4, and what would make it stronger.
 * A guide only: the Worker's policy (length, common passwords, the username) decides, and its
 * reason is shown when it refuses. Length counts most, then variety of character kinds.
 */
export function passwordStrength(password: string, minLength = 12): { score: 0 | 1 | 2 | 3 | 4; hint: string } {
  const length = [...password].length;
  if (length === 0) return { score: 0, hint: `Use at least ${minLength} characters; a few unrelated words work well.` };
  if (length < minLength) return { score: 1, hint: `${minLength - length} more character${minLength - length === 1 ? '' : 's'} needed.` };
  const kinds = [/[a-z]/, /[A-Z]/, /[0-9]/, /[^A-Za-z0-9]/].filter((k) => k.test(password)).length;
  const repeats = /(.)\1{2,}/.test(password) || new Set(password).size < length / 3;
  let score = length >= 20 ? 4 : length >= 16 ? 3 : 2;
  if (kinds <= 1 && length < 20) score--;
  if (repeats) score -= 2;
  const clamped = Math.max(1, Math.min(4, score)) as 1 | 2 | 3 | 4;
  const hint =
    clamped >= 4
      ? 'Strong.'
      : clamped === 3
        ? 'Good; longer is stronger still.'
        : 'Acceptable length; longer, or a few more words, would be stronger.';
  return { score: clamped, hint: repeats ? `${hint} Avoid repeated characters.` : hint };
}

/** Keeps a strength meter and its hint in step with a password field. */
export function bindStrengthMeter(field: HTMLInputElement, meter: HTMLMeterElement, text: HTMLElement): void {
  field.addEventListener('input', () => {
    const { score, hint } = passwordStrength(field.value);
    meter.value = score;
    text.textContent = hint;
  });
}
