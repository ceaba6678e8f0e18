//! Trainer-level tests: steps, tests, evaluation and checkpoints on tiny configurations.

use burn::module::Module;
use burn::tensor::{Bytes, DType, Device};
use siams_env::ObsMode;
use siams_ltl::Store;
use siams_policy::{GraphBatch, Method, Obs, PolicyInput, onehot_next, spec_tensor};

use crate::*;

pub(crate) fn tiny(method: Method) -> TrainConfig {
    TrainConfig {
        obs: ObsMode::State,
        method,
        seed: 5,
        total_steps: Some(64),
        ppo: PpoConfig {
            envs: 2,
            steps: 8,
            minibatch_size: 8,
            epochs: 2,
            ..PpoConfig::default()
        },
        test: TestConfig {
            episodes_per_task: 1,
            every_updates: 2,
            parallel: 4,
            ..TestConfig::default()
        },
        ..TrainConfig::default()
    }
}

/// The policy's outputs on a fixed input.
fn outputs(trainer: &Trainer) -> Vec<f32> {
    let device = Device::flex();
    let model = trainer.policy().valid();
    let mut store = Store::new();
    let vocab = trainer.config().vocabulary(&mut store).unwrap();
    let f = store
        .parse("F(reach_redbox & F check_letter_left)")
        .unwrap();
    let len = match trainer.policy_config().observation {
        siams_policy::ObservationConfig::State { len } => len,
        siams_policy::ObservationConfig::Pixels => unreachable!(),
    };
    let rows: Vec<f32> = (0..2 * len).map(|i| (i as f32 * 0.37).sin()).collect();
    let input = PolicyInput {
        obs: Obs::state_from_rows(&rows, 2, len, &device).unwrap(),
        spec: spec_tensor(&[[0.1, -0.2, 0.3, 0.0, 0.5]; 2], &device).unwrap(),
        next_symbol: onehot_next(&[Some(1), Some(2)], 8, &device).unwrap(),
        tasks: GraphBatch::build(&store, &vocab, &[f, f], &device).unwrap(),
    };
    let out = model.forward(&input).unwrap();
    let siams_policy::DistParams::Categorical { logits } = out.dist else {
        unreachable!()
    };
    let mut v = logits.into_data().try_to_vec::<f32>().unwrap();
    v.extend(out.value.into_data().try_to_vec::<f32>().unwrap());
    v
}

/// An update's losses (not its timings), bit for bit.
pub(crate) fn losses(m: &UpdateMetrics) -> [u32; 5] {
    [
        m.policy_loss,
        m.value_loss,
        m.entropy,
        m.approx_kl,
        m.grad_norm,
    ]
    .map(f32::to_bits)
}

/// The burnpack `weights` with their first tensor's type changed to `dtype` (of f32's size,
/// so that the file stays well-formed): what a fuzzer found burn's record loader panic on.
pub(crate) fn weights_retyped(weights: &[u8], dtype: DType) -> Vec<u8> {
    let reader = burn_pack::Reader::from_bytes(Bytes::from_bytes_vec(weights.to_vec())).unwrap();
    let mut tensors = reader.into_tensors().unwrap();
    let (name, _, shape, id, bytes) = tensors.remove(0).into_parts().unwrap();
    tensors.insert(0, burn_pack::Tensor::new(name, dtype, shape, id, bytes));
    burn_pack::Writer::new(tensors)
        .into_bytes()
        .unwrap()
        .to_vec()
}

mod checkpoints;
mod runs;
mod sharding;
