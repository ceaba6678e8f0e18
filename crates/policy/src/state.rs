//! The state encoder of either observation kind, with optional FiLM modulation.

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::cnn::{CnnConfig, CnnEncoder};
use crate::error::PolicyError;
use crate::film::FilmEncoder;
use crate::input::Obs;
use crate::mlp::{MlpConfig, MlpEncoder};

/// Which observations the policy reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObservationConfig {
    /// Camera images `[B, 3, 60, 80]` through the CNN (the paper's setting).
    #[default]
    Pixels,
    /// World-state vectors `[B, len]` through the MLP encoder.
    State {
        /// The state vector's length.
        len: usize,
    },
}

/// A CNN for pixels or an MLP for state vectors; both output `[B, output_len]`.
#[derive(Module, Debug)]
pub enum StateEncoder {
    /// For camera images.
    Cnn(CnnEncoder),
    /// For state vectors.
    Mlp(MlpEncoder),
}

impl StateEncoder {
    /// Builds the encoder `observation` needs.
    pub fn new(
        observation: ObservationConfig,
        cnn: &CnnConfig,
        mlp: &MlpConfig,
        device: &Device,
    ) -> Result<StateEncoder, PolicyError> {
        Ok(match observation {
            ObservationConfig::Pixels => StateEncoder::Cnn(cnn.init(device)?),
            ObservationConfig::State { len } => StateEncoder::Mlp(mlp.init(len, device)?),
        })
    }

    /// The channels (conv) or units (MLP) of each layer, for FiLM.
    pub fn layer_channels(&self) -> Vec<usize> {
        match self {
            StateEncoder::Cnn(c) => c.layer_channels(),
            StateEncoder::Mlp(m) => m.layer_widths(),
        }
    }

    /// The flattened output length.
    pub fn output_len(&self) -> usize {
        match self {
            StateEncoder::Cnn(c) => c.output_len(),
            StateEncoder::Mlp(m) => m.output_len(),
        }
    }

    /// Encodes `obs` to `[B, output_len]`, modulating the layers `film` covers with `spec`.
    pub fn forward(
        &self,
        obs: &Obs,
        film: Option<(&FilmEncoder, &Tensor<2>)>,
    ) -> Result<Tensor<2>, PolicyError> {
        match (self, obs) {
            (StateEncoder::Cnn(cnn), Obs::Pixels(x)) => {
                Ok(cnn.forward_flat_with(x.clone(), |layer, f| match film {
                    Some((film, spec)) => film.modulate_map(layer, f, spec),
                    None => f,
                }))
            }
            (StateEncoder::Mlp(mlp), Obs::State(x)) => {
                Ok(mlp.forward_with(x.clone(), |layer, f| match film {
                    Some((film, spec)) => film.modulate_vec(layer, f, spec),
                    None => f,
                }))
            }
            (StateEncoder::Cnn(_), Obs::State(_)) => Err(PolicyError::Mismatch(
                "a pixels policy was given feature observations".into(),
            )),
            (StateEncoder::Mlp(_), Obs::Pixels(_)) => Err(PolicyError::Mismatch(
                "a state policy was given pixel observations".into(),
            )),
        }
    }
}
