//! The convolutional state encoder for camera images.
//!
//! The default is Miniworld's PPO CNN for its 80×60 observations, the 3-layer CNN with ReLU the
//! paper names: `Conv(3→32, 5×5, /2) → ReLU → Conv(32→32, 5×5, /2) → ReLU →
//! Conv(32→32, 4×4, /2) → ReLU`, no padding, giving `32 × 5 × 7 = 1120` features for a
//! `60 × 80` image (`60 → 28 → 12 → 5` rows, `80 → 38 → 17 → 7` columns).
//!
//! [`CnnEncoder::forward_with`] hands every layer's (post-ReLU) output to a hook before the
//! next layer reads it: that is where FiLM modulates chosen layers.

use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{Initializer, PaddingConfig2d};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::conv::{ConvImpl, conv2d_relu};
use crate::error::PolicyError;
use crate::input::{OBS_CHANNELS, OBS_HEIGHT, OBS_WIDTH};

/// The CNN's layout; the defaults are Miniworld's PPO CNN for 80×60 RGB.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CnnConfig {
    /// Input channels (3: RGB).
    pub in_channels: usize,
    /// Input height in pixels (60).
    pub height: usize,
    /// Input width in pixels (80).
    pub width: usize,
    /// Output channels of each conv layer, first to last ([32, 32, 32]).
    pub channels: Vec<usize>,
    /// Square kernel size of each layer ([5, 5, 4]).
    pub kernels: Vec<usize>,
    /// Stride of each layer ([2, 2, 2]); no padding.
    pub strides: Vec<usize>,
    /// Which convolution runs (`auto`: siams's im2col on the CPU backend, burn's elsewhere;
    /// `burn`: burn's everywhere). Both compute the same function.
    pub conv: ConvImpl,
}

impl Default for CnnConfig {
    fn default() -> Self {
        CnnConfig {
            in_channels: OBS_CHANNELS,
            height: OBS_HEIGHT,
            width: OBS_WIDTH,
            channels: vec![32, 32, 32],
            kernels: vec![5, 5, 4],
            strides: vec![2, 2, 2],
            conv: ConvImpl::Auto,
        }
    }
}

impl CnnConfig {
    /// The `[channels, height, width]` after each layer, or why the layout does not fit.
    pub fn layer_shapes(&self) -> Result<Vec<[usize; 3]>, PolicyError> {
        let n = self.channels.len();
        if n == 0 || self.kernels.len() != n || self.strides.len() != n {
            return Err(PolicyError::Config(format!(
                "the CNN needs one kernel and one stride per layer and at least one layer \
                 (channels {}, kernels {}, strides {})",
                n,
                self.kernels.len(),
                self.strides.len()
            )));
        }
        if self.in_channels == 0 {
            return Err(PolicyError::Config("the CNN needs input channels".into()));
        }
        let (mut h, mut w) = (self.height, self.width);
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let (c, k, s) = (self.channels[i], self.kernels[i], self.strides[i]);
            if c == 0 || k == 0 || s == 0 || k > h || k > w {
                return Err(PolicyError::Config(format!(
                    "CNN layer {i} (channels {c}, kernel {k}, stride {s}) does not fit its \
                     {h}×{w} input"
                )));
            }
            h = (h - k) / s + 1;
            w = (w - k) / s + 1;
            out.push([c, h, w]);
        }
        Ok(out)
    }

    /// The last layer's `[channels, height, width]`.
    pub fn output_shape(&self) -> Result<[usize; 3], PolicyError> {
        let shapes = self.layer_shapes()?;
        Ok(shapes[shapes.len() - 1])
    }

    /// Builds the encoder on `device`.
    pub fn init(&self, device: &Device) -> Result<CnnEncoder, PolicyError> {
        let shapes = self.layer_shapes()?;
        let mut convs = Vec::with_capacity(shapes.len());
        let mut cin = self.in_channels;
        for (i, shape) in shapes.iter().enumerate() {
            let (c, k, s) = (shape[0], self.kernels[i], self.strides[i]);
            convs.push(
                Conv2dConfig::new([cin, c], [k, k])
                    .with_stride([s, s])
                    .with_padding(PaddingConfig2d::Valid)
                    .with_initializer(Initializer::KaimingUniform {
                        gain: 1.0 / 3.0f64.sqrt(),
                        fan_out_only: false,
                    })
                    .init(device),
            );
            cin = c;
        }
        Ok(CnnEncoder {
            convs,
            input_shape: [self.in_channels, self.height, self.width],
            layer_shapes: shapes,
            conv: self.conv,
        })
    }
}

/// A stack of conv layers, each followed by ReLU (see the module docs).
#[derive(Module, Debug)]
pub struct CnnEncoder {
    /// The conv layers, first to last.
    pub convs: Vec<Conv2d>,
    /// `[channels, height, width]` of the input.
    #[module(skip)]
    input_shape: [usize; 3],
    /// `[channels, height, width]` after each layer.
    #[module(skip)]
    layer_shapes: Vec<[usize; 3]>,
    /// Which convolution runs.
    #[module(skip)]
    conv: ConvImpl,
}

impl CnnEncoder {
    /// How many conv layers it has.
    pub fn num_layers(&self) -> usize {
        self.convs.len()
    }

    /// The input's `[channels, height, width]`.
    pub fn input_shape(&self) -> [usize; 3] {
        self.input_shape
    }

    /// `[channels, height, width]` after each layer.
    pub fn layer_shapes(&self) -> &[[usize; 3]] {
        &self.layer_shapes
    }

    /// The channels of each layer's output (what FiLM's α and β scale and shift).
    pub fn layer_channels(&self) -> Vec<usize> {
        self.layer_shapes.iter().map(|s| s[0]).collect()
    }

    /// The flattened output length (`C · H · W` of the last layer; 1120 by default).
    pub fn output_len(&self) -> usize {
        let [c, h, w] = self.layer_shapes[self.layer_shapes.len() - 1];
        c * h * w
    }

    /// Runs the layers on `x` `[B, C, H, W]`, passing each layer's post-ReLU output through
    /// `hook(layer, features)` before the next layer; returns the last (hooked) feature map.
    pub fn forward_with(
        &self,
        x: Tensor<4>,
        mut hook: impl FnMut(usize, Tensor<4>) -> Tensor<4>,
    ) -> Tensor<4> {
        let mut h = x;
        for (i, conv) in self.convs.iter().enumerate() {
            h = hook(i, conv2d_relu(conv, h, self.conv));
        }
        h
    }

    /// The un-modulated last feature map `[B, C, H, W]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        self.forward_with(x, |_, f| f)
    }

    /// Every layer's output, first to last (for inspection and visualisation).
    pub fn forward_layers(&self, x: Tensor<4>) -> Vec<Tensor<4>> {
        let mut out = Vec::with_capacity(self.convs.len());
        self.forward_with(x, |_, f| {
            out.push(f.clone());
            f
        });
        out
    }

    /// The last feature map flattened to `[B, C · H · W]`, with the hook as in
    /// [`forward_with`](Self::forward_with).
    pub fn forward_flat_with(
        &self,
        x: Tensor<4>,
        hook: impl FnMut(usize, Tensor<4>) -> Tensor<4>,
    ) -> Tensor<2> {
        self.forward_with(x, hook).flatten(1, 3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn miniworld_cnn_gives_32_by_5_by_7_for_60_by_80() {
        let config = CnnConfig::default();
        assert_eq!(
            config.layer_shapes().unwrap(),
            [[32, 28, 38], [32, 12, 17], [32, 5, 7]]
        );
        let device = Device::flex();
        let cnn = config.init(&device).unwrap();
        assert_eq!(cnn.output_len(), 1120);
        let x = Tensor::<4>::ones([2, 3, 60, 80], &device).mul_scalar(0.5);
        assert_eq!(cnn.forward(x.clone()).dims(), [2, 32, 5, 7]);
        let layers = cnn.forward_layers(x.clone());
        assert_eq!(layers.len(), 3);
        assert_eq!(layers[0].dims(), [2, 32, 28, 38]);
        assert_eq!(layers[1].dims(), [2, 32, 12, 17]);
        assert_eq!(cnn.forward_flat_with(x, |_, f| f).dims(), [2, 1120]);
    }

    #[test]
    fn bad_layouts_are_refused() {
        let too_big = CnnConfig {
            kernels: vec![5, 5, 40],
            ..CnnConfig::default()
        };
        assert!(matches!(
            too_big.layer_shapes(),
            Err(PolicyError::Config(_))
        ));
        let ragged = CnnConfig {
            strides: vec![2, 2],
            ..CnnConfig::default()
        };
        assert!(ragged.init(&Device::flex()).is_err());
    }

    #[test]
    fn config_round_trips_through_json() {
        let config = CnnConfig::default();
        let json = serde_json::to_string(&config).unwrap();
        assert_eq!(serde_json::from_str::<CnnConfig>(&json).unwrap(), config);
        let partial: CnnConfig = serde_json::from_str(r#"{"channels":[16,16,16]}"#).unwrap();
        assert_eq!(partial.kernels, [5, 5, 4]);
    }
}
