// A helper of the training worker (web/train-worker.js): computes the shards of minibatches it
// is sent (`ppo.shards`, crates/train/src/shards.rs) in a wasm instance of its own, through
// the wasm `ShardHelper` (crates/web/src/shards.rs), so a CPU run's minibatch is
// differentiated on several cores at once.
//
// Messages in:  {type: 'config', config} (the run's TrainConfig as JSON)
//               | {type: 'compute', id, bytes} (a shard's request)
// Messages out: {type: 'ready'} | {type: 'error', message}
//               | {type: 'done', id, bytes} (the shard's gradient) | {type: 'failed', id, message}
//               | {type: 'panic', message}

import init, { ShardHelper } from '../siams-web.js';

// A Rust panic reaches the training worker, which stops the run and tells the page.
self.siamsReportPanic = (message) => self.postMessage({ type: 'panic', message });

const started = init({ module_or_path: new URL('../siams-web_bg.wasm', import.meta.url) });
let helper = null;

async function handle(message) {
  await started;
  switch (message.type) {
    case 'config': {
      const made = ShardHelper.create(message.config);
      if (!made.ok) return self.postMessage({ type: 'error', message: made.error.message });
      if (helper) helper.free();
      helper = made.helper;
      return self.postMessage({ type: 'ready' });
    }
    case 'compute': {
      if (!helper) return self.postMessage({ type: 'failed', id: message.id, message: 'the helper has no run' });
      const answer = helper.compute(message.bytes);
      if (answer instanceof Uint8Array) return self.postMessage({ type: 'done', id: message.id, bytes: answer }, [answer.buffer]);
      return self.postMessage({ type: 'failed', id: message.id, message: answer.error.message });
    }
    default:
      return self.postMessage({ type: 'error', message: `the helper does not know the message ${message.type}` });
  }
}

// One message at a time, in order.
let queue = Promise.resolve();
self.onmessage = (event) => {
  queue = queue.then(() => handle(event.data)).catch((e) => self.postMessage({ type: 'error', message: String(e?.message ?? e) }));
};
