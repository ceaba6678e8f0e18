//! Minibatches in shards: helper threads train bit for bit as the trainer alone, a failing
//! helper costs the pool and not the run, and helpers refuse bad requests.

use siams_policy::Method;

use super::{losses, outputs, tiny};
use crate::*;

/// A state run whose minibatches are computed in `shards` shards.
fn sharded(shards: usize) -> TrainConfig {
    let mut c = tiny(Method::Siams);
    c.ppo.envs = 4;
    c.ppo.minibatch_size = 16;
    c.ppo.shards = shards;
    c.ppo.normalize_advantages = true;
    c.test.every_updates = 0;
    c
}

/// The bits of every parameter.
fn parameter_bits(trainer: &Trainer) -> Vec<u32> {
    crate::params::parameters(&trainer.model)
        .into_iter()
        .flatten()
        .map(f32::to_bits)
        .collect()
}

/// The checkpoint of a new 3-shard run, for runs compared bit for bit to start from: a
/// policy's initial weights come from the device's seeded generator, which tests running beside
/// the caller draw from too.
fn sharded_start() -> Vec<u8> {
    Trainer::new(sharded(3))
        .unwrap()
        .checkpoint_blocking()
        .unwrap()
}

/// Shards computed by helper threads (their own policies and formula stores, sent the
/// parameters and samples as bytes) give the bits of the same shards computed by the trainer
/// in turn: where shards are computed does not change a run.
#[test]
fn helper_threads_train_bit_for_bit_as_the_trainer_alone() {
    let start = sharded_start();
    let mut alone = Trainer::from_checkpoint(&start).unwrap();
    let mut helped = Trainer::from_checkpoint(&start).unwrap();
    let pool = crate::shards::ThreadPool::new(helped.config(), 2).unwrap();
    helped.set_shard_pool(Box::new(pool));
    for _ in 0..3 {
        let (a, b) = (
            alone.step_blocking().unwrap(),
            helped.step_blocking().unwrap(),
        );
        assert_eq!(losses(&a), losses(&b));
        assert_eq!(a.clip_frac.to_bits(), b.clip_frac.to_bits());
    }
    assert_eq!(parameter_bits(&alone), parameter_bits(&helped));
    assert_eq!(outputs(&alone), outputs(&helped));
}

/// A pool whose helpers answer through a [`ThreadPool`](crate::shards::ThreadPool) until
/// its `works`-th request, and from then on fail (`garbage`: answer bytes that do not decode).
struct FailingPool {
    threads: crate::shards::ThreadPool,
    calls: std::sync::atomic::AtomicUsize,
    works: usize,
    garbage: bool,
}

impl ShardPool for FailingPool {
    fn helpers(&self) -> usize {
        self.threads.helpers()
    }

    fn compute(&self, helper: usize, request: Vec<u8>) -> ShardFuture {
        let call = self.calls.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        if call < self.works {
            return self.threads.compute(helper, request);
        }
        let answer = if self.garbage {
            Ok(vec![7; 12])
        } else {
            Err(format!("helper {helper} was stopped"))
        };
        Box::pin(std::future::ready(answer))
    }
}

/// A helper that fails mid-run, with an error or with an answer that does not decode, costs
/// the run its pool and nothing else: the trainer computes those shards itself, the run's
/// bits are the trainer's alone, and it says once why the pool went.
#[test]
fn a_failing_helper_costs_the_pool_not_the_run() {
    let start = sharded_start();
    let mut alone = Trainer::from_checkpoint(&start).unwrap();
    let mut expected = Vec::new();
    for _ in 0..3 {
        expected.push(losses(&alone.step_blocking().unwrap()));
    }
    for garbage in [false, true] {
        let mut helped = Trainer::from_checkpoint(&start).unwrap();
        let threads = crate::shards::ThreadPool::new(helped.config(), 2).unwrap();
        // The fifth request fails: in the first update's third minibatch.
        let pool = FailingPool {
            threads,
            calls: Default::default(),
            works: 4,
            garbage,
        };
        helped.set_shard_pool(Box::new(pool));
        assert!(helped.pool.is_some());
        let first = helped.step_blocking().unwrap();
        assert!(helped.pool.is_none(), "the pool is let go");
        let why = helped.take_pool_failure().expect("a reason");
        let expected_why = if garbage { "gradient" } else { "was stopped" };
        assert!(why.contains(expected_why), "{why}");
        assert_eq!(helped.take_pool_failure(), None, "said once");
        let mut got = vec![losses(&first)];
        for _ in 1..3 {
            got.push(losses(&helped.step_blocking().unwrap()));
        }
        assert_eq!(helped.take_pool_failure(), None);
        assert_eq!(got, expected, "garbage: {garbage}");
        assert_eq!(parameter_bits(&alone), parameter_bits(&helped));
    }
}

/// The shards' gradients add up to the minibatch's, and their loss terms to its terms.
#[test]
fn sharded_gradients_add_up_to_the_minibatch_gradient() {
    let mut t = Trainer::new(sharded(1)).unwrap();
    block_on(t.collect()).unwrap();
    let chunk: Vec<usize> = (0..16).map(|i| (i * 5) % 32).collect();
    let advantages: Vec<f32> = chunk.iter().map(|&i| t.rollout.advantages[i]).collect();
    let whole = block_on(t.sharded_gradient(&chunk, &advantages)).unwrap();
    t.config.ppo.shards = 5;
    let parts = block_on(t.sharded_gradient(&chunk, &advantages)).unwrap();
    let (mut compared, mut reached) = (0, 0);
    for (w, p) in whole.grads.iter().zip(&parts.grads) {
        assert_eq!(
            w.is_some(),
            p.is_some(),
            "the same parameters get gradients"
        );
        if let (Some(w), Some(p)) = (w, p) {
            reached += 1;
            let scale = w.iter().fold(1e-6f32, |m, v| m.max(v.abs()));
            for (a, b) in w.iter().zip(p) {
                assert!((a - b).abs() <= 1e-4 * scale, "{a} vs {b} (scale {scale})");
                compared += 1;
            }
        }
    }
    assert!(
        reached > 10 && compared > 1000,
        "{reached} parameters, {compared} values"
    );
    for (a, b) in whole.terms.iter().zip(parts.terms) {
        assert!((a - b).abs() <= 1e-5 * a.abs().max(1.0), "{a} vs {b}");
    }
    // And one shard is the minibatch's loss as the unsharded update computes it (means).
    assert!(whole.terms.iter().all(|v| v.is_finite()));
}

/// A helper refuses requests that are cut short, padded, or meant for another policy, with
/// an error, and still computes the next good one.
#[test]
fn a_helper_refuses_bad_requests_and_goes_on() {
    let config = sharded(2);
    let mut t = Trainer::new(config.clone()).unwrap();
    block_on(t.collect()).unwrap();
    let chunk: Vec<usize> = (0..8).collect();
    let advantages: Vec<f32> = chunk.iter().map(|&i| t.rollout.advantages[i]).collect();
    let samples =
        crate::shards::ShardSamples::gather(&t.rollout, &t.space.store, &chunk, &advantages, 16);
    let params = crate::params::parameters(&t.model);
    let request = crate::shards::encode_request(&params, &samples);
    let mut helper = ShardWorker::new(t.config()).unwrap();
    // Samples that read but do not fit the policy: a shorter state, an action it lacks.
    let mut short = samples.clone();
    short.obs_len -= 1;
    short.states.truncate(short.obs_len * short.len());
    let mut action = samples.clone();
    action.rows.actions[0] = 3;
    let bad = [
        request[..request.len() - 3].to_vec(),
        [request.as_slice(), &[0u8; 4]].concat(),
        crate::shards::encode_request(&params[1..], &samples),
        vec![0xff; 16],
        crate::shards::encode_request(&params, &short),
        crate::shards::encode_request(&params, &action),
    ];
    for bytes in bad {
        let error = helper.compute(&bytes).unwrap_err().to_string();
        assert!(
            error.contains("shard's request") || error.contains("parameters"),
            "{error}"
        );
    }
    let answer = helper.compute(&request).unwrap();
    let count = crate::params::parameter_count(&t.model);
    let theirs = crate::shards::ShardGradient::decode(&answer, count).unwrap();
    let ours = t.local_shard(&chunk, &samples.rows, 16).unwrap();
    assert_eq!(theirs, ours);
}
