// Playwright tests of the training panel (web/train.js, the worker web/train-worker.js over
// crates/web's Training API): training produces metric updates and growing charts, pausing
// stops them, a saved checkpoint loads (a corrupt one is refused and the run stays), the world
// view's policy acts while an area is dragged — on the CPU fallback and on WebGPU.

import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { after, before, test } from 'node:test';

import {
  SHOW_MS, SMALL, TRAIN_MS, canvasDigest, colours, dragArea, fillForm, launch, loadCheckpoint, openPage, saveCheckpoint,
  setTask, trainState, waitTrain,
} from './harness.mjs';

let browser;

before(async () => {
  browser = await launch();
});

after(async () => {
  await browser?.close();
});

test('CPU fallback: training updates the charts, pauses, saves and loads, and drives the world', async () => {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F check_letter_left');
  await fillForm(page, SMALL);
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s) => s.points >= 1 && !s.chartsPending);
  const firstChart = await canvasDigest(page, 'train-chart-return');
  const first = await trainState(page);
  assert.equal(first.backend.kind, 'cpu');
  assert.match(await page.getByTestId('train-backend-label').textContent(), /CPU/);
  // Without --enable-unsafe-webgpu there is no adapter: the reason is shown.
  assert.match(await page.getByTestId('train-backend-reason').textContent(), /WebGPU/);
  // The charts are drawn at the next frame (at most four times a second).
  await waitTrain(page, (s) => s.points >= 4 && s.tests >= 1 && !s.chartsPending);
  assert.notEqual(await canvasDigest(page, 'train-chart-return'), firstChart, 'the chart grows');
  assert.ok((await colours(page, 'train-heatmap')) > 2, 'a test column is drawn');
  assert.ok(Number(await page.getByTestId('train-updates').textContent()) >= 4);
  assert.equal(await page.getByTestId('train-level').textContent(), '1 of 4');

  // Pause: no update arrives afterwards.
  await page.getByTestId('train-pause').click();
  await waitTrain(page, (s) => !s.running, null, 60_000);
  const paused = await trainState(page);
  await page.waitForTimeout(1500);
  assert.equal((await trainState(page)).updatesSeen, paused.updatesSeen);
  assert.match(await page.getByTestId('train-status').textContent(), /paused/);

  // The world view has the latest policy; it keeps acting while an area is dragged.
  await page.getByTestId('world-policy').filter({ hasText: 'siams on state' }).waitFor({ timeout: SHOW_MS });
  await page.getByTestId('world-policy-run').click();
  await page.waitForFunction(() => window.siamsWorld.state().steps >= 3, null, { timeout: SHOW_MS });
  await dragArea(page, 'check_letter_left', [2.5, 6]);
  const afterDrag = await page.evaluate(() => window.siamsWorld.state());
  await page.waitForFunction(
    (n) => window.siamsWorld.state().steps > n || window.siamsWorld.state().done,
    afterDrag.steps,
    { timeout: SHOW_MS },
  );
  assert.ok(await page.evaluate(() => window.siamsWorld.policyRunning()));
  await page.getByTestId('world-policy-run').click();

  // Save, reset, load: the run comes back with its updates and its tests.
  const path = await saveCheckpoint(page);
  await page.getByTestId('train-reset').click();
  assert.equal((await trainState(page)).updates, 0);
  await loadCheckpoint(page, path);
  await waitTrain(page, (s, n) => s.updates === n, paused.updates, 60_000);
  const loaded = await trainState(page);
  assert.equal(loaded.tests, paused.tests);
  assert.equal(loaded.config.ppo.envs, 4);
  assert.equal(await page.getByTestId('train-envs').inputValue(), '4');

  assert.equal(await page.getByTestId('train-error').isVisible(), false);

  // A file that is not a checkpoint is refused, and the loaded run stays.
  await page.getByTestId('train-load').setInputFiles({
    name: 'notes.bin',
    mimeType: 'application/octet-stream',
    buffer: Buffer.from('these are not the weights you are looking for'),
  });
  const error = page.getByTestId('train-error');
  await error.filter({ hasText: 'notes.bin did not load' }).waitFor({ timeout: 60_000 });
  assert.match(await error.textContent(), /checkpoint/);
  assert.equal((await trainState(page)).updates, paused.updates);

  // Resuming continues from the loaded update.
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s, n) => s.updates > n, paused.updates);
  await page.getByTestId('train-pause').click();
  await waitTrain(page, (s) => !s.running, null, 60_000);
  assert.deepEqual(errors, []);
  await page.close();
});

test('WebGPU: a software adapter is passed over unless asked for; asked for, the worker trains on it and saves', async () => {
  const gpu = await launch({ webgpu: true });
  try {
    const { page, errors } = await openPage(gpu);
    await fillForm(page, { ...SMALL, 'train-envs': 2, 'train-steps': 16, 'train-minibatch': 32, 'train-epochs': 1, 'train-test-every': 0 });
    // The adapter here is SwiftShader's: "WebGPU if available" passes it over for the CPU, and
    // says so.
    await page.getByTestId('train-start').click();
    await waitTrain(page, (s) => s.points >= 1);
    assert.equal((await trainState(page)).backend.kind, 'cpu');
    assert.match(await page.getByTestId('train-backend-reason').textContent(), /software one \(google swiftshader\)/);
    await page.getByTestId('train-pause').click();
    await waitTrain(page, (s) => !s.running, null, 60_000);
    await page.getByTestId('train-reset').click();
    // Asked for by name, WebGPU takes it.
    await page.getByTestId('train-backend').selectOption('webgpu');
    await page.getByTestId('train-start').click();
    await waitTrain(page, (s) => s.points >= 2);
    const s = await trainState(page);
    assert.equal(s.backend.kind, 'webgpu', JSON.stringify(s.backend));
    assert.match(await page.getByTestId('train-backend-label').textContent(), /^WebGPU/);
    assert.ok(Number.isFinite(s.last.policy_loss));
    await page.getByTestId('train-pause').click();
    await waitTrain(page, (st) => !st.running);
    // The checkpoint's reads are asynchronous, so a WebGPU run saves too.
    await saveCheckpoint(page);
    assert.equal(await page.getByTestId('train-error').isVisible(), false);
    assert.deepEqual(errors, []);
    await page.close();
  } finally {
    await gpu.close();
  }
});

/**
 * A 3-update CPU run with 2 shards a minibatch, with at most `maxHelpers` helper workers (unset:
 * the worker's limit); `breakHelpers` (optional) is `'start'` or a number n: the training
 * worker's helper workers then fail to start, or the helper fails at its n-th shard.
 *
 * @returns {Promise<{state, label, reason, bytes}>} the panel's state, backend label and reason
 *   at the end, and the checkpoint's bytes.
 */
async function twoShardRun(maxHelpers, breakHelpers) {
  const { page, errors } = await openPage(browser);
  await page.evaluate((n) => window.siamsTrain.setMaxHelpers(n), maxHelpers);
  if (breakHelpers !== undefined) await page.evaluate(breakHelperWorkers, breakHelpers);
  await fillForm(page, { ...SMALL, 'train-workers': 2, 'train-test-every': 0, 'train-total': 3 * 4 * 32 });
  await page.getByTestId('train-backend').selectOption('cpu');
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s) => s.updates === 3 && !s.running, null, TRAIN_MS);
  const state = await trainState(page);
  const label = await page.getByTestId('train-backend-label').textContent();
  const reason = await page.getByTestId('train-backend-reason').textContent();
  // The download goes when its page does.
  const bytes = readFileSync(await saveCheckpoint(page));
  assert.deepEqual(errors, []);
  await page.close();
  return { state, label, reason, bytes };
}

/**
 * Runs in the page: from now on the training worker (web/train-worker.js) starts with a module
 * that replaces its `Worker`, so that its helper workers fail — to load (`how === 'start'`: a
 * script that is not there), or at their `how`-th shard (the helper is stopped and an error
 * event raised, as when a browser kills a worker).
 */
function breakHelperWorkers(how) {
  const patch = `
    const Real = self.Worker;
    const how = ${JSON.stringify(how)};
    self.Worker = class extends Real {
      constructor(url, options) {
        if (how === 'start') {
          super(new URL('./no-such-shard-worker.js', url), options);
          return;
        }
        super(url, options);
        let shards = 0;
        const post = this.postMessage.bind(this);
        this.postMessage = (message, transfer) => {
          if (message.type === 'compute' && ++shards === how) {
            this.terminate();
            this.dispatchEvent(new ErrorEvent('error', { message: 'stopped by the test' }));
            return;
          }
          post(message, transfer);
        };
      }
    };`;
  const module = (text) => URL.createObjectURL(new Blob([text], { type: 'text/javascript' }));
  const patchUrl = module(patch);
  const Real = window.Worker;
  window.Worker = class extends Real {
    constructor(url, options) {
      const href = String(url);
      // Static imports run in order: the patch, then the training worker itself.
      if (href.endsWith('/train-worker.js')) {
        super(module(`import ${JSON.stringify(patchUrl)};\nimport ${JSON.stringify(href)};`), options);
      } else {
        super(url, options);
      }
    }
  };
}

test('CPU workers: a run whose minibatches are shared with a helper worker trains as the training worker alone does, and resumes with it', async () => {
  // The same 3-update run with 2 shards a minibatch: once with a helper worker (its own wasm
  // instance), once with none (the training worker computes both shards in turn).
  const helped = await twoShardRun(undefined);
  const alone = await twoShardRun(0);
  assert.equal(helped.state.config.ppo.shards, 2);
  assert.equal(helped.state.helpers, 1, 'one helper worker');
  assert.match(helped.label, /2 workers, 2 shards/);
  assert.equal(alone.state.helpers, 0, 'no helper worker');
  assert.match(alone.label, /1 worker, 2 shards/);
  assert.ok(helped.bytes.equals(alone.bytes), 'the two runs end in the same checkpoint, byte for byte');

  // A loaded checkpoint of a 2-shard run gets its helper again and trains on.
  const { page, errors } = await openPage(browser);
  await page.getByTestId('train-backend').selectOption('cpu');
  await loadCheckpoint(page, { name: 'two-shards.bin', mimeType: 'application/octet-stream', buffer: alone.bytes });
  await waitTrain(page, (s) => s.updates === 3 && s.helpers === 1, null, TRAIN_MS);
  assert.equal(await page.getByTestId('train-workers').inputValue(), '2');
  await fillForm(page, { 'train-total': 5 * 4 * 32 });
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s) => s.updates === 5 && !s.running, null, TRAIN_MS);
  assert.deepEqual(errors, []);
  await page.close();
});

test('CPU workers: a helper worker that fails to start, or fails mid-run, leaves its shards to the training worker, which says so and trains to the same checkpoint', async () => {
  const alone = await twoShardRun(0);
  const unstarted = await twoShardRun(undefined, 'start');
  const stopped = await twoShardRun(undefined, 3);
  for (const [name, run, why] of [['unstarted', unstarted, /a helper worker failed/], ['stopped', stopped, /stopped by the test/]]) {
    assert.equal(run.state.helpers, 0, `${name}: no helper worker left`);
    assert.match(run.label, /1 worker, 2 shards/, name);
    assert.match(run.reason, /no helper workers/, name);
    assert.match(run.reason, why, name);
    assert.ok(run.bytes.equals(alone.bytes), `${name}: the checkpoint of the training worker alone, byte for byte`);
  }
});

test('the CPU workers field defaults to one per core (at most 4) for pixels and to 1 for state, and keeps a typed value', async () => {
  const { page, errors } = await openPage(browser);
  const field = page.getByTestId('train-workers');
  const cores = await page.evaluate(() => Math.max(1, Math.min(navigator.hardwareConcurrency || 1, 4)));
  assert.equal(await field.inputValue(), '1');
  await page.getByTestId('train-obs').selectOption('pixels');
  assert.equal(await field.inputValue(), String(cores));
  await page.getByTestId('train-obs').selectOption('state');
  assert.equal(await field.inputValue(), '1');
  await field.fill('3');
  await page.getByTestId('train-obs').selectOption('pixels');
  assert.equal(await field.inputValue(), '3', 'a value typed in stays');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the form\'s defaults are crates/web\'s: every field shows the run Rust describes for the scenario, and follows it; a typed value stays', async () => {
  const { page, errors } = await openPage(browser);
  const formAndRust = () => page.evaluate(() => ({
    form: window.siamsTrain.formConfig(),
    rust: window.wasmBindings.train_form_defaults(document.getElementById('train-scenario').value),
    entropy: document.getElementById('train-entropy').placeholder,
  }));
  const budgets = new Set();
  for (const scenario of ['nav1', 'nav2', 'arm', 'nav1']) {
    await page.getByTestId('train-scenario').selectOption(scenario);
    const { form, rust, entropy } = await formAndRust();
    assert.equal(rust.ok, true, JSON.stringify(rust));
    const want = rust.config;
    assert.equal(form.scenario, scenario);
    for (const key of ['seed', 'method', 'curriculum', 'obs', 'total_steps']) {
      assert.deepEqual(form[key], want[key], `${scenario}: ${key}`);
    }
    for (const key of ['envs', 'steps', 'lr', 'epochs', 'minibatch_size']) {
      assert.deepEqual(form.ppo[key], want.ppo[key], `${scenario}: ppo.${key}`);
    }
    for (const key of ['every_updates', 'episodes_per_task']) {
      assert.deepEqual(form.test[key], want.test[key], `${scenario}: test.${key}`);
    }
    if (scenario === 'arm') assert.equal(form.gaussian_std, want.gaussian_std);
    // The entropy bonus stays the scenario's (the field empty), which the field shows.
    assert.equal(form.ppo.entropy_coef, undefined);
    assert.match(entropy, /^default: [0-9.e-]+$/);
    const shown = Number(entropy.slice('default: '.length));
    assert.equal(Math.fround(shown), Math.fround(want.ppo.entropy_coef), entropy);
    assert.ok(entropy.length <= 'default: 0.001'.length, `the shortest decimal: ${entropy}`);
    budgets.add(form.total_steps);
  }
  assert.equal(budgets.size, 3, 'each scenario\'s own budget');
  await page.getByTestId('train-envs').fill('7');
  await page.getByTestId('train-scenario').selectOption('arm');
  assert.equal((await formAndRust()).form.ppo.envs, 7, 'a typed value stays');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the page shows what crates/web exports: a scenario label, a method label and a form default changed in the export change the page', async () => {
  // Trunk publishes the wasm exports as window.wasmBindings; this wraps them as they arrive,
  // changing two facts the page must take from Rust and nowhere else.
  const init = () => {
    let wrapped;
    Object.defineProperty(window, 'wasmBindings', {
      configurable: true,
      get: () => wrapped,
      set: (exports) => {
        wrapped = {
          ...exports,
          scenarios: () => exports.scenarios().map((s) => ({ ...s, label: `${s.label}, as changed` })),
          train_form_fields: () => exports.train_form_fields().map((f) => (f.control !== 'train-method' ? f : {
            ...f,
            value: { ...f.value, options: f.value.options.map((o) => ({ ...o, label: `${o.label}, as changed` })) },
          })),
          train_form_defaults: (scenario) => {
            const made = exports.train_form_defaults(scenario);
            if (made.ok) made.config.ppo.envs = 13;
            return made;
          },
        };
      },
    });
  };
  const { page, errors } = await openPage(browser, { init });
  const shown = await page.evaluate(() => ({
    rust: window.wasmBindings.scenarios(),
    world: [...document.getElementById('world-scenario').options].map((o) => [o.value, o.text]),
    train: [...document.getElementById('train-scenario').options].map((o) => [o.value, o.text]),
    methods: window.wasmBindings.train_form_fields().find((f) => f.control === 'train-method').value.options,
    methodSelect: [...document.getElementById('train-method').options].map((o) => [o.value, o.text]),
  }));
  const want = shown.rust.map((s) => [s.name, s.label]);
  assert.deepEqual(want.map(([name]) => name), ['nav1', 'nav2', 'arm']);
  assert.ok(want.every(([, label]) => label.endsWith(', as changed')));
  assert.deepEqual(shown.world, want, 'the world\'s select');
  assert.deepEqual(shown.train, want, 'the training panel\'s select');
  assert.deepEqual(shown.methodSelect, shown.methods.map((o) => [o.value, o.label]), 'the method select');
  assert.deepEqual(shown.methods.map((o) => o.value), ['siams', 'care', 'naive', 'soft_module']);
  assert.ok(shown.methods.every((o) => o.label.endsWith(', as changed')));
  assert.equal(await page.getByTestId('train-envs').inputValue(), '13');
  await page.getByTestId('train-scenario').selectOption('arm');
  assert.equal(await page.getByTestId('train-envs').inputValue(), '13', 'and for every scenario');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the arm\'s σ select applies to the arm only, and a run takes LTL2Action\'s bounded head from it', async () => {
  const { page, errors } = await openPage(browser);
  const sigma = page.getByTestId('train-gaussian-std');
  for (const room of ['nav1', 'nav2']) {
    await page.getByTestId('train-scenario').selectOption(room);
    assert.equal(await sigma.isDisabled(), true, `${room}: the rooms' actions are discrete, no σ`);
  }
  await page.getByTestId('train-scenario').selectOption('arm');
  assert.equal(await sigma.isDisabled(), false);
  assert.equal(await sigma.inputValue(), 'state_independent', 'the default head');
  await sigma.selectOption('bounded');
  await fillForm(page, SMALL);
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s) => s.updates >= 1);
  const { config } = await trainState(page);
  assert.equal(config.scenario, 'arm');
  assert.equal(config.gaussian_std, 'bounded');
  assert.equal(await sigma.isDisabled(), true, 'a run\'s head is fixed');
  await page.getByTestId('train-pause').click();
  await waitTrain(page, (s) => !s.running, null, 60_000);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the charts are drawn every n-th update when asked, and the choice can change mid-run', async () => {
  const { page, errors } = await openPage(browser);
  await fillForm(page, { ...SMALL, 'train-test-every': 0 });
  await page.getByTestId('train-draw-every').selectOption('25');
  await waitTrain(page, (s) => !s.chartsPending);
  const blank = await canvasDigest(page, 'train-chart-return');
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s) => s.updates >= 12);
  assert.equal(await page.getByTestId('train-draw-every').isDisabled(), false);
  assert.equal(await canvasDigest(page, 'train-chart-return'), blank, 'not drawn before update 25');
  await page.getByTestId('train-draw-every').selectOption('1');
  const until = Date.now() + 60_000;
  while ((await canvasDigest(page, 'train-chart-return')) === blank && Date.now() < until) await page.waitForTimeout(200);
  assert.notEqual(await canvasDigest(page, 'train-chart-return'), blank, 'drawn once every update is asked for');
  await page.getByTestId('train-pause').click();
  await waitTrain(page, (s) => !s.running, null, 60_000);
  assert.deepEqual(errors, []);
  await page.close();
});

test('nav2\'s 1,956 tasks are drawn in bands per level, with a readout per band', async () => {
  const { page, errors } = await openPage(browser);
  await page.getByTestId('train-scenario').selectOption('nav2');
  await fillForm(page, { ...SMALL, 'train-test-every': 1, 'train-test-episodes': 1 });
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s) => s.tests >= 1);
  await page.getByTestId('train-pause').click();
  await waitTrain(page, (s) => !s.running && !s.chartsPending, null, 60_000);
  const note = await page.getByTestId('train-heat-sample').textContent();
  assert.match(note, /fresh sample of 24 tasks per level/);
  const bands = Number(/1956 tasks in (\d+) bands/.exec(note)?.[1]);
  assert.ok(bands >= 6 && bands <= 60, note);
  // The first band: level-1 tasks, of which the test sampled some.
  const heat = page.getByTestId('train-heatmap');
  await heat.scrollIntoViewIfNeeded();
  const box = await heat.boundingBox();
  const size = await heat.evaluate((c) => [c.width, c.height]);
  // Down the first column: single tasks of level 1 first, then bands.
  const readouts = [];
  for (let y = 5; y < 60; y += 3) {
    await page.mouse.move(box.x + (60 / size[0]) * box.width, box.y + (y / size[1]) * box.height);
    readouts.push(await page.getByTestId('train-heat-hover').textContent());
  }
  assert.match(readouts[0], /^F reach_bluebox \(level 1\), test at update \d+: /);
  assert.ok(readouts.some((r) => /^\d+ tasks of level 2 \(.+ … .+\), test at update \d+: /.test(r)), readouts.join('\n'));
  assert.ok((await colours(page, 'train-heatmap')) > 2, 'tested bands are drawn');
  assert.deepEqual(errors, []);
  await page.close();
});

test('while a file loads, Start waits for it (it would reach the run being replaced)', async () => {
  const { page, errors } = await openPage(browser);
  await fillForm(page, { ...SMALL, 'train-test-every': 0 });
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s) => s.updates >= 2);
  await page.getByTestId('train-pause').click();
  await waitTrain(page, (s) => !s.running, null, 60_000);
  const path = await saveCheckpoint(page);
  await loadCheckpoint(page, path);
  // Until the file has read, Start and Load are off; then the loaded run resumes.
  const [disabled, loading] = await page.evaluate(() => [
    document.querySelector('[data-testid="train-start"]').disabled,
    window.siamsTrain.state().loading,
  ]);
  assert.ok(!loading || disabled, 'Start is off while the file loads');
  await page.getByTestId('train-status').filter({ hasText: /^ready \(/ }).waitFor({ timeout: 60_000 });
  assert.equal(await page.getByTestId('train-start').isDisabled(), false);
  const loaded = (await trainState(page)).updates;
  await page.getByTestId('train-start').click();
  await waitTrain(page, (s, n) => s.updates > n, loaded);
  await page.getByTestId('train-pause').click();
  await waitTrain(page, (s) => !s.running, null, 60_000);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a chart of 200,000 updates draws, its line at most four vertices a pixel column that keep each column\'s extremes', async () => {
  const { page, errors } = await openPage(browser);
  const r = await page.evaluate(async () => {
    const { decimateLine, drawLines } = await import(new URL('web/chart.js', location.href).href);
    // A noisy series with one spike: what a long run's episode returns look like.
    let seed = 7;
    const noise = () => ((seed = (seed * 1103515245 + 12345) % 2 ** 31) / 2 ** 31);
    const points = Array.from({ length: 200_000 }, (_, i) => [i, i === 123_457 ? 50 : noise()]);
    const canvas = document.createElement('canvas');
    canvas.width = 400;
    canvas.height = 120;
    drawLines(canvas, [{ points, colour: '#000' }, { points: points.filter((_, i) => i % 5 === 0), colour: '#f00', dots: true }]);
    const px = (x) => (x / 200_000) * 300;
    const py = (y) => 100 - 2 * y;
    const line = decimateLine(points, px, py);
    // Per column: the extremes of all points against those of the decimated line.
    const columns = new Map();
    for (const [x, y] of points) {
      const c = Math.floor(px(x));
      const [lo, hi] = columns.get(c) ?? [Infinity, -Infinity];
      columns.set(c, [Math.min(lo, py(y)), Math.max(hi, py(y))]);
    }
    const kept = new Map();
    for (const [x, y] of line) {
      const c = Math.floor(x);
      const [lo, hi] = kept.get(c) ?? [Infinity, -Infinity];
      kept.set(c, [Math.min(lo, y), Math.max(hi, y)]);
    }
    const sameExtremes = [...columns].every(([c, e]) => kept.get(c)?.[0] === e[0] && kept.get(c)?.[1] === e[1]);
    const increasing = line.every((p, i) => i === 0 || p[0] >= line[i - 1][0]);
    return {
      vertices: line.length, columns: columns.size, sameExtremes, increasing,
      ends: line[0][0] === px(0) && line[0][1] === py(points[0][1])
        && line[line.length - 1][0] === px(199_999) && line[line.length - 1][1] === py(points[199_999][1]),
      spike: line.some(([, y]) => y === py(50)),
    };
  });
  assert.ok(r.vertices <= 4 * r.columns, `${r.vertices} vertices for ${r.columns} columns`);
  assert.ok(r.sameExtremes, 'every column keeps its lowest and highest point');
  assert.ok(r.increasing, 'the vertices stay in the order of the points');
  assert.ok(r.spike, 'a one-update spike is drawn');
  assert.ok(r.ends, 'the line starts at the first point and ends at the last');
  assert.deepEqual(errors, []);
  await page.close();
});
