// Playwright tests of the page in front of a class (web/classroom.js, web/trails.js and the
// layout in index.html and style.css): the world comes first, a lesson's link brings its card
// into view and says what to watch, the map keeps the agent's earlier path beside the new one,
// presentation mode, the section links, and a phone's width.

import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { after, before, test } from 'node:test';

import { SHOW_MS, dragArea, launch, openPage } from './harness.mjs';

/** The value map `siams value-map` computed natively (its command is in the file). */
const VALUE_MAP = JSON.parse(readFileSync(new URL('./fixtures/value-map-nav1.json', import.meta.url), 'utf8'));

let browser;

before(async () => {
  browser = await launch();
});

after(async () => {
  await browser?.close();
});

/** The element's box in the window (CSS pixels, relative to the viewport). */
function box(page, testid) {
  return page.getByTestId(testid).evaluate((e) => {
    const r = e.getBoundingClientRect();
    return { top: r.top, bottom: r.bottom, left: r.left, right: r.right, width: r.width };
  });
}

test('at 1366×768 the first screen shows the map and the camera beside the lessons', async () => {
  const { page, errors } = await openPage(browser);
  await page.setViewportSize({ width: 1366, height: 768 });
  assert.equal(await page.evaluate(() => window.scrollY), 0);
  for (const id of ['world-map', 'world-camera', 'lessons-card']) {
    const b = await box(page, id);
    assert.ok(b.top >= 0 && b.top < 768, `${id} starts on the first screen (top ${b.top})`);
    if (id !== 'lessons-card') assert.ok(b.bottom <= 768, `${id} ends on the first screen (bottom ${b.bottom})`);
  }
  const [map, lessons] = [await box(page, 'world-map'), await box(page, 'lessons-card')];
  assert.ok(lessons.left > map.right, 'the lessons are beside the world');
  assert.deepEqual(errors, []);
  await page.close();
});

test('each lesson link brings its card into view and says what to watch', async () => {
  const { page, errors } = await openPage(browser);
  await page.setViewportSize({ width: 1366, height: 768 });
  const links = page.getByTestId('lesson-link');
  const count = await links.count();
  assert.ok(count >= 8, `${count} lesson links`);
  for (let i = 0; i < count; i += 1) {
    // From the bottom of the page, where a teacher may have left it.
    await page.evaluate(() => window.scrollTo(0, document.body.scrollHeight));
    const link = links.nth(i);
    const label = await link.textContent();
    const href = await link.getAttribute('href');
    await link.click();
    // The link has set the page up once the playground holds its formula.
    const formula = new URLSearchParams(href.slice(1)).get('f');
    await page.waitForFunction((f) => document.querySelector('[data-testid="formula-input"]').value === f, formula);
    const section = href.includes('train.') ? 'train' : 'world';
    const card = await page.locator(`#${section}`).evaluate((e) => e.getBoundingClientRect().top);
    assert.ok(card >= -1 && card < 100, `"${label}": its card is at the top of the window (${card})`);
    const note = page.getByTestId('lesson-watch');
    assert.ok(await note.isVisible(), `"${label}": the note is shown`);
    assert.match(await note.textContent(), new RegExp(`\\(${label}\\):`));
    assert.ok(
      await page.locator(`#${section}`).evaluate((s, n) => s.contains(document.querySelector(n)), '[data-testid="lesson-watch"]'),
      `"${label}": the note is in the ${section} card`,
    );
    if (section === 'world') {
      const map = await box(page, 'world-map');
      assert.ok(map.top >= 0 && map.top < 768, `"${label}": the map is in view (top ${map.top})`);
    }
  }
  await page.getByTestId('lesson-watch-done').click();
  assert.equal(await page.getByTestId('lesson-watch').isVisible(), false);
  assert.deepEqual(errors, []);
  await page.close();
});

/** Steps the view's policy `n` times. */
async function policySteps(page, n) {
  const step = page.getByTestId('world-policy-step');
  await step.waitFor({ state: 'visible' });
  await page.waitForFunction(() => !document.querySelector('[data-testid="world-policy-step"]').disabled, null, { timeout: SHOW_MS * 6 });
  for (let i = 0; i < n; i += 1) await step.click();
}

test('moving the area keeps the path before it as a trail beside the new one; Clear trails forgets them', async () => {
  const { page, errors } = await openPage(browser, { hash: '#f=F%20check_letter_left&s=nav1&seed=1&greedy=1' });
  await page.setViewportSize({ width: 1366, height: 768 });
  await policySteps(page, 4);
  const trails = () => page.evaluate(() => window.siamsWorld.trails());
  const first = await trails();
  assert.equal(first.earlier.length, 0);
  assert.equal(first.current.length, 5, 'the start and four steps');
  assert.equal(await page.getByTestId('world-map').getAttribute('data-trails'), '1');
  await dragArea(page, 'check_letter_left', [3, 3]);
  await policySteps(page, 3);
  const second = await trails();
  assert.equal(second.earlier.length, 1, 'the path before the drag is kept');
  assert.deepEqual(second.earlier[0], first.current);
  assert.equal(second.current.length, 4, 'the new path starts where the agent was');
  assert.deepEqual(second.current[0], first.current.at(-1));
  assert.equal(await page.getByTestId('world-map').getAttribute('data-trails'), '2');
  // The trails are drawn: clearing them changes the map's pixels (nothing else changes).
  const pixels = () => page.getByTestId('world-map').evaluate((c) => {
    const data = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let hash = 0;
    for (let i = 0; i < data.length; i += 1) hash = (Math.imul(hash, 31) + data[i]) | 0;
    return hash;
  });
  const drawn = await pixels();
  await page.getByTestId('world-trails-clear').click();
  assert.notEqual(await pixels(), drawn, 'the trails were on the map');
  const cleared = await trails();
  assert.equal(cleared.earlier.length, 0);
  assert.equal(cleared.current.length, 1);
  assert.equal(await page.getByTestId('world-map').getAttribute('data-trails'), '0');
  assert.deepEqual(errors, []);
  await page.close();
});

test('present=1 shows only the world and the lessons, larger; the button leaves and the address follows', async () => {
  const { page, errors } = await openPage(browser, { hash: '#f=F%20check_letter_left&s=nav1&present=1' });
  await page.setViewportSize({ width: 1366, height: 768 });
  assert.equal(await page.evaluate(() => document.body.classList.contains('present')), true);
  for (const id of ['world', 'lessons-card']) assert.ok(await page.getByTestId(id).isVisible(), `${id} shown`);
  for (const id of ['analysis', 'automaton-card', 'train', 'embedding-card']) {
    assert.equal(await page.getByTestId(id).isVisible(), false, `${id} hidden`);
  }
  const map = await box(page, 'world-map');
  assert.ok(map.width > 500 && map.bottom <= 768, `the map is drawn large and on the screen (${map.width} px, bottom ${map.bottom})`);
  assert.equal(await page.getByTestId('present').getAttribute('aria-pressed'), 'true');
  await page.getByTestId('present').click();
  assert.equal(await page.getByTestId('train').isVisible(), true);
  await page.waitForFunction(() => !location.hash.includes('present='), null, { timeout: SHOW_MS });
  await page.getByTestId('present').click();
  await page.waitForFunction(() => location.hash.includes('present=1'), null, { timeout: SHOW_MS });
  assert.deepEqual(errors, []);
  await page.close();
});

test('the section links scroll to their card and leave the address alone', async () => {
  const { page, errors } = await openPage(browser, { hash: '#f=F%20check_letter_left&s=nav1' });
  await page.setViewportSize({ width: 1366, height: 768 });
  // The page writes its whole state into the address soon after arrival: read it after that.
  await page.waitForFunction(() => location.hash.includes('seed='), null, { timeout: SHOW_MS });
  const hash = await page.evaluate(() => location.hash);
  await page.getByTestId('sections').getByText('Training').click();
  await page.waitForTimeout(400); // longer than the page's address writes are delayed
  const top = await page.locator('#train').evaluate((e) => e.getBoundingClientRect().top);
  assert.ok(Math.abs(top) < 2, `the training card is at the top (${top})`);
  assert.equal(await page.evaluate(() => document.activeElement.id), 'train-heading');
  assert.equal(await page.evaluate(() => location.hash), hash);
  assert.equal(await page.getByTestId('formula-input').inputValue(), 'F check_letter_left');
  assert.deepEqual(errors, []);
  await page.close();
});

test('on a phone (390 px) the world comes first and nothing scrolls sideways', async () => {
  const { page, errors } = await openPage(browser, { hash: '#f=F(read_meter%20%26%20F%20check_rust_valve)&s=arm' });
  await page.setViewportSize({ width: 390, height: 844 });
  await page.waitForTimeout(300);
  const width = await page.evaluate(() => document.documentElement.scrollWidth);
  assert.ok(width <= 390, `the document is ${width} px wide`);
  const [map, lessons] = [await box(page, 'world-map'), await box(page, 'lessons-card')];
  assert.ok(map.top < lessons.top, 'the world before the lessons');
  assert.ok(map.right <= 390, 'the map fits');
  // Resizing with the arm's 3D view on screen is not an error.
  await page.setViewportSize({ width: 844, height: 390 });
  await page.waitForTimeout(300);
  assert.equal(await page.getByTestId('panic-banner').isVisible(), false);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the value overlay is the native value map, and moves when the area is dragged', async () => {
  const f = VALUE_MAP;
  const spec = `${f.spec.d},${f.spec.theta_deg},${f.spec.r_d}`;
  const hash = `#f=${encodeURIComponent(f.formula)}&s=${f.scenario}&seed=${f.seed}&spec.${f.spec.proposition}=${spec}`;
  const { page, errors } = await openPage(browser, { hash });
  await page.setViewportSize({ width: 1366, height: 768 });
  await page.waitForFunction(() => window.siamsWorld.policy() !== null, null, { timeout: SHOW_MS * 6 });
  await page.getByTestId('world-value-map').check();
  await page.waitForFunction(() => window.siamsWorld.valueMap() !== null, null, { timeout: SHOW_MS * 6 });
  const map = await page.evaluate(() => window.siamsWorld.valueMap());
  assert.equal(map.cells.length, f.map.cells.length);
  map.cells.forEach((cell, i) => {
    const want = f.map.cells[i];
    assert.equal(cell.value === null, want.value === null, `cell ${i}`);
    if (cell.value !== null) assert.ok(Math.abs(cell.value - want.value) < 1e-5, `cell ${i}: ${cell.value} vs ${want.value}`);
    assert.equal(cell.heading_deg, want.heading_deg, `cell ${i}`);
  });
  assert.match(await page.getByTestId('world-value-note').textContent(), /best of 12 headings/);
  const best = (m) => m.cells.reduce((a, c) => (c.value !== null && (a === null || c.value > a.value) ? c : a), null);
  const before = best(map);
  // Dragging the disc elsewhere moves the bright place with it.
  await dragArea(page, f.spec.proposition, [2.5, 7]);
  await page.waitForFunction((b) => {
    const m = window.siamsWorld.valueMap();
    return m && m.cells.some((c, i) => c.value !== null && Math.abs(c.value - b[i]) > 1e-3);
  }, map.cells.map((c) => c.value), { timeout: SHOW_MS * 2 });
  const after = best(await page.evaluate(() => window.siamsWorld.valueMap()));
  assert.ok(Math.hypot(after.x - before.x, after.y - before.y) > 1.5, `best place ${JSON.stringify(before)} → ${JSON.stringify(after)}`);
  await page.getByTestId('world-value-map').uncheck();
  assert.equal(await page.evaluate(() => window.siamsWorld.valueMap()), null);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a second agent runs beside the first on the same task and specs, with its own trail', async () => {
  const hash = '#f=F%20check_letter_left&s=nav1&seed=5&greedy=1&beside=shipped';
  const { page, errors } = await openPage(browser, { hash });
  await page.setViewportSize({ width: 1366, height: 768 });
  await page.waitForFunction(() => window.siamsWorld.policy() !== null && window.siamsWorld.rival() !== null, null, { timeout: SHOW_MS * 6 });
  const rival = () => page.evaluate(() => window.siamsWorld.rival());
  assert.equal((await rival()).policy.method, 'naive');
  assert.equal((await page.evaluate(() => window.siamsWorld.policy())).method, 'siams');
  await policySteps(page, 3);
  let r = await rival();
  const me = await page.evaluate(() => window.siamsWorld.state());
  assert.equal(r.state.steps, 3, 'stepped with the view\'s agent');
  assert.equal(r.trails.current.length, 4);
  assert.equal(r.state.seed, me.seed);
  assert.equal(r.state.task, me.task);
  assert.match(await page.getByTestId('world-rival-status').textContent(), /naive on state, shipped — step 3/);
  // A drag moves the second agent's area too; a reset starts both from the same pose.
  await dragArea(page, 'check_letter_left', [2, 3]);
  r = await rival();
  const spec = (s) => s.areas.find((a) => a.proposition === 'check_letter_left').spec;
  assert.deepEqual(spec(r.state), spec(await page.evaluate(() => window.siamsWorld.state())));
  await page.getByTestId('world-reset').click();
  r = await rival();
  const after = await page.evaluate(() => window.siamsWorld.state());
  assert.equal(r.state.steps, 0);
  assert.deepEqual(r.state.agent, after.agent);
  assert.equal(r.trails.earlier.length, 1, 'the path before the reset stays as a trail');
  // The link keeps the choice; "No second agent" removes it.
  await page.waitForFunction(() => location.hash.includes('beside=shipped'), null, { timeout: SHOW_MS });
  await page.getByTestId('world-rival').selectOption('none');
  assert.equal(await rival(), null);
  assert.deepEqual(errors, []);
  await page.close();
});
