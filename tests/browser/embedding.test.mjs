// Playwright tests of the page's Fig. 6 (web/embedding.js over crates/web's Embedding): the
// world view's shipped nav1 agent rolls out episodes, the figure shows every point with a
// legend per next symbol, colours by spec, turns when dragged, reads out the point under the
// pointer, stops early on request, refuses bad counts, and says when the world view's policy
// has changed since it was made.

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';

import { SHOW_MS, canvasDigest, launch, openPage, setTask } from './harness.mjs';

let browser;

before(async () => {
  browser = await launch();
});

after(async () => {
  await browser?.close();
});

/** How long a short collection may take (ms). */
const COLLECT_MS = 120_000;

const figure = (page) => page.evaluate(() => window.siamsEmbedding.figure());

/** Sets the episode count, clicks Collect and waits for the figure. */
async function collect(page, episodes) {
  await page.getByTestId('embed-episodes').fill(String(episodes));
  await page.getByTestId('embed-run').click();
  await page.waitForFunction(() => !window.siamsEmbedding.collecting() && window.siamsEmbedding.figure(), null, { timeout: COLLECT_MS });
  return figure(page);
}

async function openWithNav1Agent() {
  const opened = await openPage(browser);
  const { page } = opened;
  await setTask(page, 'F check_letter_left');
  await page.getByTestId('world-policy').filter({ hasText: 'shipped' }).waitFor({ timeout: 30_000 });
  await page.getByTestId('embed-run').and(page.locator(':enabled')).waitFor({ timeout: SHOW_MS });
  return opened;
}

test('Fig. 6: the shipped agent\'s embeddings by next symbol and by spec, turned and read out', async () => {
  const { page, errors } = await openWithNav1Agent();
  const status = page.getByTestId('embed-status');
  assert.match(await status.textContent(), /^Collect episodes of siams on state, shipped \(nav1\)/);
  const blank = await canvasDigest(page, 'embed-canvas');

  const fig = await collect(page, 6);
  assert.equal(fig.episodes, 6);
  assert.ok(fig.points.length >= 6, `${fig.points.length} points`);
  assert.deepEqual(fig.legend.map((e) => e.symbol), ['reach_bluebox', 'reach_redbox', 'check_letter_left', 'check_letter_right']);
  assert.equal(fig.legend.reduce((n, e) => n + e.points, 0), fig.points.length);
  const ratios = fig.explained_variance_ratio;
  assert.ok(ratios[0] >= ratios[1] && ratios[1] >= ratios[2] && ratios[0] + ratios[1] + ratios[2] <= 1 + 1e-5, `${ratios}`);
  assert.match(await status.textContent(), new RegExp(`^${fig.points.length} steps of 6 episodes, ${fig.embedding_dim}-dimensional embeddings; the three components explain [\\d.]+ %`));
  const legend = page.getByTestId('embed-legend');
  assert.match(await legend.textContent(), /next check_letter_left \(\d+\)/);
  const bySymbol = await canvasDigest(page, 'embed-canvas');
  assert.notEqual(bySymbol, blank, 'the points are drawn');

  // By spec: a letter's points take θ's hue and d's brightness; the boxes have neither.
  await page.getByTestId('embed-colour').selectOption('spec');
  assert.match(await legend.textContent(), /θ as hue/);
  const bySpec = await canvasDigest(page, 'embed-canvas');
  assert.notEqual(bySpec, bySymbol, 'colouring by spec redraws');
  for (const p of fig.points) {
    const symbol = fig.legend[p.symbol].symbol;
    assert.equal(p.spec_colour === null, symbol.startsWith('reach'), `${symbol}: ${p.spec_colour}`);
  }

  // Dragging turns the figure; so do the arrow keys.
  const canvas = page.getByTestId('embed-canvas');
  await canvas.scrollIntoViewIfNeeded();
  const box = await canvas.boundingBox();
  const before = await page.evaluate(() => window.siamsEmbedding.view());
  await page.mouse.move(box.x + 40, box.y + 40);
  await page.mouse.down();
  await page.mouse.move(box.x + 140, box.y + 60, { steps: 5 });
  await page.mouse.up();
  const turned = await page.evaluate(() => window.siamsEmbedding.view());
  assert.ok(Math.abs(turned.yaw - before.yaw - 1.0) < 1e-6, `yaw ${before.yaw} → ${turned.yaw}`);
  assert.ok(Math.abs(turned.pitch - before.pitch - 0.2) < 1e-6, `pitch ${before.pitch} → ${turned.pitch}`);
  assert.notEqual(await canvasDigest(page, 'embed-canvas'), bySpec, 'the turned figure is drawn again');
  await canvas.focus();
  await page.keyboard.press('ArrowLeft');
  const keyed = await page.evaluate(() => window.siamsEmbedding.view());
  assert.ok(Math.abs(keyed.yaw - (turned.yaw - 0.1)) < 1e-6);

  // The point under the pointer is read out.
  const last = fig.points.length - 1;
  const at = await page.evaluate((i) => window.siamsEmbedding.screenPoint(i), last);
  await page.mouse.move(box.x + at.x, box.y + at.y);
  const readout = page.getByTestId('embed-readout');
  await readout.filter({ hasText: /^episode \d+, step \d+: next \w+ \(/ }).waitFor({ timeout: SHOW_MS });
  assert.match(await readout.textContent(), /d \(m\) [\d.]+|distance \(m\) [\d.]+/);

  // The same seed and count give the same figure.
  await page.getByTestId('embed-colour').selectOption('symbol');
  const again = await collect(page, 6);
  assert.deepEqual(again.points.map((p) => p.xyz), fig.points.map((p) => p.xyz));
  assert.deepEqual(errors, []);
  await page.close();
});

test('Fig. 6: bad counts are refused, a long collection stops early, a new policy is noted', async () => {
  const { page, errors } = await openWithNav1Agent();
  const status = page.getByTestId('embed-status');
  for (const [value, message] of [['0', /^Episodes: 0 is below 1/], ['2.5', /^Episodes: "2.5" is not a whole number/], ['500', /episodes must lie in 1..=200, got 500/], ['4294967297', /episodes must be a whole number in 1..=200, got 4294967297/]]) {
    await page.getByTestId('embed-episodes').fill(value);
    await page.getByTestId('embed-run').click();
    assert.match(await status.textContent(), message);
    assert.equal(await page.evaluate(() => window.siamsEmbedding.collecting()), false);
  }
  assert.equal(await figure(page), null);

  // Stop after a few episodes: the figure shows what was collected.
  await page.getByTestId('embed-episodes').fill('200');
  await page.getByTestId('embed-run').click();
  await status.filter({ hasText: /^Episode [2-9]\d* of 200/ }).waitFor({ timeout: COLLECT_MS });
  assert.equal(await page.getByTestId('embed-run').textContent(), 'Stop');
  await page.getByTestId('embed-run').click();
  const fig = await figure(page);
  assert.ok(fig.episodes >= 2 && fig.episodes < 200, `${fig.episodes} episodes`);
  assert.match(await status.textContent(), /^Stopped early/);
  assert.equal(await page.getByTestId('embed-run').textContent(), 'Collect');

  // Another scenario gives the world view another agent: the figure says it is of the first.
  await setTask(page, 'F read_meter');
  await page.getByTestId('world-policy').filter({ hasText: 'shipped' }).waitFor({ timeout: 30_000 });
  await status.filter({ hasText: /Made with siams on state, shipped \(nav1\): the world view's policy has changed since/ }).waitFor({ timeout: SHOW_MS });
  assert.deepEqual(errors, []);
  await page.close();
});
