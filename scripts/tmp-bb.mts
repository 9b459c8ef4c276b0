import { chromium } from 'playwright-core';
import { CHROMIUM, CHROMIUM_ARGS } from './lib/chromium';
import { serveStatic } from './lib/static-site';
import { fromRoot } from './lib/paths';
const site = await serveStatic(fromRoot('site', 'dist'));
const browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
for (const input of ['/tmp/zz/p.nrrd', '../shared/data/invesalius_cranium_ct_256x256x108_int16.nii.gz']) {
  const times = [];
  for (let r = 0; r < 3; r++) {
    const page = await browser.newPage();
    await page.goto(`http://127.0.0.1:${site.port}/viewer/?local`);
    await page.locator('#local-files').setInputFiles(input);
    await page.locator('body[data-local-open="converted"]').waitFor({ state: 'attached', timeout: 600_000 });
    times.push(Number(await page.locator('body').getAttribute('data-local-convert-ms')));
    await page.close();
  }
  console.log(input.split('/').pop(), times);
}
await browser.close(); site.close();
