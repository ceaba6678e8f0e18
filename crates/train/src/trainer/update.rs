//! The PPO update: `epochs` passes of minibatches over the rollout, each minibatch's gradient
//! computed whole or in shards (here and in the page's helper workers), clipped to the global
//! norm and applied by Adam; the losses are read once, at the end.

use std::ops::Range;

use burn::optim::GradientsParams;
use burn::tensor::{Tensor, TensorData};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::Trainer;
use crate::TrainError;
use crate::clip::{clip_grad_norm, parameter_sum};
use crate::loss::ppo_loss;
use crate::params;
use crate::rollout::read_floats;
use crate::shards::{self, LossRows, ShardGradient, ShardSamples};

/// The means over an update's minibatches of PPO's losses and diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct UpdateLosses {
    pub policy_loss: f32,
    pub value_loss: f32,
    pub entropy: f32,
    pub approx_kl: f32,
    pub clip_frac: f32,
    pub grad_norm: f32,
    /// Whether every parameter is finite after the update.
    pub parameters_finite: bool,
}

impl UpdateLosses {
    /// A [`TrainError::Diverged`] naming what turned non-finite in `update`, if anything did.
    pub(super) fn check_finite(&self, update: u64) -> Result<(), TrainError> {
        let named = [
            ("policy_loss", self.policy_loss),
            ("value_loss", self.value_loss),
            ("entropy", self.entropy),
            ("approx_kl", self.approx_kl),
            ("grad_norm", self.grad_norm),
        ];
        let what = named
            .iter()
            .find(|(_, v)| !v.is_finite())
            .map(|&(name, _)| name)
            .or((!self.parameters_finite).then_some("the policy's parameters"));
        match what {
            Some(what) => Err(TrainError::Diverged { update, what }),
            None => Ok(()),
        }
    }
}

impl Trainer {
    /// `epochs` passes of minibatch PPO over the rollout; returns the losses' means over the
    /// minibatches.
    pub(super) async fn update(&mut self, lr: f64) -> Result<UpdateLosses, TrainError> {
        let p = self.config.ppo.clone();
        let n = self.rollout.len();
        let minibatch = p.minibatch_size.min(n).max(1);
        let mut order: Vec<usize> = (0..n).collect();
        // Six scalars a minibatch (the five loss terms and the gradient norm), read at the end.
        let mut logged: Vec<Tensor<1>> = Vec::new();
        for _ in 0..p.epochs {
            shuffle(&mut order, &mut self.rng);
            for chunk in order.chunks(minibatch) {
                let r = &self.rollout;
                let pick = |v: &[f32]| -> Vec<f32> { chunk.iter().map(|&i| v[i]).collect() };
                let mut adv = pick(&r.advantages);
                if p.normalize_advantages {
                    normalise(&mut adv);
                }
                let (mut grads, terms) = self.minibatch_gradient(chunk, &adv).await?;
                let norm = clip_grad_norm(&self.model, &mut grads, p.max_grad_norm);
                let model = self.model.clone();
                self.model = self.optim.step(lr, model, grads);
                logged.extend(terms);
                logged.push(
                    norm.map_or_else(|| Tensor::zeros([1], &self.infer_device), Tensor::inner),
                );
            }
        }
        let parameters = parameter_sum(&self.model);
        let has_parameters = parameters.is_some();
        logged.extend(parameters);
        let mut values = read_floats(logged).await?;
        let parameters_finite = if has_parameters {
            values
                .pop()
                .and_then(|v| v.first().copied())
                .is_some_and(f32::is_finite)
        } else {
            true
        };
        Ok(mean_losses(&values, parameters_finite))
    }

    /// The gradient of the minibatch of rollout samples `chunk` (`advantages` in its order)
    /// and its five loss terms (policy, value, entropy, approximate KL, clip fraction) as
    /// one-element tensors: in `ppo.shards` shards when there are several, else whole.
    async fn minibatch_gradient(
        &mut self,
        chunk: &[usize],
        advantages: &[f32],
    ) -> Result<(GradientsParams, [Tensor<1>; 5]), TrainError> {
        if self.config.ppo.shards > 1 {
            let g = self.sharded_gradient(chunk, advantages).await?;
            let scalar =
                |v: f32| Tensor::<1>::from_data(TensorData::new(vec![v], [1]), &self.infer_device);
            let terms = g.terms.map(scalar);
            return Ok((g.into_params(&self.model, &self.infer_device), terms));
        }
        let device = self.device.clone();
        let input = {
            let batch = self.rollout.gather(chunk, &mut self.gathered);
            self.space
                .input(&batch, self.policy_config.max_symbols, &device)?
        };
        let rows = LossRows::gather(&self.rollout, chunk, advantages);
        let out = self.model.forward(&input)?;
        let terms = ppo_loss(rows.ppo_inputs(out, &device)?, &self.config.ppo);
        let grads = terms.loss.backward();
        let logged = [
            terms.policy_loss.inner(),
            terms.value_loss.inner(),
            terms.entropy.inner(),
            terms.approx_kl.inner(),
            terms.clip_frac.inner(),
        ];
        Ok((GradientsParams::from_grads(grads, &self.model), logged))
    }

    /// One minibatch's gradient in `ppo.shards` shards (see `shards.rs`): shards `1..` go to the
    /// pool's helpers when there are some, shard 0 is computed here meanwhile, and the
    /// gradients are added in shard order; a shard a helper fails to answer is computed here,
    /// and the pool let go. `advantages` are the minibatch's, in `chunk` order.
    pub(crate) async fn sharded_gradient(
        &mut self,
        chunk: &[usize],
        advantages: &[f32],
    ) -> Result<ShardGradient, TrainError> {
        let parts = shards::split(chunk.len(), self.config.ppo.shards);
        let helpers = self.pool.as_ref().map_or(0, |pool| pool.helpers());
        let params = (helpers > 0 && parts.len() > 1).then(|| params::parameters(&self.model));
        let samples = |t: &Trainer, range: &Range<usize>| {
            ShardSamples::gather(
                &t.rollout,
                &t.space.store,
                &chunk[range.clone()],
                &advantages[range.clone()],
                chunk.len(),
            )
        };
        let mut pending = Vec::with_capacity(parts.len().saturating_sub(1));
        for (k, range) in parts.iter().enumerate().skip(1) {
            pending.push(match (&self.pool, &params) {
                (Some(pool), Some(params)) => {
                    let request = shards::encode_request(params, &samples(self, range));
                    Some(pool.compute((k - 1) % helpers, request))
                }
                _ => None,
            });
        }
        let local = |t: &mut Trainer, range: &Range<usize>| {
            let rows = LossRows::gather(
                &t.rollout,
                &chunk[range.clone()],
                &advantages[range.clone()],
            );
            t.local_shard(&chunk[range.clone()], &rows, chunk.len())
        };
        let mut total = local(self, &parts[0])?;
        let count = params::parameter_count(&self.model);
        for (shard, range) in pending.into_iter().zip(parts.iter().skip(1)) {
            let g = match shard {
                None => local(self, range)?,
                Some(future) => match future.await.and_then(|bytes| {
                    ShardGradient::decode(&bytes, count).map_err(|e| e.to_string())
                }) {
                    Ok(g) => g,
                    Err(why) => {
                        // The first failure lets the pool go; the shard is computed here.
                        if self.pool.take().is_some() {
                            self.pool_failure = Some(why);
                        }
                        local(self, range)?
                    }
                },
            };
            total.add(g)?;
        }
        Ok(total)
    }

    /// The gradient of the shard of rollout samples `indices` (`rows`: their loss rows), of a
    /// minibatch of `minibatch` samples, here.
    pub(crate) fn local_shard(
        &mut self,
        indices: &[usize],
        rows: &LossRows,
        minibatch: usize,
    ) -> Result<ShardGradient, TrainError> {
        let input = {
            let batch = self.rollout.gather(indices, &mut self.gathered);
            self.space
                .input(&batch, self.policy_config.max_symbols, &self.device)?
        };
        shards::shard_gradient(
            &self.model,
            &input,
            rows,
            minibatch,
            &self.config.ppo,
            &self.device,
        )
    }
}

/// Fisher–Yates with the trainer's RNG.
fn shuffle(v: &mut [usize], rng: &mut ChaCha8Rng) {
    for i in (1..v.len()).rev() {
        let j = rng.random_range(0..=i);
        v.swap(i, j);
    }
}

/// `(x − mean) / (std + 1e-8)` with the unbiased std, as CleanRL normalises advantages.
fn normalise(v: &mut [f32]) {
    let n = v.len();
    if n < 2 {
        return;
    }
    let mean = v.iter().sum::<f32>() / n as f32;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / (n - 1) as f32;
    let std = var.sqrt();
    for x in v {
        *x = (*x - mean) / (std + 1e-8);
    }
}

/// The means over the minibatches of the six scalars each logged (`values`: one group of six
/// one-element vectors a minibatch, in [`UpdateLosses`]' order).
fn mean_losses(values: &[Vec<f32>], parameters_finite: bool) -> UpdateLosses {
    let mut sums = [0.0f32; 6];
    let mut count = 0usize;
    for group in values.chunks(6) {
        for (k, v) in group.iter().enumerate() {
            sums[k] += v.first().copied().unwrap_or(0.0);
        }
        count += 1;
    }
    let means = sums.map(|s| s / count.max(1) as f32);
    UpdateLosses {
        policy_loss: means[0],
        value_loss: means[1],
        entropy: means[2],
        approx_kl: means[3],
        clip_frac: means[4],
        grad_norm: means[5],
        parameters_finite,
    }
}
