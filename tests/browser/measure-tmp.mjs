import { launch, openPage } from './harness.mjs';
const gpu = process.env.GPU === '1';
const browser = await launch({ webgpu: gpu });
const { page } = await openPage(browser);
if (process.env.OBS) await page.getByTestId('train-obs').selectOption(process.env.OBS);
if (process.env.CPU === '1') await page.getByTestId('train-backend').selectOption('cpu');
await page.getByTestId('train-test-every').fill('0');
await page.getByTestId('train-start').click();
const n = Number(process.env.N ?? 6);
const rows = [];
const seen = new Set();
const t0 = Date.now();
while (rows.length < n && Date.now() - t0 < 400000) {
  await page.waitForTimeout(500);
  const s = await page.evaluate(() => window.siamsTrain.state());
  if (s.last && !seen.has(s.last.update)) { seen.add(s.last.update); rows.push({ u: s.last.update, sps: Math.round(s.last.sps), rollout_s: +s.last.rollout_seconds.toFixed(2), update_s: +s.last.update_seconds.toFixed(2), backend: s.backend.kind }); }
}
console.log(JSON.stringify(rows));
await browser.close();
