// Playwright tests of the views that show an instruction at work (issue 11, part 2): the
// progression automaton, with the playground's and the world's current states highlighted, and the
// trace grid of the world's episode.

import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { after, before, test } from 'node:test';

import { SHOW_MS, launch, openPage, setTask } from './harness.mjs';

let browser;

before(async () => {
  browser = await launch();
});

after(async () => {
  await browser?.close();
});

/** The automaton's states as `{formula, classes}`. */
function states(page) {
  return page.getByTestId('automaton-state').evaluateAll((gs) => gs.map((g) => ({
    formula: g.dataset.formula,
    classes: [...g.classList].filter((c) => c === 'now' || c === 'agent' || c.startsWith('state-')),
  })));
}

/** The formula of the state marked `mark` ('now' or 'agent'), or null. */
async function marked(page, mark) {
  return (await states(page)).find((s) => s.classes.includes(mark))?.formula ?? null;
}

test('the automaton of F(a & F b) is drawn, and its current state follows the Step button', async () => {
  const { page, errors } = await openPage(browser);
  await page.getByTestId('formula-input').fill('F(a & F b)'); // no world's propositions: the world keeps its task
  await page.getByTestId('canonical').filter({ hasText: /^F\(a & F b\)$/ }).waitFor({ timeout: SHOW_MS });
  const drawn = await states(page);
  assert.deepEqual(drawn.map((s) => s.formula), ['F(a & F b)', 'F b', 'true']);
  assert.ok(drawn[0].classes.includes('state-start'));
  assert.ok(drawn[2].classes.includes('state-true'));
  const guards = await page.getByTestId('automaton-guard').locator('title').allTextContents();
  assert.equal(guards.length, await page.getByTestId('automaton-edge').count(), 'one guard per edge');
  assert.ok(guards.includes('a & !b') && guards.includes('a & b'), guards.join(' | '));
  assert.equal(await marked(page, 'now'), 'F(a & F b)');

  const step = async (props) => {
    for (const p of props) await page.locator(`[data-testid="prop-toggle"][data-prop="${p}"]`).check();
    await page.getByTestId('step').click();
  };
  await step(['a']);
  await page.waitForFunction(() => document.querySelector('[data-testid="automaton-state"].now')?.dataset.formula === 'F b');
  await step(['b']);
  await page.waitForFunction(() => document.querySelector('[data-testid="automaton-state"].now')?.dataset.formula === 'true');
  await page.getByTestId('reset').click();
  assert.equal(await marked(page, 'now'), 'F(a & F b)');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the world\'s state moves through the automaton as the agent does', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F(reach_redbox & F check_letter_left)');
  await page.waitForFunction(() => document.querySelector('[data-testid="automaton-state"].agent'));
  assert.equal(await marked(page, 'agent'), 'F(reach_redbox & F check_letter_left)');
  // The scripted autopilot walks to the next symbol: the red box, then the left letter.
  await page.evaluate(() => {
    const autopilot = document.querySelector('[data-testid="world-autopilot"]');
    for (let i = 0; i < 400 && window.siamsWorld.state().formula !== 'F check_letter_left'; i += 1) autopilot.click();
  });
  await page.waitForFunction(() => document.querySelector('[data-testid="automaton-state"].agent')?.dataset.formula === 'F check_letter_left');
  assert.equal(await marked(page, 'now'), 'F(reach_redbox & F check_letter_left)', 'the playground stays');
  assert.deepEqual(errors, []);
  await page.close();
});

test('an automaton too big to draw is a note, and the page goes on', async () => {
  const { page, errors } = await openPage(browser);
  const wide = Array.from({ length: 9 }, (_, i) => `F p${i}`).join(' & ');
  await page.getByTestId('formula-input').fill(wide);
  const note = page.getByTestId('automaton-note');
  await note.filter({ hasText: '9 propositions' }).waitFor({ timeout: SHOW_MS });
  assert.equal(await page.getByTestId('automaton-state').count(), 0);
  await page.getByTestId('formula-input').fill('F a');
  await page.getByTestId('automaton-state').first().waitFor({ timeout: SHOW_MS });
  assert.equal(await note.isHidden(), true);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the trace grid shows each part of the task over the episode\'s steps', async () => {
  const { page, errors } = await openPage(browser);
  const task = '!check_letter_left U reach_redbox';
  await setTask(page, task);
  let trace = (await page.evaluate(() => window.siamsWorld.state())).trace;
  assert.deepEqual(trace.rows, ['check_letter_left', 'reach_redbox', '!check_letter_left', task]);
  assert.equal(trace.steps, 0);
  // The autopilot walks to the red box: the task turns true from step 0 on, and each
  // proposition's cell at a step says whether it held then.
  const end = await page.evaluate(() => {
    const autopilot = document.querySelector('[data-testid="world-autopilot"]');
    for (let i = 0; i < 400 && !window.siamsWorld.state().done; i += 1) autopilot.click();
    return window.siamsWorld.state();
  });
  trace = end.trace;
  assert.equal(end.status, 'true');
  assert.equal(trace.steps, end.steps);
  const row = (text) => trace.cells[trace.rows.indexOf(text)];
  assert.equal(row(task)[0], 'T');
  assert.equal(row('reach_redbox').at(-1), end.symbols.includes('reach_redbox') ? 'T' : 'F');
  assert.ok(!row('check_letter_left').includes('T'), 'the letter was avoided');
  assert.match(await page.getByTestId('world-trace-note').textContent(), new RegExp(`^${end.steps} steps`));
  const drawn = await page.getByTestId('world-trace').evaluate((c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const seen = new Set();
    for (let i = 0; i < d.length; i += 4) seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    return seen.has(0x277f39) && seen.has(0xc92a2a);
  });
  assert.ok(drawn, 'true and false cells are drawn');
  // A reset starts an empty trace.
  await page.getByTestId('world-reset').click();
  assert.equal((await page.evaluate(() => window.siamsWorld.state())).trace.steps, 0);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a copied link restores the formula, the world and the training form', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F(check_letter_left_2 & F reach_bluebox)');
  assert.equal((await page.evaluate(() => window.siamsWorld.state())).scenario, 'nav2');
  const seed = page.getByTestId('world-seed');
  await seed.fill('7');
  await seed.press('Enter');
  const d = page.getByTestId('spec-check_letter_left_2-d');
  await d.fill('3.25');
  await d.press('Enter');
  await page.getByTestId('world-policy-speed').selectOption('fast');
  await page.getByTestId('world-policy-greedy').check();
  await page.getByTestId('train-envs').fill('8');
  await page.getByTestId('train-lr').fill('0.001');
  await page.getByTestId('train-method').selectOption('care');
  await page.getByTestId('copy-link').click();
  const link = await page.getByTestId('share-text').inputValue();
  assert.match(link, /#f=F\(check_letter_left_2%20%26%20F%20reach_bluebox\)&s=nav2&seed=7&speed=fast&greedy=1&/);
  assert.match(link, /&spec\.check_letter_left_2=3\.25%2C0%2C1&/);
  assert.match(link, /&spec\.reach_bluebox=1\.35&/, 'specs are written as short as they read back');
  assert.match(link, /&train\.method=care&train\.envs=8&train\.lr=0\.001$/, 'the form: only what differs from its defaults');
  const before = await page.evaluate(() => window.siamsWorld.state());
  await page.close();

  const restored = await browser.newPage();
  restored.on('pageerror', (e) => errors.push(e.message));
  await restored.addInitScript(() => { window.siamsAutoplay = false; });
  await restored.goto(link);
  await restored.waitForFunction(() => window.siamsReady === true, null, { timeout: 60_000 });
  const after = await restored.evaluate(() => window.siamsWorld.state());
  assert.equal(await restored.getByTestId('formula-input').inputValue(), 'F(check_letter_left_2 & F reach_bluebox)');
  assert.equal(after.scenario, 'nav2');
  assert.equal(after.seed, 7);
  assert.deepEqual(after.areas.map((a) => a.spec), before.areas.map((a) => a.spec));
  assert.deepEqual(after.agent, before.agent, 'the same start');
  assert.equal(await restored.getByTestId('world-policy-speed').inputValue(), 'fast');
  assert.equal(await restored.getByTestId('world-policy-greedy').isChecked(), true);
  assert.equal(await restored.getByTestId('train-envs').inputValue(), '8');
  assert.equal(await restored.getByTestId('train-lr').inputValue(), '0.001');
  assert.equal(await restored.getByTestId('train-method').inputValue(), 'care');
  assert.equal(await restored.getByTestId('link-note').isHidden(), true);
  assert.deepEqual(errors, []);
  await restored.close();
});

test('a link with bad fields names each, and the rest is restored', async () => {
  const hash = `#f=${encodeURIComponent('F check_letter_left')}&s=moon&seed=abc&spec.check_letter_left=9,0,1`
    + '&spec.check_letter_right=3.5,10,1&train.envs=2.5&train.method=dqn&colour=blue';
  const { page, errors } = await openPage(browser, { hash });
  const note = await page.getByTestId('link-note').textContent();
  for (const part of [
    's = "moon" is not a scenario',
    'seed = "abc" is not a whole number',
    'spec.check_letter_left = 9,0,1: ',
    'd = 9 is outside [1, 4]',
    'train.envs: Environments: "2.5" is not a whole number',
    'train.method = "dqn" is not one of siams, care, naive, soft_module',
    '"colour" is not a field of a siams link',
  ]) assert.ok(note.includes(part), `${part} in: ${note}`);
  const state = await page.evaluate(() => window.siamsWorld.state());
  assert.equal(state.task, 'F check_letter_left');
  assert.equal(state.areas.find((a) => a.proposition === 'check_letter_right').spec.d, 3.5);
  assert.equal(await page.getByTestId('train-envs').inputValue(), '16', 'the default stays');
  assert.deepEqual(errors, []);
  await page.close();
});

test('copy as command gives the siams eval and env render lines of the world shown', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F check_letter_left');
  const d = page.getByTestId('spec-check_letter_left-d');
  await d.fill('3');
  await d.press('Enter');
  await page.getByTestId('copy-command').click();
  const [evalLine, renderLine] = (await page.getByTestId('share-text').inputValue()).split('\n');
  const specs = '--spec reach_bluebox=1.35 --spec reach_redbox=1.35 --spec check_letter_left=3,0,1 --spec check_letter_right=2.5,0,1';
  assert.equal(evalLine, `siams eval --checkpoint web/policies/nav1.bin --tasks 'F check_letter_left' ${specs} --episodes 100 --seed 1`);
  assert.equal(renderLine, `siams env render --scenario nav1 --seed 1 --formula 'F check_letter_left' ${specs} --view top --out world.png`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the specs download as the JSON file the CLI reads with --specs', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F check_letter_left');
  const d = page.getByTestId('spec-check_letter_left-d');
  await d.fill('3');
  await d.press('Enter');
  const [download] = await Promise.all([
    page.waitForEvent('download', { timeout: SHOW_MS }),
    page.getByTestId('world-specs-download').click(),
  ]);
  assert.equal(download.suggestedFilename(), 'siams-specs-nav1.json');
  const file = JSON.parse(readFileSync(await download.path(), 'utf8'));
  assert.equal(file.scenario, 'nav1');
  assert.deepEqual(file.specs.check_letter_left, { kind: 'area', d: 3, theta_deg: 0, r_d: 1 });
  assert.deepEqual(file.specs.reach_redbox.kind, 'reach');
  assert.deepEqual(errors, []);
  await page.close();
});
