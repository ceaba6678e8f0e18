// The page main thread's responsiveness while the panel trains (mode: train | train+policy): every 3 s,
// the round trip of page.evaluate, the lateness of a setTimeout(0), and the animation frames since.
// SIAMS_URL=http://127.0.0.1:PORT/ node main-thread-probe.mjs train+policy
import { SHOW_MS, SMALL, fillForm, launch, openPage, setTask, waitTrain } from '../../../../tests/browser/harness.mjs';

const mode = process.argv[2];
const browser = await launch();
const { page } = await openPage(browser);
const since = Date.now();
const t = () => ((Date.now() - since) / 1000).toFixed(0);
await page.evaluate(() => {
  window.__raf = { n: 0, max: 0, last: performance.now() };
  const f = () => { const n = performance.now(); window.__raf.max = Math.max(window.__raf.max, n - window.__raf.last); window.__raf.last = n; window.__raf.n++; requestAnimationFrame(f); };
  requestAnimationFrame(f);
});
if (mode.includes('train')) {
  await setTask(page, 'F check_letter_left');
  await fillForm(page, { ...SMALL, 'train-test-every': 5, 'train-total': 10_000_000 });
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s) => s.points >= 1);
}
if (mode.includes('policy')) {
  await setTask(page, 'F(check_letter_left & F reach_redbox)');
  if (mode.includes('train')) await page.getByTestId('world-policy').filter({ hasText: 'siams on state' }).waitFor({ timeout: SHOW_MS });
  await page.getByTestId('world-policy-run').click();
}
const out = [];
while (Date.now() - since < 90_000) {
  await page.waitForTimeout(3000);
  const a = Date.now();
  const r = await page.evaluate(async () => {
    const s = performance.now();
    await new Promise((res) => setTimeout(res, 0));
    const timeout = performance.now() - s;
    const raf = { ...window.__raf }; window.__raf.max = 0; window.__raf.n = 0;
    return { timeout: Math.round(timeout), rafMax: Math.round(raf.max), rafN: raf.n, u: window.siamsTrain.state().updates };
  });
  out.push(`${t()}s rtt${Date.now() - a} to${r.timeout} rafmax${r.rafMax} n${r.rafN} u${r.u}`);
}
console.log(mode + '\n' + out.join('\n'));
await browser.close();
