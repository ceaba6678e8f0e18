// A helper of the training worker (web/train-worker.js): computes the shards of minibatches it
// is sent (`ppo.shards`, crates/train/src/shards.rs) in a wasm instance of its own, through
// the wasm `ShardHelper` (crates/web/src/shards.rs), so a CPU run's minibatch is
// differentiated on several cores at once.
//
// Its messages, in (config, compute) and out (ready, error, done, failed, panic), are defined
// in protocol.js.

import init, { ShardHelper } from '../siams-web.js';
import { TO_HELPER, fromHelper } from './protocol.js';

/**
 * Sends the training worker `message`, handing it the buffers in `transfer`.
 *
 * @param {import('./protocol.js').FromHelper} message
 * @param {Transferable[]} [transfer]
 */
function post(message, transfer = []) {
  self.postMessage(message, transfer);
}

// A Rust panic reaches the training worker, which stops the run and tells the page.
self.siamsReportPanic = (message) => post(fromHelper.panic(message));

const started = init({ module_or_path: new URL('../siams-web_bg.wasm', import.meta.url) });
let helper = null;

/**
 * Handles one message of the training worker's.
 *
 * @param {import('./protocol.js').ToHelper} message
 */
async function handle(message) {
  await started;
  const { type } = message;
  switch (type) {
    case TO_HELPER.CONFIG: {
      const made = ShardHelper.create(message.config);
      if (!made.ok) return post(fromHelper.error(made.error.message));
      if (helper) helper.free();
      helper = made.helper;
      return post(fromHelper.ready());
    }
    case TO_HELPER.COMPUTE: {
      if (!helper) return post(fromHelper.failed(message.id, 'the helper has no run'));
      const answer = helper.compute(message.bytes);
      if (answer instanceof Uint8Array) return post(fromHelper.done(message.id, answer), [answer.buffer]);
      return post(fromHelper.failed(message.id, answer.error.message));
    }
    default:
      return post(fromHelper.error(`the helper does not know the message ${type}`));
  }
}

// One message at a time, in order.
let queue = Promise.resolve();
/** @param {MessageEvent<import('./protocol.js').ToHelper>} event */
self.onmessage = (event) => {
  queue = queue.then(() => handle(event.data)).catch((e) => post(fromHelper.error(String(e?.message ?? e))));
};
