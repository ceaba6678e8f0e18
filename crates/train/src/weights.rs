//! A policy's weights as bytes: burnpack (burn's `ModuleRecord`), written from any device in one
//! async read and loaded after a check that every tensor is f32 — the checkpoint's and the
//! policy file's `MODL` section.

use burn::module::Module;
use burn::store::ModuleRecord;
use burn::tensor::{Bytes, DType, Device, Transaction};

use siams_policy::{ActionHead, ActorCritic};

use crate::params::{ReplaceValues, flat_tensors};
use crate::rollout::floats_of;
use crate::{TrainConfig, TrainError};

/// `model` with the weights section `bytes` loaded (a mismatch names `config`'s policy).
pub(crate) fn load_weights(
    model: ActorCritic,
    bytes: Vec<u8>,
    config: &TrainConfig,
) -> Result<ActorCritic, TrainError> {
    // Shared, so that the check reads the same buffer as the record (a clone is a count).
    let bytes = Bytes::from_bytes_vec(bytes).shared();
    check_all_f32(bytes.clone())?;
    let record = ModuleRecord::from_bytes(bytes).map_err(weights_do_not_read)?;
    let head = match model.config().action {
        ActionHead::Gaussian { std, .. } => format!(" and the {std} Gaussian σ"),
        ActionHead::Categorical { .. } => String::new(),
    };
    model.try_load_record(record).map_err(|e| {
        TrainError::Mismatch(format!(
            "the weights do not fit a {:?} policy with {:?} observations{head}: {e}",
            config.method, config.obs
        ))
    })
}

/// The error of a weights section that is not burnpack.
fn weights_do_not_read(e: impl std::fmt::Display) -> TrainError {
    TrainError::Corrupted(format!("the weights do not read: {e}"))
}

/// Refuses a weights section holding a tensor of another type than f32, the only one siams
/// writes: burn's record loader panics on an integer or boolean tensor where a float
/// parameter goes (a fuzzer's find), and would keep a float one of another width.
fn check_all_f32(bytes: Bytes) -> Result<(), TrainError> {
    let tensors = burn_pack::Reader::from_bytes(bytes)
        .and_then(burn_pack::Reader::into_tensors)
        .map_err(weights_do_not_read)?;
    match tensors.iter().find(|t| t.dtype != DType::F32) {
        Some(t) => Err(TrainError::Corrupted(format!(
            "the weights hold `{}` as {:?}, not f32",
            t.name, t.dtype
        ))),
        None => Ok(()),
    }
}

/// The burnpack bytes of `model`'s weights, read from any device in one async transaction.
pub(crate) async fn weights_bytes(
    model: &siams_policy::ActorCritic,
) -> Result<Vec<u8>, TrainError> {
    let mut tx = Transaction::default();
    for t in flat_tensors(model) {
        tx = tx.register(t);
    }
    let values = tx
        .execute_async()
        .await
        .map_err(TrainError::device)?
        .into_iter()
        .map(floats_of)
        .collect::<Result<Vec<_>, _>>()?;
    let copy = model.clone().map(&mut ReplaceValues {
        values: values.into_iter(),
        device: Device::flex(),
        require_grad: false,
    });
    copy.into_record()
        .into_bytes()
        .map(|b| b.to_vec())
        .map_err(|e| TrainError::Corrupted(format!("weights do not serialise: {e}")))
}
