//! Adam whose state the trainer can read asynchronously.
//!
//! The same update as burn's `AdamConfig` (β₁ 0.9, β₂ 0.999, no weight decay, no AMSGrad):
//!
//! ```text
//! m ← β₁ m + (1 − β₁) g        v ← β₂ v + (1 − β₂) g²        t ← t + 1
//! p ← p − lr · (m · √(1 − β₂ᵗ) / (1 − β₁ᵗ)) / (√v + ε √(1 − β₂ᵗ))
//! ```
//!
//! burn's `ModuleOptimizer` keeps its moments private and serialises them with synchronous
//! reads, which a WebGPU device in the browser cannot do. Here the moments are plain tensors
//! (flattened to rank 1) keyed by `ParamId`, so [`Adam::state`] reads them in one async
//! transaction and a checkpoint of a GPU run needs no blocking read.
//!
//! The state's bytes (little-endian): `t` (u64), the parameter count (u64), then per parameter
//! in ascending id order its id (u64), its length `n` (u64), `n` f32s of `m` and `n` of `v`.

use std::collections::HashMap;

use burn::module::{Module, ModuleMapper, Param, ParamId};
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData, Transaction};

use crate::TrainError;
use crate::bytes::Reader;
use crate::rollout::floats_of;

/// β₁, as burn's and PyTorch's default.
pub const BETA_1: f32 = 0.9;
/// β₂, as burn's and PyTorch's default.
pub const BETA_2: f32 = 0.999;

/// One parameter's first and second moments, flattened.
#[derive(Clone)]
struct Moments {
    m: Tensor<1>,
    v: Tensor<1>,
}

/// Adam over a module's float parameters, one shared step count (every parameter gets a
/// gradient at every step in PPO).
#[derive(Clone)]
pub struct Adam {
    epsilon: f32,
    time: u64,
    moments: HashMap<ParamId, Moments>,
}

impl Adam {
    /// Fresh state with `epsilon` added to the denominator.
    pub fn new(epsilon: f32) -> Adam {
        Adam {
            epsilon,
            time: 0,
            moments: HashMap::new(),
        }
    }

    /// Steps taken.
    pub fn time(&self) -> u64 {
        self.time
    }

    /// One step of every parameter of `module` that has a gradient in `grads`.
    pub fn step<M: Module>(&mut self, lr: f64, module: M, mut grads: GradientsParams) -> M {
        self.time += 1;
        let t = i32::try_from(self.time).unwrap_or(i32::MAX);
        let correction_2 = (1.0 - BETA_2.powi(t)).sqrt();
        let mut mapper = StepMapper {
            grads: &mut grads,
            moments: &mut self.moments,
            lr: lr as f32,
            factor: correction_2 / (1.0 - BETA_1.powi(t)),
            epsilon: self.epsilon * correction_2,
        };
        module.map(&mut mapper)
    }

    /// The state as bytes (see the module docs), read in one async transaction.
    pub async fn state(&self) -> Result<Vec<u8>, TrainError> {
        let mut ids: Vec<ParamId> = self.moments.keys().copied().collect();
        ids.sort_by_key(|id| id.val());
        let mut tx = Transaction::default();
        for id in &ids {
            let moments = &self.moments[id];
            tx = tx.register(moments.m.clone()).register(moments.v.clone());
        }
        let data = if ids.is_empty() {
            Vec::new()
        } else {
            tx.execute_async().await.map_err(TrainError::device)?
        };
        let mut out = Vec::new();
        out.extend_from_slice(&self.time.to_le_bytes());
        out.extend_from_slice(&(ids.len() as u64).to_le_bytes());
        for (id, pair) in ids.iter().zip(data.chunks(2)) {
            let m = floats_of(pair[0].clone())?;
            let v = floats_of(pair[1].clone())?;
            out.extend_from_slice(&id.val().to_le_bytes());
            out.extend_from_slice(&(m.len() as u64).to_le_bytes());
            for x in m.iter().chain(&v) {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
        Ok(out)
    }

    /// State read back from [`Adam::state`]'s bytes onto `device`. Every moment must belong to
    /// a parameter of `module` and have its size; anything else is an error naming the defect.
    pub fn load<M: Module>(
        epsilon: f32,
        bytes: &[u8],
        module: &M,
        device: &Device,
    ) -> Result<Adam, TrainError> {
        let sizes = param_sizes(module);
        let mut reader = Reader::new(bytes, "the optimizer state");
        let time = reader.u64()?;
        let count = reader.u64()?;
        let mut moments = HashMap::new();
        for _ in 0..count {
            let id = ParamId::from(reader.u64()?);
            let n = reader.u64()?;
            let expected = sizes.get(&id).copied().ok_or_else(|| {
                TrainError::Mismatch(format!(
                    "the optimizer state has moments for parameter {id}, which the policy lacks"
                ))
            })?;
            if n != expected as u64 {
                return Err(TrainError::Mismatch(format!(
                    "the optimizer state of parameter {id} has {n} values, the parameter {expected}"
                )));
            }
            let m = reader.floats(expected)?;
            let v = reader.floats(expected)?;
            let tensor =
                |x: Vec<f32>| Tensor::<1>::from_data(TensorData::new(x, [expected]), device);
            moments.insert(
                id,
                Moments {
                    m: tensor(m),
                    v: tensor(v),
                },
            );
        }
        reader.finish()?;
        Ok(Adam {
            epsilon,
            time,
            moments,
        })
    }
}

/// Each float parameter's id and element count.
fn param_sizes<M: Module>(module: &M) -> HashMap<ParamId, usize> {
    struct Sizes(HashMap<ParamId, usize>);
    impl burn::module::ModuleVisitor for Sizes {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.0.insert(param.id, param.lazy_shape().num_elements());
        }
    }
    let mut sizes = Sizes(HashMap::new());
    module.visit(&mut sizes);
    sizes.0
}

/// Applies one Adam step to each parameter as the module is mapped.
struct StepMapper<'a> {
    grads: &'a mut GradientsParams,
    moments: &'a mut HashMap<ParamId, Moments>,
    lr: f32,
    /// `√(1 − β₂ᵗ) / (1 − β₁ᵗ)`.
    factor: f32,
    /// `ε √(1 − β₂ᵗ)`.
    epsilon: f32,
}

impl ModuleMapper for StepMapper<'_> {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let (id, tensor, mapper) = param.consume();
        let Some(grad) = self.grads.remove::<D>(id) else {
            return Param::from_mapped_value(id, tensor, mapper);
        };
        let require_grad = tensor.is_require_grad();
        let value = tensor.inner();
        let shape = value.shape();
        let n = shape.num_elements();
        let g = grad.reshape([n]);
        let moments = match self.moments.remove(&id) {
            Some(Moments { m, v }) => Moments {
                m: m.mul_scalar(BETA_1).add(g.clone().mul_scalar(1.0 - BETA_1)),
                v: v.mul_scalar(BETA_2)
                    .add(g.square().mul_scalar(1.0 - BETA_2)),
            },
            None => Moments {
                m: g.clone().mul_scalar(1.0 - BETA_1),
                v: g.square().mul_scalar(1.0 - BETA_2),
            },
        };
        let update = moments
            .m
            .clone()
            .mul_scalar(self.factor)
            .div(moments.v.clone().sqrt().add_scalar(self.epsilon))
            .mul_scalar(self.lr);
        self.moments.insert(id, moments);
        let stepped = value.sub(update.reshape(shape));
        let mut out = Tensor::from_inner(stepped);
        if require_grad {
            out = out.require_grad();
        }
        Param::from_mapped_value(id, out, mapper)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::nn::{Linear, LinearConfig};
    use burn::optim::AdamConfig;

    fn values(layer: &Linear) -> Vec<f32> {
        let mut v = layer.weight.val().into_data().try_to_vec::<f32>().unwrap();
        v.extend(
            layer
                .bias
                .as_ref()
                .unwrap()
                .val()
                .into_data()
                .try_to_vec::<f32>()
                .unwrap(),
        );
        v
    }

    fn grads(layer: &Linear, x: &Tensor<2>) -> GradientsParams {
        let loss = layer.forward(x.clone()).powi_scalar(2).sum();
        GradientsParams::from_grads(loss.backward(), layer)
    }

    #[test]
    fn steps_equal_burns_adam() {
        let device = Device::flex().autodiff();
        device.seed(7);
        let layer = LinearConfig::new(3, 2).init(&device);
        let x = Tensor::<2>::from_data([[0.5, -1.0, 2.0], [1.5, 0.25, -0.75]], &device);
        let (mut ours, mut theirs) = (layer.clone(), layer);
        let mut adam = Adam::new(1e-8);
        let mut reference = AdamConfig::new().with_epsilon(1e-8).init();
        for _ in 0..5 {
            let g = grads(&ours, &x);
            ours = adam.step(0.01, ours, g);
            let g = grads(&theirs, &x);
            theirs = reference.step(0.01, theirs, g);
        }
        let (a, b) = (values(&ours), values(&theirs));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-6, "{a:?} vs {b:?}");
        }
        assert_ne!(a, values(&LinearConfig::new(3, 2).init(&device)));
        assert_eq!(adam.time(), 5);
    }

    /// A 2 → 2 layer after one Adam step, with its input, the optimizer and its state bytes.
    fn after_one_step() -> (Device, Linear, Tensor<2>, Adam, Vec<u8>) {
        let device = Device::flex().autodiff();
        device.seed(3);
        let layer = LinearConfig::new(2, 2).init(&device);
        let x = Tensor::<2>::from_data([[1.0, -2.0]], &device);
        let mut adam = Adam::new(1e-8);
        let g = grads(&layer, &x);
        let layer = adam.step(0.1, layer, g);
        let bytes = crate::block_on(adam.state()).unwrap();
        (device, layer, x, adam, bytes)
    }

    #[test]
    fn the_state_round_trips_and_a_resumed_step_matches() {
        let (device, layer, x, mut adam, bytes) = after_one_step();
        let mut loaded = Adam::load(1e-8, &bytes, &layer, &device).unwrap();
        assert_eq!(crate::block_on(loaded.state()).unwrap(), bytes);
        let g = grads(&layer, &x);
        let a = adam.step(0.1, layer.clone(), g);
        let g = grads(&layer, &x);
        let b = loaded.step(0.1, layer, g);
        assert_eq!(values(&a), values(&b));
    }

    #[test]
    fn bad_state_bytes_are_errors() {
        let (device, layer, _, _, bytes) = after_one_step();
        let short = Adam::load(1e-8, &bytes[..bytes.len() - 3], &layer, &device);
        assert!(matches!(short, Err(TrainError::Corrupted(m)) if m.contains("ends early")));
        let other = LinearConfig::new(2, 3).init(&device);
        let mismatch = Adam::load(1e-8, &bytes, &other, &device);
        assert!(matches!(mismatch, Err(TrainError::Mismatch(_))));
        let mut long = bytes.clone();
        long.push(0);
        assert!(Adam::load(1e-8, &long, &layer, &device).is_err());
    }
}
