import { expect, type Page } from '@playwright/test';

/** Opens the renderer's lab page and waits for its script. */
export async function openLab(page: Page): Promise<void> {
  await page.goto('/lab/raycaster/');
  await expect(page.locator('body[data-lab-ready="true"]')).toBeAttached();
}

/** A transfer function for CT phantoms in HU: bone opaque, soft tissue faint. */
export const CT_BONE = [
  { value: -1000, r: 0, g: 0, b: 0, a: 0 },
  { value: 200, r: 0.9, g: 0.7, b: 0.5, a: 0 },
  { value: 1200, r: 1, g: 1, b: 1, a: 0.8 },
];
