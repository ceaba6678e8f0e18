// Playwright tests of bad input to the page (issue 12): a link whose hash is junk, spec and
// training fields holding what is not a number, a file that is not a checkpoint, a checkpoint
// cut short, and a checkpoint of another scenario. Each gets a clear message on the page, and
// the page goes on working: nothing is lost, nothing is silently replaced by a default.

import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { after, before, test } from 'node:test';

import {
  SHOW_MS, SMALL, fillForm, launch, loadCheckpoint, openPage, saveCheckpoint, setTask, trainState,
  waitTrain,
} from './harness.mjs';

/** The canonical form of the playground's first preset (shown when a link carries none). */
const FIRST_PRESET = 'F(read_meter & F check_rust_valve)';

let browser;

before(async () => {
  browser = await launch();
});

after(async () => {
  await browser?.close();
});

/** Waits until the page has `n` workers (a terminated worker may take a moment to go). */
async function workers(page, n) {
  const until = Date.now() + SHOW_MS;
  while (page.workers().length !== n && Date.now() < until) await page.waitForTimeout(100);
  assert.equal(page.workers().length, n, 'workers');
}

/** Opens the page at `hash` and checks the first preset is shown with `note` (a RegExp). */
async function openWithJunkLink(hash, note) {
  const { page, errors } = await openPage(browser, { hash });
  const shown = page.getByTestId('link-note');
  await shown.waitFor({ state: 'visible', timeout: SHOW_MS });
  assert.match(await shown.textContent(), note);
  await page.getByTestId('canonical').filter({ hasText: FIRST_PRESET }).waitFor({ timeout: SHOW_MS });
  return { page, errors };
}

test('a link with a junk hash says what was ignored, and the page works', async () => {
  // Not percent-encoding: the note says so and quotes it; the address is replaced.
  const bad = await openWithJunkLink('#f=%E0%A4%A', /^Parts of this link were not used: "f=%E0%A4%A" is not valid percent-encoding\. The rest is restored\.$/);
  await setTask(bad.page, 'F check_letter_left');
  assert.equal(await bad.page.getByTestId('link-note').isHidden(), true, 'typing a formula clears the note');
  await bad.page.waitForFunction(() => location.hash.startsWith(`#f=${encodeURIComponent('F check_letter_left')}&`));
  assert.deepEqual(bad.errors, []);
  await bad.page.close();

  // Not a formula link at all, long: quoted, cut short.
  const other = await openWithJunkLink(`#${'x'.repeat(500)}`, /not used: "x{40}…" is not a field of a siams link/);
  assert.deepEqual(other.errors, []);
  await other.page.close();

  // A link whose formula reads but does not parse (control characters included): the
  // playground's parse error, no banner, and a valid formula afterwards works.
  const { page, errors } = await openPage(browser, { hash: `#f=${encodeURIComponent('F(a & \u0000\u001b[31m')}` });
  await page.getByTestId('parse-error').waitFor({ state: 'visible', timeout: SHOW_MS });
  assert.match(await page.getByTestId('error-message').textContent(), /column/);
  assert.equal(await page.getByTestId('link-note').isHidden(), true);
  assert.equal(await page.getByTestId('panic-banner').isHidden(), true);
  await setTask(page, 'F reach_redbox');
  assert.equal(await page.getByTestId('parse-error').isHidden(), true);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a spec field holding 1e309, NaN or nothing is refused by name, and the spec stays', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F check_letter_right');
  const d = page.getByTestId('spec-check_letter_right-d');
  const specD = () => page.evaluate(() => window.siamsWorld.state().areas
    .find((a) => a.proposition === 'check_letter_right').spec.d);
  const before = await specD();
  const error = page.getByTestId('world-error');
  // Typed as a person would; Chromium keeps "1e309" as bad input and drops NaN's letters.
  for (const [typed, message] of [
    ['1e309', /^check_letter_right's d: what was typed is not a number; it stays /],
    ['NaN', /^check_letter_right's d: the field is empty; it stays /],
    ['', /^check_letter_right's d: the field is empty; it stays /],
  ]) {
    await d.fill('');
    if (typed) await d.pressSequentially(typed);
    await d.press('Enter');
    await error.filter({ hasText: message }).waitFor({ timeout: SHOW_MS });
    assert.equal(await specD(), before, `${typed || 'empty'} changes nothing`);
    assert.equal(Number(await d.inputValue()), before, 'the field shows the spec in force again');
  }
  // The page goes on: a valid value applies and clears the message.
  await d.fill('3.5');
  await d.press('Enter');
  await page.waitForFunction(() => window.siamsWorld.state().areas
    .find((a) => a.proposition === 'check_letter_right').spec.d === 3.5);
  assert.equal(await error.isHidden(), true);

  // The world's seed: a fraction is refused and the seed in force stays.
  const seed = page.getByTestId('world-seed');
  await seed.fill('2.5');
  await seed.press('Enter');
  await error.filter({ hasText: 'Seed: "2.5" is not a whole number' }).waitFor({ timeout: SHOW_MS });
  assert.equal(await seed.inputValue(), '1');
  assert.deepEqual(errors, []);
  await page.close();
});

test('training fields that are not whole numbers start nothing, and say which field', async () => {
  const { page, errors } = await openPage(browser);
  const error = page.getByTestId('train-error');
  const start = page.getByTestId('train-start');
  const VALID = { ...SMALL, 'train-seed': 1, 'train-lr': 0.0003, 'train-total': 2_000_000 };
  for (const [id, typed, message] of [
    // parseInt would have read 2 and 1 here: the form reads the whole text.
    ['train-envs', '2.5', 'Environments: "2.5" is not a whole number'],
    ['train-steps', '1e', 'Steps per rollout: what was typed is not a number'],
    ['train-total', '1e35', 'Step budget: "1e35" is not a whole number'],
    ['train-lr', '1e309', 'Learning rate: what was typed is not a number'],
    ['train-seed', '', 'Seed: the field is empty'],
  ]) {
    await fillForm(page, VALID);
    await page.getByTestId(id).fill('');
    if (typed) await page.getByTestId(id).pressSequentially(typed);
    await start.click();
    await error.filter({ hasText: message }).waitFor({ timeout: SHOW_MS });
    await workers(page, 0);
    assert.equal((await trainState(page)).running, false);
  }
  // Too large for the trainer: its error names the config field and the limit.
  await fillForm(page, { ...VALID, 'train-envs': 100000 });
  await start.click();
  await error.filter({ hasText: /ppo\.envs.*1024/ }).waitFor({ timeout: 60_000 });
  assert.deepEqual(errors, []);
  await page.close();
});

test('a checkpoint cut short or of another scenario gets a message; the page goes on', async () => {
  const { page, errors } = await openPage(browser);
  // A short arm run, saved; the world stays on navigation scenario 1.
  await setTask(page, 'F check_letter_left');
  await page.getByTestId('train-scenario').selectOption('arm');
  await fillForm(page, { ...SMALL, 'train-test-every': 0 });
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s) => s.updates >= 1);
  await page.getByTestId('train-pause').click();
  await waitTrain(page, (s) => !s.running, null, 60_000);
  const path = await saveCheckpoint(page);
  const saved = await trainState(page);
  await page.getByTestId('train-reset').click();

  // Cut short: refused with the reader's reason, and nothing replaces the empty panel.
  const bytes = readFileSync(path);
  await loadCheckpoint(page, { name: 'half.bin', mimeType: 'application/octet-stream', buffer: bytes.subarray(0, bytes.length >> 1) });
  const error = page.getByTestId('train-error');
  await error.filter({ hasText: 'half.bin did not load' }).waitFor({ timeout: 60_000 });
  assert.equal((await trainState(page)).updates, 0);
  await workers(page, 0);

  // Another scenario's checkpoint loads into the panel (the form follows it); the world view,
  // on nav1, says the policy does not fit and keeps its own controls.
  await loadCheckpoint(page, path);
  await waitTrain(page, (s, n) => s.updates === n, saved.updates, 60_000);
  assert.equal(await page.getByTestId('train-scenario').inputValue(), 'arm');
  const label = page.getByTestId('world-policy');
  await label.filter({ hasText: /does not fit this world: .*arm.*nav1/ }).waitFor({ timeout: SHOW_MS });
  assert.equal(await page.getByTestId('world-policy-run').isDisabled(), true);
  await page.getByTestId('world-map').focus();
  await page.keyboard.press('ArrowUp');
  await page.waitForFunction(() => window.siamsWorld.state().steps === 1, null, { timeout: SHOW_MS });

  // A task of the arm's shows the arm: the policy fits, and it acts.
  await setTask(page, 'F read_meter');
  await label.filter({ hasText: 'siams on state, from the training panel' }).waitFor({ timeout: SHOW_MS });
  assert.match(await page.getByTestId('world-policy-about').textContent(), /^Trained on: arm, seed 1, /);
  await page.getByTestId('world-policy-step').click();
  await page.waitForFunction(() => window.siamsWorld.state().steps >= 1, null, { timeout: SHOW_MS });
  await workers(page, 1);
  assert.deepEqual(errors, []);
  await page.close();
});
