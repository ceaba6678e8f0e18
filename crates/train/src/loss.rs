//! PPO's clipped objective as tensor ops (CleanRL's `ppo.py`, torch-ac's value loss).
//!
//! ```text
//! ratio        = exp(log π_new(a) − log π_old(a))
//! policy loss  = mean(max(−A · ratio, −A · clamp(ratio, 1 − ε, 1 + ε)))
//! value loss   = mean(max((V − R)², (V_old + clamp(V − V_old, −ε, ε) − R)²))
//! loss         = policy loss − c_H · mean(entropy) + c_V · value loss
//! approx KL    = mean((ratio − 1) − log ratio)
//! clip frac    = mean(|ratio − 1| > ε)
//! ```
//!
//! The value loss has no ½ factor, as LTL2Action's torch-ac (whose `value_loss_coef = 0.5`
//! is the default here); CleanRL writes `0.5 · max(…)` with coefficient 0.5, a quarter in all.

use burn::tensor::Tensor;

use crate::PpoConfig;

/// One minibatch's loss and its logged parts (each `[1]`; the parts are detached).
#[derive(Clone, Debug)]
pub struct PpoTerms {
    /// The loss to differentiate.
    pub loss: Tensor<1>,
    /// The clipped surrogate loss.
    pub policy_loss: Tensor<1>,
    /// The (clipped) value loss.
    pub value_loss: Tensor<1>,
    /// The mean entropy.
    pub entropy: Tensor<1>,
    /// CleanRL's approximate KL divergence between the old and new policies.
    pub approx_kl: Tensor<1>,
    /// The fraction of samples whose ratio left `[1 − ε, 1 + ε]`.
    pub clip_frac: Tensor<1>,
}

/// What the loss needs per sample of a minibatch (`[B]` each).
#[derive(Clone, Debug)]
pub struct PpoInputs {
    /// `log π_new(a)` (with gradient).
    pub new_log_prob: Tensor<1>,
    /// The entropy of π_new (with gradient).
    pub entropy: Tensor<1>,
    /// `V_new(s)` (with gradient).
    pub value: Tensor<1>,
    /// `log π_old(a)` from the rollout.
    pub old_log_prob: Tensor<1>,
    /// `V_old(s)` from the rollout.
    pub old_value: Tensor<1>,
    /// The advantages (already normalised when configured).
    pub advantages: Tensor<1>,
    /// The value targets `A + V_old`.
    pub returns: Tensor<1>,
}

/// PPO's loss for one minibatch (see the module docs).
pub fn ppo_loss(x: PpoInputs, config: &PpoConfig) -> PpoTerms {
    ppo_terms(x, config, Tensor::mean)
}

/// One shard's share of a minibatch's PPO loss: every mean of [`ppo_loss`] becomes the shard's
/// sum divided by `minibatch` (the whole minibatch's sample count), so the shards' losses, and
/// their gradients, add up to the minibatch's (see `shards.rs`).
pub fn ppo_loss_share(x: PpoInputs, config: &PpoConfig, minibatch: usize) -> PpoTerms {
    let divisor = minibatch as f32;
    ppo_terms(x, config, move |t: Tensor<1>| t.sum().div_scalar(divisor))
}

/// The loss with `reduce` as each term's reduction over the samples.
fn ppo_terms(
    x: PpoInputs,
    config: &PpoConfig,
    reduce: impl Fn(Tensor<1>) -> Tensor<1>,
) -> PpoTerms {
    let eps = config.clip;
    let log_ratio = x.new_log_prob - x.old_log_prob;
    let ratio = log_ratio.clone().exp();
    let surrogate = (x.advantages.clone().neg() * ratio.clone())
        .max_pair(x.advantages.neg() * ratio.clone().clamp(1.0 - eps, 1.0 + eps));
    let policy_loss = reduce(surrogate);

    let unclipped = (x.value.clone() - x.returns.clone()).square();
    let value_loss = if config.clip_value {
        let clipped = x.old_value.clone() + (x.value - x.old_value).clamp(-eps, eps);
        reduce(unclipped.max_pair((clipped - x.returns).square()))
    } else {
        reduce(unclipped)
    };
    let entropy = reduce(x.entropy);
    let entropy_coef = config
        .entropy_coef
        .unwrap_or(crate::config::DISCRETE_ENTROPY_COEF);
    let loss = policy_loss.clone() - entropy.clone().mul_scalar(entropy_coef)
        + value_loss.clone().mul_scalar(config.value_coef);

    let ratio = ratio.detach();
    let approx_kl = reduce((ratio.clone().sub_scalar(1.0)) - log_ratio.detach());
    let clip_frac = reduce(ratio.sub_scalar(1.0).abs().greater_elem(eps).float());
    PpoTerms {
        loss,
        policy_loss: policy_loss.detach(),
        value_loss: value_loss.detach(),
        entropy: entropy.detach(),
        approx_kl,
        clip_frac,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::Device;

    fn scalar(t: Tensor<1>) -> f32 {
        t.into_data().try_to_vec::<f32>().unwrap()[0]
    }

    fn t(v: &[f32]) -> Tensor<1> {
        Tensor::<1>::from_data(v, &Device::flex())
    }

    #[test]
    fn ratio_one_gives_minus_the_mean_advantage_and_no_clipping() {
        let logp = [-1.0, -0.5, -2.0, -0.1];
        let adv = [1.0, -2.0, 0.5, 3.0];
        let config = PpoConfig::default();
        let terms = ppo_loss(
            PpoInputs {
                new_log_prob: t(&logp),
                entropy: t(&[0.5; 4]),
                value: t(&[1.0, 2.0, 3.0, 4.0]),
                old_log_prob: t(&logp),
                old_value: t(&[1.0, 2.0, 3.0, 4.0]),
                advantages: t(&adv),
                returns: t(&[2.0, 2.0, 3.0, 2.0]),
            },
            &config,
        );
        let mean_adv = adv.iter().sum::<f32>() / 4.0;
        assert!((scalar(terms.policy_loss.clone()) + mean_adv).abs() < 1e-6);
        assert_eq!(scalar(terms.clip_frac), 0.0);
        assert!(scalar(terms.approx_kl).abs() < 1e-7);
        // (1 + 0 + 0 + 4) / 4: V = V_old, so clipping changes nothing.
        assert!((scalar(terms.value_loss.clone()) - 1.25).abs() < 1e-6);
        assert!((scalar(terms.entropy) - 0.5).abs() < 1e-6);
        let expect = -mean_adv - 0.01 * 0.5 + 0.5 * 1.25;
        assert!((scalar(terms.loss) - expect).abs() < 1e-6);
    }

    #[test]
    fn ratios_outside_the_band_are_clipped() {
        // ratio e^{0.5} ≈ 1.65 with A > 0: the clipped term (1.2·A) is the smaller gain.
        let terms = ppo_loss(
            PpoInputs {
                new_log_prob: t(&[0.5, 0.0]),
                entropy: t(&[0.0; 2]),
                value: t(&[1.0, 0.0]),
                old_log_prob: t(&[0.0, 0.0]),
                old_value: t(&[0.0, 0.0]),
                advantages: t(&[1.0, 1.0]),
                returns: t(&[1.0, 0.0]),
            },
            &PpoConfig::default(),
        );
        assert!((scalar(terms.policy_loss) + (1.2 + 1.0) / 2.0).abs() < 1e-5);
        assert!((scalar(terms.clip_frac) - 0.5).abs() < 1e-6);
        // Sample 0's value moved by 1 > ε: the clipped value 0.2 gives (0.2 − 1)² = 0.64.
        assert!((scalar(terms.value_loss) - 0.64 / 2.0).abs() < 1e-5);
        let kl = (0.5f32.exp() - 1.0 - 0.5) / 2.0;
        assert!((scalar(terms.approx_kl) - kl).abs() < 1e-5);
    }
}
