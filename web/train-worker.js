// The training worker: runs the wasm `Training` API (crates/web/src/worker.rs) off the page's
// main thread, so training never blocks drawing or dragging.
//
// Messages in:  {type: 'create', config, backend, run?} (run: start training once created)
//               | {type: 'resume', bytes, backend}
//               | {type: 'run'} | {type: 'pause'} | {type: 'save'} | {type: 'budget', total}
// Messages out: {type: 'ready', info, heatmap} | {type: 'running'} | {type: 'paused', info}
//               | {type: 'update', metrics, done, info, newTests} (the heatmap's new columns)
//               | {type: 'policy', bytes}
//               | {type: 'checkpoint', bytes} | {type: 'error', message} | {type: 'panic', message}
//
// The page builds with stable file names (Trunk.toml: filehash = false), so the worker imports
// the same wasm module as the page.

import init, { Training, memory_bytes as memoryBytes } from '../siams-web.js';

/** Every this many updates (and after every test) the world view gets the latest policy… */
const POLICY_EVERY = 5;

/**
 * …but at most this often (ms), and always when a run stops: each one is a checkpoint made
 * here and read on the page's main thread, which a fast run (25 updates a second on `state`)
 * would otherwise keep busy.
 */
const POLICY_MIN_INTERVAL_MS = 1000;

// A Rust panic in the worker reaches the page's banner through a message.
self.siamsReportPanic = (message) => self.postMessage({ type: 'panic', message });
// For the browser tests and the curious: the worker's wasm memory in bytes.
self.siamsMemoryBytes = memoryBytes;

const started = init({ module_or_path: new URL('../siams-web_bg.wasm', import.meta.url) });
let training = null;
let running = false;
let saveAfterStep = false;
let budgetAfterStep = null;

function post(message, transfer = []) {
  self.postMessage(message, transfer);
}

function fail(message) {
  post({ type: 'error', message });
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

async function sendPolicy() {
  policySentAt = performance.now();
  const bytes = await checkpointBytes();
  if (bytes) post({ type: 'policy', bytes }, [bytes.buffer]);
}

async function save() {
  const bytes = await checkpointBytes();
  if (bytes) post({ type: 'checkpoint', bytes }, [bytes.buffer]);
}

/** Takes a `{ok, training, info, heatmap}` result as the worker's run. */
async function adopt(result) {
  if (!result.ok) {
    fail(result.error.message);
    return;
  }
  if (training) training.free();
  training = result.training;
  post({ type: 'ready', info: result.info, heatmap: result.heatmap });
  await sendPolicy();
}

function setBudget(total) {
  const r = training.set_total_steps(total);
  if (r.ok) post({ type: 'ready', info: r.info, heatmap: r.heatmap });
  else fail(r.error.message);
}

async function run() {
  post({ type: 'running' });
  let info = null;
  while (running) {
    const r = await training.step();
    if (!r.ok) {
      fail(r.error.message);
      break;
    }
    info = r.info;
    post({ type: 'update', metrics: r.metrics, done: r.done, info: r.info, newTests: r.new_tests });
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
  post({ type: 'paused', info });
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
    post({ type: 'paused', info: null });
  });
}

async function handle(message) {
  await started;
  switch (message.type) {
    case 'create': {
      const [backend, reason] = await chooseBackend(message.backend);
      await adopt(await Training.create(JSON.stringify(message.config), backend, reason));
      if (message.run && training) start();
      return undefined;
    }
    case 'resume': {
      const [backend, reason] = await chooseBackend(message.backend);
      return adopt(await Training.resume(message.bytes, backend, reason));
    }
    case 'run':
      if (!training) return fail('there is no run to start');
      start();
      return undefined;
    case 'pause':
      running = false;
      return undefined;
    case 'save':
      if (!training) return fail('there is no run to save');
      if (running) saveAfterStep = true;
      else await save();
      return undefined;
    case 'budget':
      if (!training) return undefined;
      if (running) budgetAfterStep = message.total;
      else setBudget(message.total);
      return undefined;
    default:
      return fail(`the worker does not know the message ${message.type}`);
  }
}

// Messages are handled one after another ('run' right after 'create' must find the run); the
// training loop itself runs beside the queue, so 'pause' and 'save' reach it.
let queue = Promise.resolve();
self.onmessage = (event) => {
  queue = queue.then(() => handle(event.data)).catch((e) => fail(String(e?.message ?? e)));
};
