// Playwright tests of the page's accessibility and input: axe-core finds nothing serious in
// the page's main states, a lesson can be walked through by keyboard alone, touch drags the
// map's discs and the arm view's spheres, and the automaton's guards never overlap.

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';

import { SHOW_MS, launch, mapPoint, openPage, setTask } from './harness.mjs';

const AXE = new URL('./node_modules/axe-core/axe.min.js', import.meta.url).pathname;

let browser;

before(async () => {
  browser = await launch();
});

after(async () => {
  await browser?.close();
});

/** axe-core's violations of impact "serious" or "critical" on the page now. */
async function seriousViolations(page) {
  await page.addScriptTag({ path: AXE });
  return page.evaluate(async () => {
    const result = await window.axe.run(document, { resultTypes: ['violations'] });
    return result.violations
      .filter((v) => v.impact === 'serious' || v.impact === 'critical')
      .map((v) => `${v.id} (${v.impact}): ${v.help} — ${v.nodes.slice(0, 3).map((n) => n.target.join(' ')).join('; ')}`);
  });
}

test('axe-core finds no serious violation on arrival, in a lesson, beside a second agent, presenting, or in the arm', async () => {
  for (const hash of [
    '',
    '#f=F%20check_letter_left&s=nav1&seed=1&greedy=1&spec.check_letter_left=3,-45,1',
    '#f=F%20check_letter_left&s=nav1&beside=shipped',
    '#f=F%20check_letter_left&s=nav1&present=1',
    '#f=F(read_meter%20%26%20F%20check_rust_valve)&s=arm',
  ]) {
    const { page, errors } = await openPage(browser, { hash });
    await page.setViewportSize({ width: 1366, height: 768 });
    if (hash.includes('spec.')) {
      await page.waitForFunction(() => window.siamsWorld.policy() !== null, null, { timeout: SHOW_MS * 6 });
      await page.getByTestId('world-value-map').check();
      await page.getByTestId('lesson-link').first().click();
    }
    assert.deepEqual(await seriousViolations(page), [], `page ${hash || '(arrival)'}`);
    assert.deepEqual(errors, []);
    await page.close();
  }
});

/** Presses Tab until `done()` holds in the page (at most `limit` times); returns the count. */
async function tabUntil(page, done, arg, limit = 120) {
  for (let i = 1; i <= limit; i += 1) {
    await page.keyboard.press('Tab');
    if (await page.evaluate(done, arg)) return i;
  }
  throw new Error(`not reached in ${limit} presses of Tab`);
}

test('a lesson can be walked through by keyboard alone', async () => {
  const { page, errors } = await openPage(browser);
  await page.setViewportSize({ width: 1366, height: 768 });
  const focused = () => page.evaluate(() => document.activeElement?.id || document.activeElement?.textContent);
  await tabUntil(page, () => document.activeElement?.textContent === 'area in front');
  await page.keyboard.press('Enter');
  await page.waitForFunction(() => document.querySelector('[data-testid="formula-input"]').value === 'F check_letter_left');
  assert.equal(await focused(), 'world-heading', 'the world\'s heading has the focus');
  assert.ok(await page.getByTestId('lesson-watch').isVisible());
  // Stop the agent the link started, then drive it by keys on the map.
  await tabUntil(page, () => document.activeElement?.id === 'world-policy-run');
  await page.waitForFunction(() => window.siamsWorld.policyRunning());
  await page.keyboard.press('Enter');
  assert.equal(await page.evaluate(() => window.siamsWorld.policyRunning()), false);
  await page.keyboard.press('Shift+Tab');
  await tabUntil(page, () => document.activeElement?.id === 'world-map');
  const steps = await page.evaluate(() => window.siamsWorld.state().steps);
  await page.keyboard.press('ArrowLeft');
  await page.keyboard.press('ArrowUp');
  assert.equal(await page.evaluate(() => window.siamsWorld.state().steps), steps + 2, 'the keys drive the agent');
  // The value map by Space on its checkbox, the lesson's note closed by its button.
  await page.keyboard.press('Shift+Tab');
  await tabUntil(page, () => document.activeElement?.id === 'world-value-map');
  await page.keyboard.press('Space');
  await page.waitForFunction(() => window.siamsWorld.valueMap() !== null, null, { timeout: SHOW_MS * 2 });
  await tabUntil(page, () => document.activeElement?.id === 'lesson-watch-done');
  await page.keyboard.press('Enter');
  assert.equal(await page.getByTestId('lesson-watch').isVisible(), false);
  assert.deepEqual(errors, []);
  await page.close();
});

/** Drags from (x, y) to (tx, ty) in page pixels with one finger. */
async function touchDrag(page, [x, y], [tx, ty]) {
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: [{ x, y }] });
  for (let i = 1; i <= 6; i += 1) {
    const f = i / 6;
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: [{ x: x + (tx - x) * f, y: y + (ty - y) * f }] });
  }
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
  await cdp.detach();
}

test('touch drags a disc on the map and a sphere in the arm\'s 3D view', async () => {
  const context = await browser.newContext({ hasTouch: true, isMobile: true, viewport: { width: 390, height: 844 } });
  const page = await context.newPage();
  await page.addInitScript(() => { window.siamsAutoplay = false; });
  const errors = [];
  page.on('pageerror', (err) => errors.push(err.message));
  await page.goto(`${process.env.SIAMS_URL || 'http://127.0.0.1:8080/'}#f=F%20check_letter_left&s=nav1`);
  await page.waitForFunction(() => window.siamsReady === true, null, { timeout: 60_000 });
  const spec = () => page.evaluate(() => window.siamsWorld.state().areas.find((a) => a.proposition === 'check_letter_left').spec);
  const before = await spec();
  const area = await page.evaluate(() => window.siamsWorld.state().areas.find((a) => a.proposition === 'check_letter_left').centre);
  await touchDrag(page, await mapPoint(page, area[0], area[1]), await mapPoint(page, 2.5, 7.5));
  const after = await spec();
  assert.notDeepEqual(after, before, 'the disc moved');
  assert.ok(after.theta_deg > before.theta_deg + 10, `θ ${before.theta_deg} → ${after.theta_deg}`);

  await setTask(page, 'F read_meter');
  const view = page.getByTestId('arm-view');
  await view.waitFor({ state: 'visible' });
  await page.waitForFunction(() => document.querySelector('[data-testid="arm-view"]').dataset.backend, null, { timeout: SHOW_MS * 4 });
  await view.scrollIntoViewIfNeeded();
  const box = await view.boundingBox();
  // Find the meter's sphere with the view's own picking, on a coarse grid of the canvas.
  const hit = await page.evaluate(([w, h]) => {
    for (let y = 4; y < h; y += 4) {
      for (let x = 4; x < w; x += 4) if (window.siamsWorld.pickArm(x, y) === 'read_meter') return [x, y];
    }
    return null;
  }, [box.width, box.height]);
  assert.ok(hit, 'the meter\'s sphere is on the screen');
  const cone = () => page.evaluate(() => window.siamsWorld.state().areas.find((a) => a.proposition === 'read_meter').spec);
  const was = await cone();
  await touchDrag(page, [box.x + hit[0], box.y + hit[1]], [box.x + hit[0] + 30, box.y + hit[1] + 10]);
  assert.notDeepEqual(await cone(), was, 'the sphere moved around its cone');
  assert.deepEqual(errors, []);
  await context.close();
});

test('the automaton\'s guards overlap no state and no other guard, for every preset and lesson', async () => {
  const { page, errors } = await openPage(browser);
  await page.setViewportSize({ width: 1366, height: 768 });
  const formulas = await page.evaluate(() => {
    const presets = [...document.querySelectorAll('[data-testid="preset"] option')].map((o) => o.value).filter(Boolean);
    const lessons = [...document.querySelectorAll('[data-testid="lesson-link"]')]
      .map((a) => new URLSearchParams(a.getAttribute('href').slice(1)).get('f'));
    return [...new Set([...presets, ...lessons])];
  });
  assert.ok(formulas.length >= 8, `${formulas.length} formulas`);
  let checked = 0;
  for (const formula of formulas) {
    await page.getByTestId('formula-input').fill(formula);
    await page.waitForTimeout(150);
    const clashes = await page.evaluate(() => {
      const svg = document.querySelector('[data-testid="automaton"] svg');
      if (!svg) return null;
      const boxOf = (e) => {
        const b = e.getBBox();
        return { x0: b.x, x1: b.x + b.width, y0: b.y, y1: b.y + b.height, what: e.textContent };
      };
      const guards = [...svg.querySelectorAll('[data-testid="automaton-guard"]')].map(boxOf);
      const states = [...svg.querySelectorAll('[data-testid="automaton-state"] > rect:first-child')].map(boxOf);
      const meet = (a, b) => a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
      const out = [];
      guards.forEach((g, i) => {
        for (const h of guards.slice(i + 1)) if (meet(g, h)) out.push(`${g.what} × ${h.what}`);
        for (const s of states) if (meet(g, s)) out.push(`${g.what} × a state box`);
      });
      return out;
    });
    if (clashes === null) continue; // too big to draw: a note instead
    checked += 1;
    assert.deepEqual(clashes, [], `guards of ${formula}`);
  }
  assert.ok(checked >= 6, `${checked} automata drawn`);
  assert.deepEqual(errors, []);
  await page.close();
});
