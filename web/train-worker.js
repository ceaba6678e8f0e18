// The training worker: runs the wasm `Training` API (crates/web/src/worker.rs) off the page's
// main thread, so training never blocks drawing or dragging.
//
// Its messages, in from the page (create, resume, run, pause, save, budget) and out to it
// (ready, running, paused, update, policy, checkpoint, error, panic), are defined in
// protocol.js, with those it exchanges with its helper workers.
//
// The page builds with stable file names (Trunk.toml: filehash = false), so the worker imports
// the same wasm module as the page.
//
// A CPU run whose config has `ppo.shards` S > 1 gets S − 1 helper workers (web/shard-worker.js,
// at most `maxHelpers`): the trainer hands them each minibatch's shards 1.. and adds their
// gradients in order, so the run's numbers are those it would have without them.

import init, { Training, memory_bytes as memoryBytes } from '../siams-web.js';
import { FROM_HELPER, TO_TRAINER, fromTrainer, toHelper } from './protocol.js';

/** The most helper workers a run gets unless the message says otherwise. */
const MAX_HELPERS = 15;

/** Every this many updates (and after every test) the world view gets the latest policy… */
const POLICY_EVERY = 5;

/**
 * …but at most this often (ms), and always when a run stops: each one is a checkpoint made
 * here and read on the page's main thread, which a fast run (25 updates a second on `state`)
 * would otherwise keep busy.
 */
const POLICY_MIN_INTERVAL_MS = 1000;

// A Rust panic in the worker reaches the page's banner through a message.
self.siamsReportPanic = (message) => self.postMessage(fromTrainer.panic(message));
// For the browser tests and the curious: the worker's wasm memory in bytes.
self.siamsMemoryBytes = memoryBytes;

const started = init({ module_or_path: new URL('../siams-web_bg.wasm', import.meta.url) });
let training = null;
let running = false;
let saveAfterStep = false;
let budgetAfterStep = null;

/**
 * Sends the page `message`, handing it the buffers in `transfer`.
 *
 * @param {import('./protocol.js').FromTrainer} message
 * @param {Transferable[]} [transfer]
 */
function post(message, transfer = []) {
  self.postMessage(message, transfer);
}

/** Tells the page what went wrong. */
function fail(message) {
  post(fromTrainer.error(message));
}

/** The checkpoint's bytes, or null after posting the error. */
async function checkpointBytes() {
  const bytes = await training.checkpoint();
  if (bytes instanceof Uint8Array) return bytes;
  fail(bytes.error.message);
  return null;
}

/** When the world view was last sent a policy (performance.now()). */
let policySentAt = -Infinity;

/** Sends the world view the run's policy now. */
async function sendPolicy() {
  policySentAt = performance.now();
  const bytes = await checkpointBytes();
  if (bytes) post(fromTrainer.policy(bytes), [bytes.buffer]);
}

/** Sends the page a checkpoint it asked for. */
async function save() {
  const bytes = await checkpointBytes();
  if (bytes) post(fromTrainer.checkpoint(bytes), [bytes.buffer]);
}

/**
 * A helper worker and its requests awaiting an answer.
 *
 * @typedef {{worker: Worker, pending: Map<number, {resolve: (bytes: Uint8Array) => void,
 *   reject: (error: Error) => void}>}} Helper
 */

/** @type {Helper[]} The current run's helper workers. */
let helpers = [];
let nextRequest = 0;

/** Ends the run's helper workers; their pending requests fail with `reason`. */
function stopHelpers(reason = 'the run was replaced') {
  for (const helper of helpers) {
    helper.worker.terminate();
    for (const { reject } of helper.pending.values()) reject(new Error(reason));
  }
  helpers = [];
}

/**
 * A helper worker for the run `config` (JSON).
 *
 * @param {string} config
 * @returns {{helper: Helper, ready: Promise<Helper>}} the helper, and a promise that resolves
 *   to it once it has built its policy.
 */
function startHelper(config) {
  const worker = new Worker(new URL('./shard-worker.js', import.meta.url), { type: 'module' });
  /** @type {Helper} */
  const helper = { worker, pending: new Map() };
  const failAll = (message) => {
    for (const { reject } of helper.pending.values()) reject(new Error(message));
    helper.pending.clear();
  };
  /** The request `id` waits for its answer no more: its promise's callbacks, if it waited. */
  const answer = (id) => {
    const waiting = helper.pending.get(id);
    helper.pending.delete(id);
    return waiting;
  };
  const ready = new Promise((resolve, reject) => {
    /** @param {MessageEvent<import('./protocol.js').FromHelper>} event */
    worker.onmessage = ({ data }) => {
      switch (data.type) {
        case FROM_HELPER.READY: return resolve(helper);
        case FROM_HELPER.ERROR: reject(new Error(data.message)); return failAll(data.message);
        case FROM_HELPER.DONE: return answer(data.id)?.resolve(data.bytes);
        case FROM_HELPER.FAILED: return answer(data.id)?.reject(new Error(data.message));
        case FROM_HELPER.PANIC:
          post(fromTrainer.panic(data.message));
          return failAll(`a helper worker panicked: ${data.message}`);
        default: return undefined;
      }
    };
    worker.onerror = (event) => {
      const message = `a helper worker failed: ${event.message ?? 'unknown error'}`;
      reject(new Error(message));
      failAll(message);
    };
  });
  worker.postMessage(toHelper.config(config));
  return { helper, ready };
}

/**
 * Posts a shard's request to helper `k`; resolves with its answer's bytes.
 *
 * @param {number} k
 * @param {Uint8Array} bytes
 * @returns {Promise<Uint8Array>}
 */
function computeOn(k, bytes) {
  const helper = helpers[k];
  if (!helper) return Promise.reject(new Error(`there is no helper worker ${k}`));
  return new Promise((resolve, reject) => {
    const id = nextRequest++;
    helper.pending.set(id, { resolve, reject });
    helper.worker.postMessage(toHelper.compute(id, bytes), [bytes.buffer]);
  });
}

/**
 * Starts the helper workers the run `info` asks for (none on WebGPU).
 *
 * @returns {Promise<{count: number, reason?: string}>} how many, and why none when some failed.
 */
async function attachHelpers(info, maxHelpers) {
  stopHelpers();
  const wanted = info.backend.kind === 'cpu' ? Math.min((info.config.ppo.shards ?? 1) - 1, maxHelpers) : 0;
  if (wanted <= 0) return { count: 0 };
  const config = JSON.stringify(info.config);
  const starting = Array.from({ length: wanted }, () => startHelper(config));
  helpers = starting.map((s) => s.helper);
  try {
    await Promise.all(starting.map((s) => s.ready));
  } catch (e) {
    stopHelpers();
    // The shards are then computed here in turn: the same numbers, more slowly.
    return { count: 0, reason: String(e?.message ?? e) };
  }
  const attached = training.set_helpers(wanted, computeOn);
  if (!attached.ok) {
    stopHelpers();
    return { count: 0, reason: attached.error.message };
  }
  return { count: wanted };
}

/** Takes a `{ok, training, info, heatmap}` result as the worker's run. */
async function adopt(result, maxHelpers = MAX_HELPERS) {
  if (!result.ok) {
    fail(result.error.message);
    return;
  }
  if (training) training.free();
  training = result.training;
  const attached = await attachHelpers(result.info, maxHelpers);
  post(fromTrainer.ready(result.info, result.heatmap, attached));
  await sendPolicy();
}

/** Sets the run's step budget to `total` and tells the page where the run stands. */
function setBudget(total) {
  const r = training.set_total_steps(total);
  if (r.ok) post(fromTrainer.ready(r.info, r.heatmap));
  else fail(r.error.message);
}

/** Trains update after update until paused, done or failed, then tells the page. */
async function run() {
  post(fromTrainer.running());
  let info = null;
  while (running) {
    const r = await training.step();
    if (!r.ok) {
      fail(r.error.message);
      break;
    }
    info = r.info;
    // A helper that failed cost the run its helpers: the trainer computes their shards now.
    const lost = r.helpers_lost ? { count: 0, reason: r.helpers_lost } : undefined;
    if (lost) stopHelpers(lost.reason);
    post(fromTrainer.update({ metrics: r.metrics, done: r.done, info: r.info, newTests: r.new_tests, helpers: lost }));
    const due = r.metrics.tests || r.metrics.update % POLICY_EVERY === 0;
    if (due && performance.now() - policySentAt >= POLICY_MIN_INTERVAL_MS) await sendPolicy();
    if (saveAfterStep) {
      saveAfterStep = false;
      await save();
    }
    if (budgetAfterStep !== null) {
      setBudget(budgetAfterStep);
      budgetAfterStep = null;
      continue;
    }
    if (r.done) break;
    // Let 'pause' and 'save' messages in between updates.
    await new Promise((resolve) => setTimeout(resolve, 0));
  }
  running = false;
  await sendPolicy();
  post(fromTrainer.paused(info));
}

/**
 * The backend to train on, and why the CPU when `auto` passes over WebGPU: "WebGPU if
 * available" does not take a software adapter (SwiftShader, or any the browser calls a
 * fallback), on which burn's kernels run slower than its CPU backend. `webgpu` takes any.
 *
 * @returns {Promise<[string, string | undefined]>}
 */
async function chooseBackend(asked) {
  if (asked !== 'auto' || !self.navigator.gpu) return [asked, undefined];
  const adapter = await self.navigator.gpu.requestAdapter().catch(() => null);
  const info = adapter?.info ?? {};
  const name = [info.vendor, info.architecture, info.device, info.description].filter(Boolean).join(' ');
  if (adapter && (info.isFallbackAdapter || adapter.isFallbackAdapter || /swiftshader|llvmpipe|lavapipe/i.test(name))) {
    return ['cpu', `the browser's WebGPU adapter is a software one (${name || 'a fallback adapter'}), slower than the CPU; choose WebGPU to use it anyway`];
  }
  return [asked, undefined];
}

/** Starts the training loop beside the message queue, unless it runs already. */
function start() {
  if (running) return;
  running = true;
  run().catch((e) => {
    running = false;
    fail(String(e?.message ?? e));
    post(fromTrainer.paused(null));
  });
}

/**
 * Handles one message of the page's.
 *
 * @param {import('./protocol.js').ToTrainer} message
 */
async function handle(message) {
  await started;
  const { type } = message;
  switch (type) {
    case TO_TRAINER.CREATE: {
      const [backend, reason] = await chooseBackend(message.backend);
      await adopt(await Training.create(JSON.stringify(message.config), backend, reason), message.maxHelpers);
      if (message.run && training) start();
      return undefined;
    }
    case TO_TRAINER.RESUME: {
      const [backend, reason] = await chooseBackend(message.backend);
      return adopt(await Training.resume(message.bytes, backend, reason), message.maxHelpers);
    }
    case TO_TRAINER.RUN:
      if (!training) return fail('there is no run to start');
      start();
      return undefined;
    case TO_TRAINER.PAUSE:
      running = false;
      return undefined;
    case TO_TRAINER.SAVE:
      if (!training) return fail('there is no run to save');
      if (running) saveAfterStep = true;
      else await save();
      return undefined;
    case TO_TRAINER.BUDGET:
      if (!training) return undefined;
      if (running) budgetAfterStep = message.total;
      else setBudget(message.total);
      return undefined;
    default:
      return fail(`the worker does not know the message ${type}`);
  }
}

// Messages are handled one after another ('run' right after 'create' must find the run); the
// training loop itself runs beside the queue, so 'pause' and 'save' reach it.
let queue = Promise.resolve();
/** @param {MessageEvent<import('./protocol.js').ToTrainer>} event */
self.onmessage = (event) => {
  queue = queue.then(() => handle(event.data)).catch((e) => fail(String(e?.message ?? e)));
};
