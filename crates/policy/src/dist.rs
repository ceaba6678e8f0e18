//! Action distributions as tensor ops: log-probabilities, entropies and sampling from noise the
//! caller draws (so every sample is seeded from the caller's RNG, the same natively and in wasm).
//!
//! - Categorical over logits `[B, n]`: sampling is Gumbel-max, `argmax(logits − ln(−ln u))`
//!   with uniforms `u: [B, n]` in `(0, 1)`.
//! - Diagonal Gaussian with `mean, log_std: [B, d]`: sampling is `μ + σ·ε` with standard normal
//!   `ε: [B, d]`; log-probabilities and entropies sum over the `d` dimensions.
//!
//! [`draw_noise`] fills the noise tensor from any [`rand::Rng`] (Box–Muller for normals).

use burn::tensor::activation::{log_softmax, softmax};
use burn::tensor::{Device, Int, Tensor, TensorData};
use rand::Rng;

use crate::error::{PolicyError, check_shape};

/// `ln(2π) / 2`.
const HALF_LN_2PI: f32 = 0.918_938_5;
/// Uniform noise is clamped into `[UNIFORM_EPS, 1 − UNIFORM_EPS]` before the Gumbel transform.
const UNIFORM_EPS: f32 = 1e-7;

/// A batch of action distributions, as the actor outputs them.
// A `Tensor` handle is 256 bytes; one more in the Gaussian variant is not worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum DistParams {
    /// Categorical over `n` actions: unnormalised logits `[B, n]`.
    Categorical {
        /// Logits `[B, n]`.
        logits: Tensor<2>,
    },
    /// Diagonal Gaussian over `d` dimensions.
    Gaussian {
        /// Means `[B, d]`.
        mean: Tensor<2>,
        /// Log standard deviations `[B, d]`.
        log_std: Tensor<2>,
    },
}

/// A batch of actions.
#[derive(Clone, Debug)]
pub enum Actions {
    /// Discrete action indices `[B]`.
    Discrete(Tensor<1, Int>),
    /// Continuous actions `[B, d]`.
    Continuous(Tensor<2>),
}

impl Actions {
    /// Discrete actions from host indices.
    pub fn discrete(indices: &[u32], device: &Device) -> Actions {
        let v: Vec<i64> = indices.iter().map(|&a| i64::from(a)).collect();
        Actions::Discrete(Tensor::from_data(
            TensorData::new(v, [indices.len()]),
            device,
        ))
    }

    /// Continuous actions from `B` rows of `dim` floats, row after row.
    pub fn continuous(rows: &[f32], dim: usize, device: &Device) -> Result<Actions, PolicyError> {
        if dim == 0 || !rows.len().is_multiple_of(dim) {
            return Err(PolicyError::Shape {
                tensor: "actions (floats)",
                actual: vec![rows.len()],
                expected: format!("a multiple of the action dimension {dim}"),
            });
        }
        Ok(Actions::Continuous(Tensor::from_data(
            TensorData::new(rows.to_vec(), [rows.len() / dim, dim]),
            device,
        )))
    }
}

/// Which noise a distribution samples from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseKind {
    /// Uniform in `(0, 1)` (categorical, Gumbel-max).
    Uniform,
    /// Standard normal (Gaussian).
    Normal,
}

impl DistParams {
    /// The batch size.
    pub fn batch(&self) -> usize {
        self.noise_shape()[0]
    }

    /// The shape of the noise [`sample`](Self::sample) needs: `[B, n]` or `[B, d]`.
    pub fn noise_shape(&self) -> [usize; 2] {
        match self {
            DistParams::Categorical { logits } => logits.dims(),
            DistParams::Gaussian { mean, .. } => mean.dims(),
        }
    }

    /// The kind of noise [`sample`](Self::sample) needs.
    pub fn noise_kind(&self) -> NoiseKind {
        match self {
            DistParams::Categorical { .. } => NoiseKind::Uniform,
            DistParams::Gaussian { .. } => NoiseKind::Normal,
        }
    }

    /// `log π(a)` per sample, `[B]`.
    pub fn log_prob(&self, actions: &Actions) -> Result<Tensor<1>, PolicyError> {
        let [b, n] = self.noise_shape();
        match (self, actions) {
            (DistParams::Categorical { logits }, Actions::Discrete(a)) => {
                check_shape("actions", &a.dims(), &[Some(b)], || format!("[{b}]"))?;
                let logp = log_softmax(logits.clone(), 1);
                Ok(logp.gather(1, a.clone().reshape([b, 1])).reshape([b]))
            }
            (DistParams::Gaussian { mean, log_std }, Actions::Continuous(a)) => {
                check_shape("actions", &a.dims(), &[Some(b), Some(n)], || {
                    format!("[{b}, {n}]")
                })?;
                let z = (a.clone() - mean.clone()) * log_std.clone().neg().exp();
                let per_dim = z.square().mul_scalar(-0.5) - log_std.clone() - HALF_LN_2PI;
                Ok(per_dim.sum_dim(1).reshape([b]))
            }
            _ => Err(PolicyError::Mismatch(
                "discrete actions need a categorical distribution and continuous ones a \
                 Gaussian"
                    .into(),
            )),
        }
    }

    /// The entropy per sample, `[B]`.
    pub fn entropy(&self) -> Tensor<1> {
        let [b, n] = self.noise_shape();
        match self {
            DistParams::Categorical { logits } => {
                let p = softmax(logits.clone(), 1);
                let logp = log_softmax(logits.clone(), 1);
                (p * logp).sum_dim(1).reshape([b]).neg()
            }
            DistParams::Gaussian { log_std, .. } => log_std
                .clone()
                .sum_dim(1)
                .reshape([b])
                .add_scalar(n as f32 * (0.5 + HALF_LN_2PI)),
        }
    }

    /// Samples one action per row from `noise` of [`noise_shape`](Self::noise_shape) and
    /// [`noise_kind`](Self::noise_kind). The same noise gives the same actions.
    pub fn sample(&self, noise: Tensor<2>) -> Result<Actions, PolicyError> {
        let [b, n] = self.noise_shape();
        check_shape("noise", &noise.dims(), &[Some(b), Some(n)], || {
            format!("[{b}, {n}]")
        })?;
        Ok(match self {
            DistParams::Categorical { logits } => {
                let u = noise.clamp(UNIFORM_EPS, 1.0 - UNIFORM_EPS);
                let gumbel = u.log().neg().log().neg();
                Actions::Discrete((logits.clone() + gumbel).argmax(1).reshape([b]))
            }
            DistParams::Gaussian { mean, log_std } => {
                Actions::Continuous(mean.clone() + log_std.clone().exp() * noise)
            }
        })
    }

    /// The most likely action: argmax of the logits, or the mean.
    pub fn mode(&self) -> Actions {
        let [b, _] = self.noise_shape();
        match self {
            DistParams::Categorical { logits } => {
                Actions::Discrete(logits.clone().argmax(1).reshape([b]))
            }
            DistParams::Gaussian { mean, .. } => Actions::Continuous(mean.clone()),
        }
    }

    /// Draws the noise [`sample`](Self::sample) needs from `rng`, on `device`.
    pub fn draw_noise(&self, rng: &mut impl Rng, device: &Device) -> Tensor<2> {
        draw_noise(self.noise_kind(), self.noise_shape(), rng, device)
    }
}

/// A `[rows, cols]` tensor of uniforms in `(0, 1)` or standard normals drawn from `rng`
/// (host-side, then uploaded: the stream of draws is the same on every platform).
pub fn draw_noise(
    kind: NoiseKind,
    shape: [usize; 2],
    rng: &mut impl Rng,
    device: &Device,
) -> Tensor<2> {
    let len = shape[0] * shape[1];
    let mut v = Vec::with_capacity(len);
    match kind {
        NoiseKind::Uniform => {
            for _ in 0..len {
                // (0, 1]: never exactly zero.
                v.push(1.0 - rng.random::<f32>());
            }
        }
        NoiseKind::Normal => {
            while v.len() < len {
                let u1 = 1.0 - rng.random::<f64>();
                let u2 = rng.random::<f64>();
                let r = (-2.0 * u1.ln()).sqrt();
                let t = std::f64::consts::TAU * u2;
                v.push((r * t.cos()) as f32);
                if v.len() < len {
                    v.push((r * t.sin()) as f32);
                }
            }
        }
    }
    Tensor::from_data(TensorData::new(v, shape), device)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn vec1(t: Tensor<1>) -> Vec<f32> {
        t.into_data().try_to_vec::<f32>().unwrap()
    }

    fn close(a: f32, b: f32) {
        assert!((a - b).abs() < 1e-5, "{a} vs {b}");
    }

    #[test]
    fn categorical_log_prob_and_entropy_match_hand_computation() {
        let device = Device::flex();
        let logits = [[1.0f32, 2.0, 0.5], [0.0, 0.0, 0.0]];
        let dist = DistParams::Categorical {
            logits: Tensor::from_data(logits, &device),
        };
        let lp = vec1(dist.log_prob(&Actions::discrete(&[1, 2], &device)).unwrap());
        let ent = vec1(dist.entropy());
        for (row, action, lp, ent) in [(0, 1usize, lp[0], ent[0]), (1, 2, lp[1], ent[1])]
            .map(|(r, a, l, e)| (logits[r], a, l, e))
        {
            let z: f32 = row.iter().map(|x| x.exp()).sum();
            let p: Vec<f32> = row.iter().map(|x| x.exp() / z).collect();
            close(lp, p[action].ln());
            close(ent, -p.iter().map(|q| q * q.ln()).sum::<f32>());
        }
        close(ent[1], 3.0f32.ln());
    }

    #[test]
    fn gaussian_log_prob_and_entropy_match_the_closed_form() {
        let device = Device::flex();
        let (mu, ls, a) = ([0.5f32, -1.0], [0.1f32, -0.7], [0.2f32, 0.3]);
        let dist = DistParams::Gaussian {
            mean: Tensor::from_data([mu], &device),
            log_std: Tensor::from_data([ls], &device),
        };
        let lp = vec1(
            dist.log_prob(&Actions::continuous(&a, 2, &device).unwrap())
                .unwrap(),
        );
        let expect: f32 = (0..2)
            .map(|i| {
                let s = ls[i].exp();
                -((a[i] - mu[i]) / s).powi(2) / 2.0
                    - s.ln()
                    - (2.0 * std::f32::consts::PI).ln() / 2.0
            })
            .sum();
        close(lp[0], expect);
        let ent: f32 = (0..2)
            .map(|i| 0.5 * (2.0 * std::f32::consts::PI * std::f32::consts::E).ln() + ls[i])
            .sum();
        close(vec1(dist.entropy())[0], ent);
    }

    #[test]
    fn sampling_with_fixed_noise_is_deterministic() {
        let device = Device::flex();
        let cat = DistParams::Categorical {
            logits: Tensor::from_data([[0.0f32, 5.0, 0.0], [0.1, 0.2, 0.3]], &device),
        };
        let draw = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            cat.draw_noise(&mut rng, &device)
        };
        let take = |a: Actions| match a {
            Actions::Discrete(t) => t.into_data().convert::<i64>().try_to_vec::<i64>().unwrap(),
            Actions::Continuous(_) => unreachable!(),
        };
        let a1 = take(cat.sample(draw(7)).unwrap());
        let a2 = take(cat.sample(draw(7)).unwrap());
        assert_eq!(a1, a2);
        // Gumbel-max with an equal-noise row picks the argmax.
        let flat = Tensor::<2>::full([2, 3], 0.5, &device);
        assert_eq!(take(cat.sample(flat).unwrap()), [1, 2]);
        assert!(cat.sample(Tensor::zeros([2, 2], &device)).is_err());

        let gauss = DistParams::Gaussian {
            mean: Tensor::from_data([[1.0f32, -1.0]], &device),
            log_std: Tensor::from_data([[0.0f32, 2.0f32.ln()]], &device),
        };
        let eps = Tensor::<2>::from_data([[0.5f32, -0.25]], &device);
        let Actions::Continuous(a) = gauss.sample(eps).unwrap() else {
            unreachable!()
        };
        let a = a.into_data().try_to_vec::<f32>().unwrap();
        close(a[0], 1.5);
        close(a[1], -1.5);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n1 = gauss.draw_noise(&mut rng, &device).into_data();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        gauss
            .draw_noise(&mut rng, &device)
            .into_data()
            .assert_eq(&n1, true);
    }

    #[test]
    fn gumbel_max_samples_follow_the_softmax() {
        let device = Device::flex();
        let logits = [0.0f32, 1.0, -1.0];
        let rows = 4000;
        let dist = DistParams::Categorical {
            logits: Tensor::<1>::from_data(logits, &device)
                .reshape([1, 3])
                .repeat_dim(0, rows),
        };
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let Actions::Discrete(a) = dist.sample(dist.draw_noise(&mut rng, &device)).unwrap() else {
            unreachable!()
        };
        let a = a.into_data().convert::<i64>().try_to_vec::<i64>().unwrap();
        let z: f32 = logits.iter().map(|x| x.exp()).sum();
        for (k, logit) in logits.iter().enumerate() {
            let freq = a.iter().filter(|&&x| x == k as i64).count() as f32 / rows as f32;
            let p = logit.exp() / z;
            assert!((freq - p).abs() < 0.03, "action {k}: {freq} vs {p}");
        }
    }
}
