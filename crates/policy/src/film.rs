//! FiLM: the specification-aware state modulation `E = α(c) ⊙ F + β(c)` (paper, section V-B).
//!
//! The spec encoder `f_c` is one linear layer per modulated encoder layer,
//! `Linear(SPEC_DIM → 2·C)`, whose output splits into `(Δα, β)`; the same map serves every
//! symbol (it reads only the next symbol's spec vector, so its weights are shared across
//! symbols). siams predicts `α = 1 + Δα` rather than `α` itself — the parameterisation
//! FiLM's authors recommend — so a zeroed spec encoder is exactly the identity and a freshly
//! initialised one starts near it. For conv features `α, β: [B, C]` broadcast over `H × W`;
//! for the feature-vector encoder they scale and shift each hidden unit. Modulation is applied
//! to a layer's output after its ReLU, before the next layer reads it.

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};
use siams_spec::SPEC_DIM;

/// Which of the state encoder's layers FiLM modulates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FilmLayers {
    /// Only the last layer (the paper's choice for navigation).
    #[default]
    Last,
    /// The last two layers.
    LastTwo,
    /// Every layer (the paper's best for the 3D inspection task).
    All,
}

impl FilmLayers {
    /// The choice that modulates the last `count` layers: 1 is [`Last`](Self::Last), 2
    /// [`LastTwo`](Self::LastTwo), anything more [`All`](Self::All) (of the 3-layer encoders).
    pub fn last(count: usize) -> FilmLayers {
        match count {
            0 | 1 => FilmLayers::Last,
            2 => FilmLayers::LastTwo,
            _ => FilmLayers::All,
        }
    }

    /// The modulated layer indices of an encoder with `n` layers, in order.
    pub fn layers(self, n: usize) -> Vec<usize> {
        let first = match self {
            FilmLayers::Last => n.saturating_sub(1),
            FilmLayers::LastTwo => n.saturating_sub(2),
            FilmLayers::All => 0,
        };
        (first..n).collect()
    }
}

/// The spec encoder `f_c` and the modulation it drives (see the module docs).
#[derive(Module, Debug)]
pub struct FilmEncoder {
    /// One `Linear(SPEC_DIM → 2·C)` per modulated layer, in layer order.
    pub maps: Vec<Linear>,
    /// The encoder layer each map modulates.
    #[module(skip)]
    layers: Vec<usize>,
    /// The channels (or units) of each modulated layer.
    #[module(skip)]
    channels: Vec<usize>,
}

impl FilmEncoder {
    /// A spec encoder for the layers `which` picks of an encoder whose layers have
    /// `layer_channels` channels (or units) each.
    pub fn new(which: FilmLayers, layer_channels: &[usize], device: &Device) -> FilmEncoder {
        let layers = which.layers(layer_channels.len());
        let channels: Vec<usize> = layers.iter().map(|&l| layer_channels[l]).collect();
        let maps = channels
            .iter()
            .map(|&c| LinearConfig::new(SPEC_DIM, 2 * c).init(device))
            .collect();
        FilmEncoder {
            maps,
            layers,
            channels,
        }
    }

    /// The modulated encoder layers.
    pub fn layers(&self) -> &[usize] {
        &self.layers
    }

    /// `(α, β)`, each `[B, C]`, for encoder layer `layer` and specs `[B, SPEC_DIM]`; `None`
    /// when that layer is not modulated.
    pub fn coefficients(&self, layer: usize, spec: &Tensor<2>) -> Option<(Tensor<2>, Tensor<2>)> {
        let k = self.layers.iter().position(|&l| l == layer)?;
        let out = self.maps[k].forward(spec.clone());
        let mut halves = out.chunk(2, 1);
        let beta = halves.pop()?;
        let delta_alpha = halves.pop()?;
        Some((delta_alpha.add_scalar(1.0), beta))
    }

    /// Modulates a conv feature map `[B, C, H, W]` of encoder layer `layer` (unchanged when the
    /// layer is not modulated).
    pub fn modulate_map(&self, layer: usize, features: Tensor<4>, spec: &Tensor<2>) -> Tensor<4> {
        match self.coefficients(layer, spec) {
            Some((alpha, beta)) => {
                let [b, c] = alpha.dims();
                features * alpha.reshape([b, c, 1, 1]) + beta.reshape([b, c, 1, 1])
            }
            None => features,
        }
    }

    /// Modulates a hidden vector `[B, C]` of encoder layer `layer` (unchanged when the layer is
    /// not modulated).
    pub fn modulate_vec(&self, layer: usize, features: Tensor<2>, spec: &Tensor<2>) -> Tensor<2> {
        match self.coefficients(layer, spec) {
            Some((alpha, beta)) => features * alpha + beta,
            None => features,
        }
    }

    /// The same encoder with every weight and bias zeroed: `α = 1, β = 0` for every spec, so
    /// modulation is the identity (an ablation, and the check that FiLM alone conditions).
    pub fn zeroed(self) -> FilmEncoder {
        let maps = self
            .maps
            .into_iter()
            .map(|l| Linear {
                weight: l.weight.map(|w| w.zeros_like()),
                bias: l.bias.map(|b| b.map(|t| t.zeros_like())),
            })
            .collect();
        FilmEncoder { maps, ..self }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layer_choices() {
        assert_eq!(FilmLayers::Last.layers(3), [2]);
        assert_eq!(FilmLayers::LastTwo.layers(3), [1, 2]);
        assert_eq!(FilmLayers::All.layers(3), [0, 1, 2]);
        assert_eq!(FilmLayers::LastTwo.layers(1), [0]);
    }

    #[test]
    fn zeroed_film_is_the_identity_and_broadcasts_over_the_map() {
        let device = Device::flex();
        let film = FilmEncoder::new(FilmLayers::All, &[2, 4], &device).zeroed();
        let spec = Tensor::<2>::ones([3, SPEC_DIM], &device);
        let (alpha, beta) = film.coefficients(1, &spec).unwrap();
        assert_eq!(alpha.dims(), [3, 4]);
        assert_eq!(
            alpha.into_data().try_to_vec::<f32>().unwrap(),
            vec![1.0; 12]
        );
        assert_eq!(beta.into_data().try_to_vec::<f32>().unwrap(), vec![0.0; 12]);
        let f = Tensor::<4>::ones([3, 2, 5, 7], &device).mul_scalar(0.3);
        let m = film.modulate_map(0, f.clone(), &spec);
        assert_eq!(m.dims(), [3, 2, 5, 7]);
        m.into_data().assert_eq(&f.into_data(), true);
    }

    #[test]
    fn alpha_scales_and_beta_shifts_each_channel() {
        let device = Device::flex();
        let film = FilmEncoder::new(FilmLayers::Last, &[2], &device);
        let spec = Tensor::<2>::from_data([[0.1, 0.2, 0.3, 0.4, 0.5]], &device);
        let (alpha, beta) = film.coefficients(0, &spec).unwrap();
        let f = Tensor::<4>::ones([1, 2, 2, 3], &device);
        let m = film.modulate_map(0, f, &spec);
        let a = alpha.into_data().try_to_vec::<f32>().unwrap();
        let b = beta.into_data().try_to_vec::<f32>().unwrap();
        let m = m.into_data().try_to_vec::<f32>().unwrap();
        for c in 0..2 {
            for px in 0..6 {
                assert!((m[c * 6 + px] - (a[c] + b[c])).abs() < 1e-6);
            }
        }
        assert!(film.coefficients(1, &spec).is_none());
    }
}
