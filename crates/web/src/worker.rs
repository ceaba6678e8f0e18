//! The training worker's wasm API (`web/train-worker.js` runs it in a Web Worker): picks the
//! device, owns one [`TrainSession`] and returns promises of plain objects.
//!
//! Every method that can fail resolves to `{ok: false, error: {message}}` and changes nothing;
//! a second call while a step is running resolves to an error instead of blocking.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use burn::tensor::Device;
use js_sys::{Promise, Uint8Array};
use serde::Serialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen_futures::future_to_promise;

use crate::train::{Backend, TrainSession};
use crate::{Done, WebError, result_js, to_js};

/// The device for `backend` (`auto`/`webgpu`: burn's wgpu runtime on the browser's WebGPU
/// adapter, falling back to the CPU with the reason; `cpu`: burn flex, with `reason` saying why
/// when the worker chose it for `auto`).
async fn device_for(backend: &str, reason: Option<String>) -> Result<(Device, Backend), WebError> {
    match backend {
        "cpu" => Ok((Device::flex(), Backend::cpu(reason))),
        "auto" | "webgpu" => Ok(webgpu_or_cpu().await),
        other => Err(WebError::NoSuchBackend(other.to_owned())),
    }
}

#[cfg(feature = "webgpu")]
async fn webgpu_or_cpu() -> (Device, Backend) {
    match Device::wgpu_options().init_with_setup_async().await {
        Ok((device, setup)) => {
            let adapter = setup.adapter.get_info().name;
            (device, Backend::webgpu(&adapter))
        }
        Err(e) => (
            Device::flex(),
            Backend::cpu(Some(format!("WebGPU is unavailable: {e}"))),
        ),
    }
}

#[cfg(not(feature = "webgpu"))]
async fn webgpu_or_cpu() -> (Device, Backend) {
    (
        Device::flex(),
        Backend::cpu(Some("this build has no WebGPU backend".to_owned())),
    )
}

/// A session's state for JS: `{ok: true, info, heatmap}`.
#[derive(Serialize)]
struct Ready {
    info: crate::train::SessionInfo,
    heatmap: crate::train::Heatmap,
}

fn ready(session: &TrainSession) -> Ready {
    Ready {
        info: session.info(),
        heatmap: session.heatmap(),
    }
}

/// One training run for the worker. Create it with [`Training::create`] or
/// [`Training::resume`]; each method returns a promise.
#[wasm_bindgen]
pub struct Training {
    session: Rc<RefCell<TrainSession>>,
    /// How many heatmap columns the page has: a step sends only the newer ones.
    columns_sent: Rc<Cell<usize>>,
}

/// Why a call found the session busy.
// A step holds the session's borrow across its awaits on purpose: the worker awaits one call
// at a time, and a call that finds the session borrowed returns `WebError::Busy` instead of waiting.
#[allow(clippy::await_holding_refcell_ref)]
#[wasm_bindgen]
impl Training {
    /// A new run: `config` is a `TrainConfig` as JSON, `backend` is `auto`, `webgpu` or
    /// `cpu`, and `reason` why the CPU, when it stands in for `auto`. Resolves to `{ok: true,
    /// training, info, heatmap}` or `{ok: false, error}`.
    pub fn create(config: String, backend: String, reason: Option<String>) -> Promise {
        future_to_promise(async move {
            let made = match device_for(&backend, reason).await {
                Ok((device, backend)) => TrainSession::new(&config, device, backend),
                Err(e) => Err(e),
            };
            Ok(wrap(made))
        })
    }

    /// A run resumed from a checkpoint file's bytes on `backend`; resolves as
    /// [`Training::create`].
    pub fn resume(bytes: Vec<u8>, backend: String, reason: Option<String>) -> Promise {
        future_to_promise(async move {
            let made = match device_for(&backend, reason).await {
                Ok((device, backend)) => TrainSession::from_checkpoint(&bytes, device, backend),
                Err(e) => Err(e),
            };
            Ok(wrap(made))
        })
    }

    /// One update: resolves to `{ok: true, metrics, done, info, new_tests}` (`new_tests`: the
    /// heatmap columns the page does not have yet) or `{ok: false, error}`.
    pub fn step(&self) -> Promise {
        let session = self.session.clone();
        let columns_sent = self.columns_sent.clone();
        future_to_promise(async move {
            let Ok(mut s) = session.try_borrow_mut() else {
                return Ok(result_js::<()>(Err(WebError::Busy)));
            };
            #[derive(Serialize)]
            struct Stepped {
                #[serde(flatten)]
                progress: crate::train::Progress,
                info: crate::train::SessionInfo,
                new_tests: Vec<crate::train::HeatTest>,
            }
            let result = s.step().await.map(|progress| {
                let new_tests = s.heat_tests_from(columns_sent.get());
                columns_sent.set(s.heat_test_count());
                Stepped {
                    progress,
                    info: s.info(),
                    new_tests,
                }
            });
            Ok(result_js(result))
        })
    }

    /// The checkpoint's bytes: resolves to a `Uint8Array`, or `{ok: false, error}`.
    pub fn checkpoint(&self) -> Promise {
        let session = self.session.clone();
        future_to_promise(async move {
            let Ok(s) = session.try_borrow() else {
                return Ok(result_js::<()>(Err(WebError::Busy)));
            };
            Ok(match s.checkpoint().await {
                Ok(bytes) => Uint8Array::from(bytes.as_slice()).into(),
                Err(e) => result_js::<()>(Err(e)),
            })
        })
    }

    /// Hands the minibatches' shards `1..` (`ppo.shards > 1`) to `helpers` helper workers from
    /// now on: `compute(helper, request)` posts `request` (a `Uint8Array`) to helper `helper`
    /// (`0..helpers`) and returns a promise of its answer's bytes (`crate::shards`). Returns
    /// `{ok: true, info, heatmap}`, or `{ok: false, error}` while a step runs.
    pub fn set_helpers(&self, helpers: u32, compute: js_sys::Function) -> JsValue {
        let Ok(mut s) = self.session.try_borrow_mut() else {
            return result_js::<()>(Err(WebError::Busy));
        };
        let pool = crate::shards::WorkerPool::new(helpers as usize, compute);
        s.set_shard_pool(Box::new(pool));
        result_js(Ok(ready(&s)))
    }

    /// Changes the step budget: `{ok: true, info, heatmap}`.
    pub fn set_total_steps(&self, total_steps: f64) -> JsValue {
        let Ok(mut s) = self.session.try_borrow_mut() else {
            return result_js::<()>(Err(WebError::Busy));
        };
        s.set_total_steps(total_steps.max(0.0) as u64);
        self.columns_sent.set(s.heat_test_count());
        result_js(Ok(ready(&s)))
    }
}

/// `{ok: true, training, info, heatmap}` for a made session, else `{ok: false, error}`.
fn wrap(made: Result<TrainSession, WebError>) -> JsValue {
    match made {
        Err(e) => result_js::<()>(Err(e)),
        Ok(session) => {
            let value = to_js(&Done {
                ok: true,
                value: ready(&session),
            });
            let training = Training {
                columns_sent: Rc::new(Cell::new(session.heat_test_count())),
                session: Rc::new(RefCell::new(session)),
            };
            let _ = js_sys::Reflect::set(&value, &JsValue::from_str("training"), &training.into());
            value
        }
    }
}
