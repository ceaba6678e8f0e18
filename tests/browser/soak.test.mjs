// The page under a long session (issue 12; slow: about four minutes). It trains on the CPU
// path for three minutes while a person would use the rest of the page: a formula change, the
// policy driving the world while three detectable areas are dragged, pause and resume, save and
// load, a scenario change of the world and a new run of another scenario. At the end: no
// console error, at most one training worker, and the page's JS heap (after a garbage
// collection) and its wasm memory within 1.5× of theirs after the first minute, and its main
// thread never stalled for more than 1 s. The heap, wasm memory and stall figures are printed as
// test diagnostics (the note of issue 12 quotes them).

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';

import {
  SHOW_MS, SMALL, dragArea, fillForm, launch, loadCheckpoint, openPage, saveCheckpoint, setTask,
  trainState, waitTrain,
} from './harness.mjs';

/** How long the session trains (ms). */
const SESSION_MS = 180_000;

/** When the baseline is measured (ms after training started). */
const BASELINE_MS = 60_000;

/** How much the JS heap may grow from the baseline to the end. */
const MAX_HEAP_GROWTH = 1.5;

/**
 * The longest the page's main thread may go without running a timer (ms). A fast `state` run
 * posts 25 updates a second; when each was drawn at once, the lag grew with the run's history
 * until a click on Pause waited 30 s.
 */
const MAX_MAIN_THREAD_LAG_MS = 1_000;

/** Starts measuring the main thread's longest stall: a timer every 50 ms notes its lateness. */
async function watchMainThread(page) {
  await page.evaluate(() => {
    const lag = { worst: 0, at: 0, last: performance.now() };
    window.siamsSoakLag = lag;
    setInterval(() => {
      const now = performance.now();
      if (now - lag.last - 50 > lag.worst) [lag.worst, lag.at] = [now - lag.last - 50, now];
      lag.last = now;
    }, 50);
  });
}

let browser;

before(async () => {
  browser = await launch();
});

after(async () => {
  await browser?.close();
});

/** The page's memory after a full garbage collection, and the workers' wasm memory. */
async function memory(page, cdp) {
  await cdp.send('HeapProfiler.collectGarbage');
  const { usedSize } = await cdp.send('Runtime.getHeapUsage');
  const pageWasm = await page.evaluate(() => window.wasmBindings.memory_bytes());
  const workers = await Promise.all(page.workers().map((w) => w.evaluate(() => self.siamsMemoryBytes?.() ?? null)));
  return { heap: usedSize, pageWasm, workerWasm: workers, workers: page.workers().length };
}

const mib = (bytes) => `${(bytes / 2 ** 20).toFixed(1)} MiB`;

test('a three-minute training session (slow) keeps the heap bounded and leaves one worker', { timeout: 10 * 60_000 }, async (t) => {
  const { page, errors } = await openPage(browser);
  const cdp = await page.context().newCDPSession(page);
  const since = Date.now();
  const elapsed = () => Date.now() - since;
  const until = (ms) => page.waitForTimeout(Math.max(0, ms - elapsed()));
  await watchMainThread(page);

  await setTask(page, 'F check_letter_left');
  await fillForm(page, { ...SMALL, 'train-test-every': 5, 'train-total': 10_000_000 });
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s) => s.points >= 1);

  // A formula change, then the policy drives the world while three areas are dragged.
  await until(15_000);
  await setTask(page, 'F(check_letter_left & F reach_redbox)');
  await page.getByTestId('world-policy').filter({ hasText: 'siams on state' }).waitFor({ timeout: SHOW_MS });
  await page.getByTestId('world-policy-run').click();
  for (const [proposition, to] of [['check_letter_left', [2.5, 6]], ['reach_redbox', [6, 3]], ['check_letter_left', [2, 4]]]) {
    await page.waitForTimeout(5_000);
    await dragArea(page, proposition, to);
  }

  await until(BASELINE_MS);
  const baseline = await memory(page, cdp);
  const baselineUpdates = (await trainState(page)).updates;

  // Pause and resume.
  await until(75_000);
  await page.getByTestId('train-pause').click();
  await waitTrain(page, (s) => !s.running, null, 60_000);
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s) => s.running);

  // Save and load: the loaded run replaces the running one, and trains on.
  // (Paused first, so the file holds the updates the panel shows: a save while running is
  // taken after the update in flight, and the pause may come an update later.)
  await until(100_000);
  await page.getByTestId('train-pause').click();
  await waitTrain(page, (s) => !s.running, null, 60_000);
  const saved = (await trainState(page)).updates;
  const path = await saveCheckpoint(page);
  await loadCheckpoint(page, path);
  // Regression: waiting on the updates alone (the paused run had as many) let Start reach
  // the run the file was about to replace. The loaded run says "ready".
  await page.getByTestId('train-status').filter({ hasText: /^ready \(/ }).waitFor({ timeout: 60_000 });
  await waitTrain(page, (s, n) => !s.loading && s.updates === n && !s.running, saved, 60_000);
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s, n) => s.updates > n, saved);

  // The world shows the arm and comes back; then a new run of the arm.
  await until(125_000);
  await page.getByTestId('world-policy-run').click();
  await setTask(page, 'F(read_meter & F check_rust_valve)');
  await page.getByTestId('world-policy').filter({ hasText: 'does not fit' }).waitFor({ timeout: SHOW_MS });
  await setTask(page, 'F check_letter_left');
  await until(140_000);
  await page.getByTestId('train-reset').click();
  await page.getByTestId('train-scenario').selectOption('arm');
  await fillForm(page, { ...SMALL, 'train-test-every': 5, 'train-total': 10_000_000 });
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s) => s.points >= 1 && s.config?.scenario === 'arm');

  await until(SESSION_MS);
  const end = await memory(page, cdp);
  const last = await trainState(page);
  const growth = end.heap / baseline.heap;
  const lag = await page.evaluate(() => ({ ...window.siamsSoakLag }));
  t.diagnostic(`the main thread's longest stall: ${Math.round(lag.worst)} ms, ${(lag.at / 1000).toFixed(0)} s after the page opened`);
  t.diagnostic(`after ${(BASELINE_MS / 1000).toFixed(0)} s: JS heap ${mib(baseline.heap)}, page wasm ${mib(baseline.pageWasm)}, worker wasm ${baseline.workerWasm.map(mib).join(', ')}; ${baselineUpdates} updates`);
  t.diagnostic(`after ${(elapsed() / 1000).toFixed(0)} s: JS heap ${mib(end.heap)} (${growth.toFixed(2)}×), page wasm ${mib(end.pageWasm)}, worker wasm ${end.workerWasm.map(mib).join(', ')}; ${last.updates} updates of the arm run`);

  assert.deepEqual(errors, []);
  assert.ok(lag.worst <= MAX_MAIN_THREAD_LAG_MS, `the main thread stalled for ${Math.round(lag.worst)} ms`);
  assert.ok(end.workers <= 1, `${end.workers} workers at the end`);
  assert.ok(growth <= MAX_HEAP_GROWTH, `the JS heap grew ${growth.toFixed(2)}× from ${mib(baseline.heap)} to ${mib(end.heap)}`);
  // The page's wasm memory never shrinks: a leak in the world view or its policy would show.
  assert.ok(end.pageWasm <= MAX_HEAP_GROWTH * baseline.pageWasm, `the page's wasm memory grew from ${mib(baseline.pageWasm)} to ${mib(end.pageWasm)}`);
  assert.equal(await page.getByTestId('panic-banner').isHidden(), true);
  await page.close();
});
