// Playwright tests of the LTL playground (index.html, web/playground.js) on the release build.
//
// Run by `cargo xtask test`, or by hand: serve dist/ and
// `SIAMS_URL=http://127.0.0.1:PORT/ node --test tests/browser/`.

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';

import { launch, openPage } from './harness.mjs';

/** How long a UI update may take to show (ms); updates are debounced by ~60 ms. */
const SHOW_MS = 5_000;

/** Chromium's warning when `navigator.gpu.requestAdapter()` finds no adapter. */
const BROWSER_NO_ADAPTER_WARNING = 'No available adapters.';

/** Whether a console warning is the browser's own (WebGPU probing, GL driver notes). */
function isBrowserOwnWarning(text) {
  return text === BROWSER_NO_ADAPTER_WARNING || /^\[\.WebGL-[0-9a-fx]+\]GL Driver Message/.test(text);
}

let browser;

before(async () => {
  browser = await launch();
});

after(async () => {
  await browser?.close();
});

/** Types `text` into the formula input as a person would (one input event per character). */
async function typeFormula(page, text) {
  const input = page.getByTestId('formula-input');
  await input.fill('');
  await input.pressSequentially(text);
}

test('the page loads with no console errors and shows the first preset', async () => {
  const { page, errors } = await openPage(browser);
  await page.getByTestId('canonical').filter({ hasText: 'F(read_meter & F check_rust_valve)' })
    .waitFor({ timeout: SHOW_MS });
  assert.equal(await page.title(), 'siams');
  assert.equal(await page.getByTestId('loading').isHidden(), true);
  assert.equal(await page.getByTestId('panic-banner').isHidden(), true);
  assert.deepEqual(errors, []);

  // Warnings too, from the start of a load (the harness collects errors only). Chromium's own
  // are let through: probing WebGPU where it has no adapter (the 3D view then falls back to
  // WebGL2) logs "No available adapters.", and SwiftShader's GL driver reports performance
  // notes ("GL Driver Message … GPU stall due to ReadPixels") when the WebGL view draws.
  const warnings = [];
  page.on('console', (msg) => {
    if (msg.type() === 'warning' && !isBrowserOwnWarning(msg.text())) warnings.push(msg.text());
  });
  await page.reload();
  await page.waitForFunction(() => window.siamsReady === true, null, { timeout: 60_000 });
  assert.deepEqual(warnings, []);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the page is ready soon after navigation (the figure is printed)', async (t) => {
  const { page, errors } = await openPage(browser);
  const readyAt = await page.evaluate(() => window.siamsReadyAt);
  const wasm = await page.evaluate(() => performance.getEntriesByType('resource')
    .filter((e) => e.name.endsWith('.wasm'))
    .map((e) => ({ transferred: e.transferSize, decoded: e.decodedBodySize })));
  // Everything the first load fetched, as sent (the server compresses with brotli or gzip).
  const transferred = await page.evaluate(() => [
    ...performance.getEntriesByType('navigation'),
    ...performance.getEntriesByType('resource'),
  ].reduce((sum, e) => sum + e.transferSize, 0));
  t.diagnostic(`window.siamsReady ${Math.round(readyAt)} ms after navigation; wasm ${JSON.stringify(wasm)}; whole transfer ${transferred} bytes`);
  assert.ok(readyAt < 10_000, `${readyAt} ms`);
  // The page's size goal (issue 10): at most 5 MB over the wire.
  assert.ok(transferred > 0 && transferred <= 5_000_000, `${transferred} bytes`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a valid formula shows its canonical form, prefix form, verdict and tree', async () => {
  const { page, errors } = await openPage(browser);
  await typeFormula(page, '<>(a && F b)');
  const canonical = page.getByTestId('canonical');
  await canonical.filter({ hasText: /^F\(a & F b\)$/ }).waitFor({ timeout: SHOW_MS });
  assert.equal(
    await page.getByTestId('prefix').textContent(),
    '["eventually", ["and", "a", ["eventually", "b"]]]',
  );
  assert.equal(await page.getByTestId('co-safe').textContent(), 'yes');
  assert.equal(await page.getByTestId('propositions').textContent(), 'a, b');
  assert.equal(await page.getByTestId('size').textContent(), '5 nodes');
  const nodes = page.getByTestId('tree').getByTestId('tree-node');
  assert.equal(await nodes.count(), 5);
  const labels = await nodes.locator('text').allTextContents();
  assert.deepEqual(labels.toSorted(), ['&', 'F', 'F', 'a', 'b']);
  assert.equal(await page.getByTestId('tree-svg').locator('line').count(), 4);
  assert.equal(await page.getByTestId('parse-error').isHidden(), true);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a parse error names the position and highlights it, then a valid formula works again', async () => {
  const { page, errors } = await openPage(browser);
  await typeFormula(page, 'F (a U');
  const box = page.getByTestId('parse-error');
  await box.waitFor({ state: 'visible', timeout: SHOW_MS });
  const message = await page.getByTestId('error-message').textContent();
  assert.match(message, /expected a formula after `U`/);
  assert.match(message, /column 7/);
  assert.equal(await page.getByTestId('error-echo').textContent(), 'F (a U ');
  assert.equal(await page.getByTestId('error-highlight').count(), 1);
  assert.equal(await page.getByTestId('formula-input').getAttribute('aria-invalid'), 'true');

  // An error inside the text: the highlight wraps the offending characters.
  await typeFormula(page, 'a & ) b');
  await page.getByTestId('error-highlight').filter({ hasText: /^\)$/ }).waitFor({ timeout: SHOW_MS });

  await typeFormula(page, 'G(a -> F b)');
  await page.getByTestId('canonical').filter({ hasText: /^G\(a -> F b\)$/ }).waitFor({ timeout: SHOW_MS });
  await box.waitFor({ state: 'hidden', timeout: SHOW_MS });
  assert.equal(await page.getByTestId('co-safe').textContent(), 'no');
  assert.equal(await page.getByTestId('formula-input').getAttribute('aria-invalid'), null);
  assert.deepEqual(errors, []);
  await page.close();
});

test('progressing F(a & F b) through {a} then {b} reaches true', async () => {
  const { page, errors } = await openPage(browser);
  await typeFormula(page, 'F(a & F b)');
  await page.getByTestId('progress-start').filter({ hasText: /^F\(a & F b\)$/ }).waitFor({ timeout: SHOW_MS });
  const status = page.getByTestId('progress-status');
  assert.equal(await status.getAttribute('data-status'), 'pending');

  await page.locator('[data-testid="prop-toggle"][data-prop="a"]').check();
  await page.getByTestId('step').click();
  await page.getByTestId('progress-formula').filter({ hasText: /^F b$/ }).waitFor({ timeout: SHOW_MS });
  assert.equal(await status.getAttribute('data-status'), 'pending');

  await page.locator('[data-testid="prop-toggle"][data-prop="b"]').check();
  await page.getByTestId('step').click();
  await page.locator('[data-testid="progress-status"][data-status="true"]').waitFor({ timeout: SHOW_MS });
  assert.equal(await page.getByTestId('progress-formula').textContent(), 'true');
  assert.equal(await page.getByTestId('step').isDisabled(), true);
  const rows = page.getByTestId('history-row');
  assert.equal(await rows.count(), 2);
  assert.deepEqual(await rows.nth(0).locator('td').allTextContents(), ['1', 'a', 'F b', 'pending']);
  assert.deepEqual(await rows.nth(1).locator('td').allTextContents(), ['2', 'b', 'true', 'true']);

  await page.getByTestId('reset').click();
  await page.locator('[data-testid="progress-status"][data-status="pending"]').waitFor({ timeout: SHOW_MS });
  assert.equal(await rows.count(), 0);
  assert.equal(await page.getByTestId('progress-formula').textContent(), 'F(a & F b)');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a preset loads, including the prefix-form one', async () => {
  const { page, errors } = await openPage(browser);
  const preset = page.getByTestId('preset');
  await preset.selectOption({ label: 'Navigation: avoid the left letter until the blue box' });
  await page.getByTestId('canonical').filter({ hasText: /^!check_letter_left U reach_bluebox$/ })
    .waitFor({ timeout: SHOW_MS });
  assert.equal(await page.getByTestId('formula-input').inputValue(), '!check_letter_left U reach_bluebox');
  const toggles = page.getByTestId('prop-toggle');
  assert.deepEqual(
    await toggles.evaluateAll((els) => els.map((e) => e.dataset.prop)),
    ['check_letter_left', 'reach_bluebox'],
  );

  await preset.selectOption({ index: 6 });
  await page.getByTestId('canonical')
    .filter({ hasText: /^F reach_redbox & \(!check_letter_left U reach_bluebox\)$/ })
    .waitFor({ timeout: SHOW_MS });
  assert.deepEqual(errors, []);
  await page.close();
});

test('a huge formula draws a capped tree and the page stays responsive', async () => {
  const { page, errors } = await openPage(browser);
  const huge = Array.from({ length: 200 }, (_, i) => `X X p${i}`).join(' & ');
  await page.getByTestId('formula-input').fill(huge);
  await page.getByTestId('size').filter({ hasText: /^601 nodes$/ }).waitFor({ timeout: SHOW_MS });
  const drawn = await page.getByTestId('tree-node').count();
  assert.ok(drawn > 0 && drawn <= 500, `${drawn} nodes drawn`);
  assert.equal(await page.getByTestId('tree-note').isVisible(), true);
  assert.equal(await page.locator('.tree-elided').count() >= 1, true);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a Rust panic is shown in the error banner and logged', async () => {
  const { page, errors } = await openPage(browser);
  const threw = await page.evaluate(() => {
    try {
      window.wasmBindings.debug_panic('deliberate test panic');
      return false;
    } catch {
      return true;
    }
  });
  assert.equal(threw, true);
  await page.getByTestId('panic-banner').waitFor({ state: 'visible', timeout: SHOW_MS });
  assert.match(await page.getByTestId('panic-message').textContent(), /deliberate test panic/);
  assert.equal(errors.length, 1, errors.join('\n'));
  assert.match(errors[0], /siams panicked:[\s\S]*deliberate test panic/);
  await page.close();
});
