//! The page's data-parallel training (`ppo.shards`, `siams_train::shards`): the training
//! worker hands each minibatch's shards `1..` to helper Web Workers (`web/shard-worker.js`),
//! each its own wasm instance running a [`ShardHelper`], so the shards are differentiated in
//! parallel; the trainer adds their gradients in shard order, so the run's bytes are those of
//! the same run without helpers.
//!
//! The trainer's pool is [`WorkerPool`]; the JavaScript function that posts a request to a
//! helper and resolves with its answer is kept in this worker's thread-local slot (a worker is
//! one thread, and the trainer's pool must be `Send`).

use std::cell::RefCell;

use js_sys::{Function, Promise, Uint8Array};
use serde::Serialize;
use siams_train::{ShardFuture, ShardPool, ShardWorker, TrainConfig};
use wasm_bindgen::prelude::*;
use wasm_bindgen_futures::JsFuture;

use crate::{Done, WebError, result_js, to_js};

thread_local! {
    /// `compute(helper, request: Uint8Array) → Promise<Uint8Array>`, set by
    /// [`WorkerPool::new`].
    static COMPUTE: RefCell<Option<Function>> = const { RefCell::new(None) };
}

/// The training worker's helpers, reached through the function in [`COMPUTE`].
pub(crate) struct WorkerPool {
    helpers: usize,
}

impl WorkerPool {
    /// A pool of `helpers` helpers that `compute` reaches.
    pub fn new(helpers: usize, compute: Function) -> WorkerPool {
        COMPUTE.with(|slot| *slot.borrow_mut() = Some(compute));
        WorkerPool { helpers }
    }
}

/// A thrown or rejected JavaScript value as a message.
fn message(value: JsValue) -> String {
    value
        .dyn_ref::<js_sys::Error>()
        .map(|e| String::from(e.message()))
        .or_else(|| value.as_string())
        .unwrap_or_else(|| format!("{value:?}"))
}

impl ShardPool for WorkerPool {
    fn helpers(&self) -> usize {
        self.helpers
    }

    fn compute(&self, helper: usize, request: Vec<u8>) -> ShardFuture {
        // Posted now (the trainer computes its own shard before it awaits this one).
        let called = COMPUTE.with(|slot| {
            let slot = slot.borrow();
            let compute = slot.as_ref().ok_or("there are no helper workers")?;
            let bytes = Uint8Array::from(request.as_slice());
            compute
                .call2(&JsValue::NULL, &JsValue::from(helper as u32), &bytes)
                .map_err(message)
        });
        Box::pin(async move {
            let answer = JsFuture::from(Promise::resolve(&called?))
                .await
                .map_err(message)?;
            answer
                .dyn_into::<Uint8Array>()
                .map(|bytes| bytes.to_vec())
                .map_err(|_| "a helper worker answered with something other than bytes".to_owned())
        })
    }
}

/// A helper worker's side: a [`ShardWorker`] for one run.
#[wasm_bindgen]
pub struct ShardHelper {
    worker: ShardWorker,
}

#[wasm_bindgen]
impl ShardHelper {
    /// A helper for the run whose configuration is `config` (the training session's, as
    /// JSON): `{ok: true, helper}` or `{ok: false, error}`.
    pub fn create(config: String) -> JsValue {
        let made = siams_train::json::from_str::<TrainConfig>(&config)
            .map_err(WebError::Config)
            .and_then(|c| ShardWorker::new(&c).map_err(WebError::Train));
        match made {
            Err(e) => result_js::<()>(Err(e)),
            Ok(worker) => {
                #[derive(Serialize)]
                struct Made {}
                let value = to_js(&Done {
                    ok: true,
                    value: Made {},
                });
                let helper = ShardHelper { worker };
                let _ = js_sys::Reflect::set(&value, &JsValue::from_str("helper"), &helper.into());
                value
            }
        }
    }

    /// Computes the shard `request` holds: its answer's bytes (a `Uint8Array`), or `{ok:
    /// false, error}` for a request that does not read or fit the run.
    pub fn compute(&mut self, request: Vec<u8>) -> JsValue {
        match self.worker.compute(&request) {
            Ok(bytes) => Uint8Array::from(bytes.as_slice()).into(),
            Err(e) => result_js::<()>(Err(WebError::Train(e))),
        }
    }
}
