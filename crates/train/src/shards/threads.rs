//! A pool of helper threads, each with its own [`ShardWorker`], for the tests: they show that
//! helpers sent bytes compute what the trainer computes. It is not used for training: burn
//! 0.22.1's autodiff registers every operation (and starts and cleans up every backward pass)
//! under one process-wide lock (`GraphMutexClient::graph`), so threads of one process building
//! graphs at once contend for it (measured on `state`, 2 cores: 3.4–3.8 s with a helper thread
//! against 2.8–3.5 s without, 0.7–0.9 s of system time against 0.05).

use std::panic::{self, AssertUnwindSafe};
use std::sync::mpsc::{Sender, channel};
use std::sync::{Arc, Mutex};
use std::task::{Poll, Waker};
use std::thread;

use super::{ShardFuture, ShardPool, ShardWorker};
use crate::{TrainConfig, TrainError};

/// A helper's answer (see [`ShardFuture`]).
type Answer = Result<Vec<u8>, String>;

/// An answer slot shared by a helper thread and the future awaiting it: the answer once
/// there is one, and the waker of the future waiting for it.
#[derive(Default)]
struct Slot(Mutex<(Option<Answer>, Option<Waker>)>);

type Job = (Vec<u8>, Arc<Slot>);

/// Helper threads computing shards (see the module docs).
pub struct ThreadPool {
    senders: Vec<Sender<Job>>,
}

impl ThreadPool {
    /// `helpers` threads for the run `config`.
    pub fn new(config: &TrainConfig, helpers: usize) -> Result<ThreadPool, TrainError> {
        let mut senders = Vec::with_capacity(helpers);
        for k in 0..helpers {
            let mut worker = ShardWorker::new(config)?;
            let (send, receive) = channel::<Job>();
            thread::Builder::new()
                .name(format!("siams-shard-{}", k + 1))
                .spawn(move || {
                    for (request, slot) in receive {
                        // A panic is an answer too, so the trainer never waits forever.
                        let answer = panic::catch_unwind(AssertUnwindSafe(|| {
                            worker.compute(&request).map_err(|e| e.to_string())
                        }))
                        .unwrap_or_else(|_| Err(format!("shard helper {} panicked", k + 1)));
                        let mut guard = slot.0.lock().unwrap_or_else(|e| e.into_inner());
                        guard.0 = Some(answer);
                        if let Some(waker) = guard.1.take() {
                            waker.wake();
                        }
                    }
                })
                .map_err(|e| TrainError::Device(format!("no helper thread: {e}")))?;
            senders.push(send);
        }
        Ok(ThreadPool { senders })
    }
}

impl ShardPool for ThreadPool {
    fn helpers(&self) -> usize {
        self.senders.len()
    }

    fn compute(&self, helper: usize, request: Vec<u8>) -> ShardFuture {
        let slot = Arc::new(Slot::default());
        let sent = self
            .senders
            .get(helper)
            .map(|s| s.send((request, slot.clone())).is_ok())
            .unwrap_or(false);
        Box::pin(std::future::poll_fn(move |cx| {
            if !sent {
                return Poll::Ready(Err(format!("shard helper {helper} has stopped")));
            }
            let mut guard = slot.0.lock().unwrap_or_else(|e| e.into_inner());
            match guard.0.take() {
                Some(answer) => Poll::Ready(answer),
                None => {
                    guard.1 = Some(cx.waker().clone());
                    Poll::Pending
                }
            }
        }))
    }
}
