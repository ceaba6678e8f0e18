// Playwright tests of the shipped agents (web/policies/, web/agents.js): on arrival the world
// view runs the scenario's shipped policy and says what it is; with the nav1 agent, moving the
// left letter's detectable area moves where the agent goes — the paper's point, in the page.

import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';

import { SHOW_MS, dragArea, launch, openPage, setTask } from './harness.mjs';

let browser;

before(async () => {
  browser = await launch();
});

after(async () => {
  await browser?.close();
});

const worldState = (page) => page.evaluate(() => window.siamsWorld.state());

/** The floor point at (d, θ) from the area's anchor (θ in degrees, from its direction). */
function areaPoint(area, d, thetaDeg) {
  const [ax, ay] = area.anchor;
  const [ux, uy] = area.anchor_direction;
  const t = (thetaDeg * Math.PI) / 180;
  const [c, s] = [Math.cos(t), Math.sin(t)];
  return [ax + d * (c * ux - s * uy), ay + d * (s * ux + c * uy)];
}

/** Steps the policy from a reset until the episode ends (synchronously in the page). */
function runEpisode(page) {
  return page.evaluate(() => {
    document.querySelector('[data-testid="world-reset"]').click();
    const step = document.querySelector('[data-testid="world-policy-step"]');
    const max = window.siamsWorld.state().max_steps;
    for (let i = 0; i < max && !window.siamsWorld.state().done; i += 1) step.click();
    return window.siamsWorld.state();
  });
}

/** Wraps an angle difference in degrees into [-180, 180]. */
const wrapDeg = (a) => ((((a + 180) % 360) + 360) % 360) - 180;

test('on arrival the shipped agent drives the world and says what it is', async () => {
  // The first preset is the arm's: its agent runs.
  const { page, errors } = await openPage(browser, { autoplay: true });
  const label = page.getByTestId('world-policy');
  await label.filter({ hasText: 'siams on state, shipped' }).waitFor({ timeout: 30_000 });
  const about = page.getByTestId('world-policy-about');
  assert.match(await about.textContent(), /^Trained on: arm, seed 1, 4\.0 M steps, curriculum level 2 of 2 \(passed\)/);
  assert.match(await about.textContent(), /Success on fresh specs: 0\.9\d\d over 9 tasks × 100 episodes; inside the held-out region: 0\.9\d\d/);
  await page.waitForFunction(() => window.siamsWorld.policyRunning() && window.siamsWorld.state().steps >= 3, null, { timeout: SHOW_MS });
  assert.equal(await page.getByTestId('world-policy-source').inputValue(), 'shipped');

  // Driving by hand takes over.
  await page.getByTestId('world-map').focus();
  await page.keyboard.press('w');
  assert.equal(await page.evaluate(() => window.siamsWorld.policyRunning()), false);

  // A room's task shows the room and its agent.
  await setTask(page, 'F check_letter_left');
  await about.filter({ hasText: /^Trained on: nav1, seed 1, 2\.0 M steps, curriculum level 4 of 4 \(passed\)\. Success on fresh specs: 0\.9\d\d over 64 tasks/ })
    .waitFor({ timeout: 30_000 });
  assert.deepEqual(errors, []);
  await page.close();
});

test('the nav1 agent goes wherever the left letter\'s area is dragged, and faces the letter', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F check_letter_left');
  await page.getByTestId('world-policy').filter({ hasText: 'shipped' }).waitFor({ timeout: 30_000 });
  await page.getByTestId('world-policy-greedy').check();

  // Two places in the training ranges and outside the held-out θ ∈ [20°, 40°].
  for (const [d, theta] of [[3, -45], [2, 60]]) {
    const before = (await worldState(page)).areas.find((a) => a.proposition === 'check_letter_left');
    await dragArea(page, 'check_letter_left', areaPoint(before, d, theta));
    const area = (await worldState(page)).areas.find((a) => a.proposition === 'check_letter_left');
    assert.ok(Math.abs(area.spec.d - d) < 0.15 && Math.abs(area.spec.theta_deg - theta) < 3, JSON.stringify(area.spec));

    const end = await runEpisode(page);
    assert.equal(end.status, 'true', `d ${d}, θ ${theta}: ${end.status} after ${end.steps} steps`);
    const [x, y] = end.agent;
    const dist = Math.hypot(x - area.centre[0], y - area.centre[1]);
    assert.ok(dist <= area.radius, `the agent ends ${dist.toFixed(2)} m from the disc's centre (radius ${area.radius})`);
    const off = wrapDeg(end.heading_deg - area.heading_deg);
    assert.ok(Math.abs(off) <= 20, `the agent faces ${off.toFixed(1)}° off the letter`);
  }
  assert.deepEqual(errors, []);
  await page.close();
});

test('the agent runs slowly, or as fast as it goes drawing once a frame', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F check_letter_right');
  await page.getByTestId('world-policy').filter({ hasText: 'shipped' }).waitFor({ timeout: 30_000 });
  await page.getByTestId('world-policy-greedy').check();
  const speed = page.getByTestId('world-policy-speed');
  await speed.selectOption('slow');
  await page.getByTestId('world-policy-run').click();
  await page.waitForTimeout(1_200);
  const slow = (await worldState(page)).steps;
  assert.ok(slow >= 1 && slow <= 4, `${slow} steps in 1.2 s at 2 steps/s`);
  // The same episode finishes within a second at full speed (about 20 steps).
  await speed.selectOption('max');
  await page.waitForFunction(() => window.siamsWorld.state().done, null, { timeout: 1_000 });
  assert.equal((await worldState(page)).status, 'true');
  await page.getByTestId('world-policy-run').click();
  assert.deepEqual(errors, []);
  await page.close();
});

test('a lesson\'s link sets the page up afresh and sets the agent going', async () => {
  const { page, errors } = await openPage(browser);
  const lessons = page.getByTestId('lesson');
  assert.equal(await lessons.count(), 6);
  const spec = async () => (await worldState(page)).areas.find((a) => a.proposition === 'check_letter_left').spec;
  await page.getByTestId('lesson-link').filter({ hasText: 'area moved' }).click();
  await page.waitForFunction(() => window.siamsWorld.policyRunning() && window.siamsWorld.state().steps >= 2, null, { timeout: 30_000 });
  assert.equal(await page.getByTestId('formula-input').inputValue(), 'F check_letter_left');
  assert.deepEqual(await spec(), { kind: 'area', d: 3, theta_deg: -45, r_d: 1 });
  assert.equal(await page.getByTestId('world-policy-greedy').isChecked(), true);
  // The other link of the lesson: the spec it does not name is back at its default.
  await page.getByTestId('lesson-link').filter({ hasText: 'area in front' }).click();
  await page.waitForFunction(() => window.siamsWorld.state().areas
    .find((a) => a.proposition === 'check_letter_left').spec.d === 2.5, null, { timeout: SHOW_MS });
  assert.deepEqual(await spec(), { kind: 'area', d: 2.5, theta_deg: 0, r_d: 1 });
  await page.waitForFunction(() => window.siamsWorld.policyRunning(), null, { timeout: 30_000 });
  // The nav2 lesson: its shipped agent.
  await page.getByTestId('lesson-link').filter({ hasText: 'two places' }).click();
  await page.getByTestId('world-policy-about').filter({ hasText: /^Trained on: nav2, seed 1, 4\.0 M steps, curriculum level 6 of 6 \(passed\)\. Success on fresh specs: 0\.9\d\d over 1956 tasks/ })
    .waitFor({ timeout: 30_000 });
  // A training lesson fills the form.
  await page.getByTestId('world-policy-run').click();
  await page.getByTestId('lesson-link').filter({ hasText: 'without' }).click();
  await page.waitForFunction(() => document.querySelector('[data-testid="train-curriculum"]').value === 'none', null, { timeout: SHOW_MS });
  assert.equal(await page.getByTestId('train-test-every').inputValue(), '10');
  // What its link leaves out is at the page's default, not the earlier lesson's choice.
  assert.equal(await page.getByTestId('world-policy-greedy').isChecked(), false);
  assert.equal(await page.getByTestId('world-seed').inputValue(), '1');
  assert.equal(await page.getByTestId('link-note').isHidden(), true);
  // Every lesson's links are whole: nothing in them is refused.
  for (const href of await page.getByTestId('lesson-link').evaluateAll((as) => as.map((a) => a.getAttribute('href')))) {
    await page.evaluate((h) => { location.hash = h; }, href);
    await page.waitForTimeout(100);
    assert.equal(await page.getByTestId('link-note').isHidden(), true, `${href}: ${await page.getByTestId('link-note').textContent()}`);
  }
  assert.deepEqual(errors, []);
  await page.close();
});
