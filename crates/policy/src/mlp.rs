//! The fully connected state encoder for feature-vector observations, and a plain MLP used by
//! the heads and baselines.

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::activation::tanh;
use crate::error::PolicyError;

/// The feature-vector encoder's layout.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MlpConfig {
    /// Widths of the hidden layers, each followed by ReLU ([64, 64]).
    pub hidden: Vec<usize>,
}

impl Default for MlpConfig {
    fn default() -> Self {
        MlpConfig {
            hidden: vec![64, 64],
        }
    }
}

impl MlpConfig {
    /// Builds the encoder for `input` features on `device`.
    pub fn init(&self, input: usize, device: &Device) -> Result<MlpEncoder, PolicyError> {
        if input == 0 || self.hidden.is_empty() || self.hidden.contains(&0) {
            return Err(PolicyError::Config(format!(
                "the feature encoder needs a positive input ({input}) and at least one \
                 non-empty hidden layer ({:?})",
                self.hidden
            )));
        }
        let mut layers = Vec::with_capacity(self.hidden.len());
        let mut d = input;
        for &h in &self.hidden {
            layers.push(LinearConfig::new(d, h).init(device));
            d = h;
        }
        Ok(MlpEncoder {
            layers,
            input_len: input,
        })
    }
}

/// Linear layers with ReLU for `[B, F]` feature observations; every hidden layer's output can
/// be modulated by FiLM just as a conv layer's can.
#[derive(Module, Debug)]
pub struct MlpEncoder {
    /// The layers, first to last.
    pub layers: Vec<Linear>,
    /// The feature length it reads.
    #[module(skip)]
    input_len: usize,
}

impl MlpEncoder {
    /// How many layers it has.
    pub fn num_layers(&self) -> usize {
        self.layers.len()
    }

    /// The feature length it reads.
    pub fn input_len(&self) -> usize {
        self.input_len
    }

    /// Each layer's width (what FiLM's α and β scale and shift).
    pub fn layer_widths(&self) -> Vec<usize> {
        self.layers.iter().map(|l| l.weight.dims()[1]).collect()
    }

    /// The output width.
    pub fn output_len(&self) -> usize {
        self.layers
            .last()
            .map_or(self.input_len, |l| l.weight.dims()[1])
    }

    /// Runs the layers, passing each post-ReLU output through `hook(layer, features)`.
    pub fn forward_with(
        &self,
        x: Tensor<2>,
        mut hook: impl FnMut(usize, Tensor<2>) -> Tensor<2>,
    ) -> Tensor<2> {
        let mut h = x;
        for (i, layer) in self.layers.iter().enumerate() {
            h = hook(i, relu(layer.forward(h)));
        }
        h
    }

    /// The un-modulated output.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        self.forward_with(x, |_, f| f)
    }
}

/// The activation between a [`Mlp`]'s hidden layers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// `max(0, x)`.
    Relu,
    /// `tanh(x)`.
    Tanh,
}

/// Hidden layers with an activation, then a linear output layer (no activation): the actor and
/// critic bodies.
#[derive(Module, Debug)]
pub struct Mlp {
    /// Hidden layers.
    pub hidden: Vec<Linear>,
    /// The output layer.
    pub output: Linear,
    /// The hidden activation.
    #[module(skip)]
    activation: Activation,
}

impl Mlp {
    /// `input → hidden… → output` on `device`.
    pub fn new(
        input: usize,
        hidden: &[usize],
        output: usize,
        activation: Activation,
        device: &Device,
    ) -> Mlp {
        let mut layers = Vec::with_capacity(hidden.len());
        let mut d = input;
        for &h in hidden {
            layers.push(LinearConfig::new(d, h).init(device));
            d = h;
        }
        Mlp {
            hidden: layers,
            output: LinearConfig::new(d, output).init(device),
            activation,
        }
    }

    /// Applies the network to `[B, input]`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let mut h = x;
        for layer in &self.hidden {
            h = layer.forward(h);
            h = match self.activation {
                Activation::Relu => relu(h),
                Activation::Tanh => tanh(h),
            };
        }
        self.output.forward(h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes() {
        let device = Device::flex();
        let enc = MlpConfig::default().init(7, &device).unwrap();
        assert_eq!(enc.layer_widths(), [64, 64]);
        assert_eq!(enc.forward(Tensor::zeros([3, 7], &device)).dims(), [3, 64]);
        let mlp = Mlp::new(5, &[64, 64], 2, Activation::Tanh, &device);
        assert_eq!(mlp.forward(Tensor::zeros([4, 5], &device)).dims(), [4, 2]);
        assert!(MlpConfig { hidden: vec![] }.init(7, &device).is_err());
    }
}
