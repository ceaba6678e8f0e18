// The page's training speed, measured (not a test: `cargo xtask test` runs only *.test.mjs).
//
//   SIAMS_URL=http://127.0.0.1:8080/ node bench-page.mjs [--obs state|pixels] [--updates N]
//     [--envs E] [--steps S] [--minibatch M] [--epochs K] [--workers W] [--profile FILE.cpuprofile]
//
// Trains navigation scenario 1 with SIAMS in the page's worker on the CPU backend and prints
// one JSON line: the median environment steps per second (rollout and
// update, the panel's figure) over the updates after the first, which also pays for warm-up,
// and each update's rollout and PPO-update seconds.
// `--workers W` (1) splits each minibatch into W shards computed at once by the training
// worker and W − 1 helper workers (`ppo.shards`, web/shard-worker.js), each one thread as wasm
// has (`--max-helpers H` caps the helpers: with 0 the training worker computes the W shards
// in turn, which shows what the split itself costs). The native figure to compare with is `siams train --threads 1` with the same settings
// (its metrics.jsonl's `sps`).
//
// `--profile FILE` also samples the worker's CPU over the updates after the first and writes
// the DevTools profile to FILE (open it in Chromium's DevTools); the JSON line then lists the
// functions with the most self time. Run it with `node --experimental-websocket` (Node 20),
// on a build that keeps wasm names: the `page` profile strips them, so build with
// `CARGO_PROFILE_PAGE_STRIP=false` for this.

import { writeFileSync } from 'node:fs';
import { parseArgs } from 'node:util';

import { fillForm, launch, openPage, setTask, url, waitTrain } from './harness.mjs';
import { attachWorkerProfiler, selfTime } from './worker-profiler.mjs';

const { values: args } = parseArgs({
  options: {
    obs: { type: 'string', default: 'state' },
    updates: { type: 'string', default: '6' },
    envs: { type: 'string', default: '16' },
    steps: { type: 'string', default: '128' },
    minibatch: { type: 'string', default: '256' },
    epochs: { type: 'string', default: '4' },
    workers: { type: 'string', default: '1' },
    'max-helpers': { type: 'string' },
    profile: { type: 'string' },
  },
});
const updates = Number(args.updates);
/** The DevTools port `--profile` opens. */
const DEBUG_PORT = 9339;

const browser = await launch({
  extraArgs: args.profile ? [`--remote-debugging-port=${DEBUG_PORT}`] : [],
});
try {
  const { page, errors } = await openPage(browser);
  await setTask(page, 'F check_letter_left');
  await page.getByTestId('train-scenario').selectOption('nav1');
  await page.getByTestId('train-obs').selectOption(args.obs);
  await page.getByTestId('train-backend').selectOption('cpu');
  await fillForm(page, {
    'train-envs': args.envs,
    'train-steps': args.steps,
    'train-minibatch': args.minibatch,
    'train-epochs': args.epochs,
    'train-workers': args.workers,
    'train-test-every': 0,
  });
  if (args['max-helpers'] !== undefined) {
    await page.evaluate((n) => window.siamsTrain.setMaxHelpers(n), Number(args['max-helpers']));
  }
  const speeds = [];
  const phases = [];
  await page.getByTestId('train-start').click();
  const profiler = args.profile ? await attachWorkerProfiler(DEBUG_PORT, url) : null;
  let profile = null;
  let seen = 0;
  while (seen < updates) {
    await waitTrain(page, (s, n) => s.updates > n, seen, 30 * 60_000);
    const s = await page.evaluate(() => window.siamsTrain.state());
    if (profiler && speeds.length === 0) await profiler.start();
    seen = s.updates;
    speeds.push(s.last.sps);
    phases.push([s.last.rollout_seconds, s.last.update_seconds]);
  }
  if (profiler) {
    const samples = await profiler.stop();
    profiler.close();
    writeFileSync(args.profile, JSON.stringify(samples));
    profile = selfTime(samples, 30);
  }
  const later = speeds.slice(1).sort((a, b) => a - b);
  const median = later[Math.floor(later.length / 2)];
  const wasm = await page.evaluate(() => performance.getEntriesByType('resource')
    .filter((r) => r.name.endsWith('.wasm'))
    .map((r) => ({ transferred: r.transferSize, decoded: r.decodedBodySize }))[0]);
  console.log(JSON.stringify({
    bench: 'page_train',
    obs: args.obs,
    envs: Number(args.envs),
    steps: Number(args.steps),
    minibatch: Number(args.minibatch),
    epochs: Number(args.epochs),
    workers: Number(args.workers),
    helpers: (await page.evaluate(() => window.siamsTrain.state())).helpers,
    updates: seen,
    median_sps: Math.round(median),
    sps: speeds.map(Math.round),
    // Per update: [rollout, PPO update] wall-clock seconds.
    seconds: phases.map(([r, u]) => [Number(r.toFixed(2)), Number(u.toFixed(2))]),
    wasm,
    errors,
    ...(profile ? { profile } : {}),
  }));
} finally {
  await browser.close();
}
