import { clampBudget, deviceBudget, formatBytes } from '../raycaster/limits';

const KEY = 'tessera.gpuBudget';
const MiB = 1024 * 1024;
/** The sizes offered besides the automatic one. */
export const BUDGET_CHOICES = [256, 512, 1024, 2048, 4096].map((n) => n * MiB);

/** The budget chosen on this browser before, or the device's. */
export function currentBudget(): { bytes: number; chosen: boolean } {
  const stored = Number(localStorage.getItem(KEY));
  return stored > 0 ? { bytes: clampBudget(stored), chosen: true } : { bytes: deviceBudget(), chosen: false };
}

/**
 * The "Graphics memory for the study" control: automatic (from the device) or a fixed size, kept
 * on this browser; `onChange` gets the new budget in bytes.
 */
export function bindBudgetControl(select: HTMLSelectElement, onChange: (bytes: number) => void): void {
  select.replaceChildren(
    new Option(`Automatic (${formatBytes(deviceBudget())} on this device)`, ''),
    ...BUDGET_CHOICES.map((bytes) => new Option(formatBytes(bytes), String(bytes))),
  );
  const { bytes, chosen } = currentBudget();
  select.value = chosen && BUDGET_CHOICES.includes(bytes) ? String(bytes) : '';
  select.addEventListener('change', () => {
    if (select.value) localStorage.setItem(KEY, select.value);
    else localStorage.removeItem(KEY);
    onChange(currentBudget().bytes);
  });
}
