//! Walks over every parameter: global gradient-norm clipping, as PyTorch's
//! `clip_grad_norm_`, and the parameter sum the trainer's divergence test reads back.
//!
//! burn's `GradientClipping::Norm` clips each parameter's
//! gradient by its own norm. PPO (CleanRL, torch-ac) clips the norm of *all* gradients taken
//! together: `total = ‖(g_1, …, g_k)‖₂`, and every gradient is scaled by
//! `min(1, max_norm / (total + 1e-6))`.
//!
//! burn 0.22.1 has no iterator over a [`GradientsParams`]; its entries are keyed by
//! [`ParamId`](burn::module::ParamId), so the clipper walks the module with a
//! [`ModuleVisitor`] (each float parameter gives its id and rank) and reads
//! (`GradientsParams::get`), removes and re-registers each gradient. Everything stays a tensor
//! op: no data is read back.

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::Tensor;

/// PyTorch's ε in `max_norm / (total_norm + ε)`.
const NORM_EPS: f32 = 1e-6;

struct SquaredNorm<'a> {
    grads: &'a GradientsParams,
    total: Option<Tensor<1>>,
}

impl ModuleVisitor for SquaredNorm<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.get::<D>(param.id) {
            let sq = g.square().sum();
            self.total = Some(match self.total.take() {
                Some(t) => t + sq,
                None => sq,
            });
        }
    }
}

struct Scale<'a> {
    grads: &'a mut GradientsParams,
    coef: Tensor<1>,
}

impl ModuleVisitor for Scale<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.remove::<D>(param.id) {
            let coef = self.coef.clone().reshape([1; D]);
            self.grads.register::<D>(param.id, g * coef);
        }
    }
}

/// Scales all of `module`'s gradients in `grads` so that their global L2 norm is at most
/// `max_norm`; returns the norm before clipping (`[1]`), or `None` when there are no
/// gradients.
pub fn clip_grad_norm<M: Module>(
    module: &M,
    grads: &mut GradientsParams,
    max_norm: f32,
) -> Option<Tensor<1>> {
    let mut norm = SquaredNorm { grads, total: None };
    module.visit(&mut norm);
    let total = norm.total?.sqrt();
    let coef = total
        .clone()
        .add_scalar(NORM_EPS)
        .recip()
        .mul_scalar(max_norm)
        .clamp_max(1.0);
    module.visit(&mut Scale { grads, coef });
    Some(total)
}

struct ParameterSum {
    total: Option<Tensor<1>>,
}

impl ModuleVisitor for ParameterSum {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let sum = param.val().inner().sum();
        self.total = Some(match self.total.take() {
            Some(t) => t + sum,
            None => sum,
        });
    }
}

/// The sum of every float parameter of `module` (`[1]`, a tensor op: nothing is read back),
/// or `None` for a module without parameters. It is finite exactly when every parameter is
/// finite and their sum does not overflow: the trainer's test for divergence.
pub fn parameter_sum<M: Module>(module: &M) -> Option<Tensor<1>> {
    let mut sum = ParameterSum { total: None };
    module.visit(&mut sum);
    sum.total
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::nn::{Linear, LinearConfig};
    use burn::tensor::Device;

    fn grads_for(layer: &Linear, weight: [[f32; 2]; 2], bias: [f32; 2]) -> GradientsParams {
        let device = Device::flex();
        let mut grads = GradientsParams::new();
        grads.register(layer.weight.id, Tensor::<2>::from_data(weight, &device));
        let bias_param = layer.bias.as_ref().unwrap();
        grads.register(bias_param.id, Tensor::<1>::from_data(bias, &device));
        grads
    }

    fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
        t.into_data().try_to_vec::<f32>().unwrap()
    }

    #[test]
    fn the_global_norm_is_clipped_to_the_maximum() {
        let layer = LinearConfig::new(2, 2).init(&Device::flex());
        // Weight gradient (3, 0, 0, 0), bias gradient (0, 4): global norm 5.
        let mut grads = grads_for(&layer, [[3.0, 0.0], [0.0, 0.0]], [0.0, 4.0]);
        let norm = clip_grad_norm(&layer, &mut grads, 1.0).unwrap();
        assert!((values(norm)[0] - 5.0).abs() < 1e-5);
        let w = values(grads.get::<2>(layer.weight.id).unwrap());
        let b = values(grads.get::<1>(layer.bias.as_ref().unwrap().id).unwrap());
        let expect_w = [0.6, 0.0, 0.0, 0.0];
        let expect_b = [0.0, 0.8];
        for (x, y) in w.iter().zip(expect_w).chain(b.iter().zip(expect_b)) {
            assert!((x - y).abs() < 1e-5, "{w:?} {b:?}");
        }
        // Each tensor alone would have been left alone by a per-tensor limit of 5.
        let total: f32 = w.iter().chain(&b).map(|x| x * x).sum::<f32>().sqrt();
        assert!((total - 1.0).abs() < 1e-5);
    }

    #[test]
    fn small_gradients_are_left_alone() {
        let layer = LinearConfig::new(2, 2).init(&Device::flex());
        let mut grads = grads_for(&layer, [[0.1, -0.2], [0.3, 0.0]], [0.05, 0.0]);
        clip_grad_norm(&layer, &mut grads, 0.5).unwrap();
        let w = values(grads.get::<2>(layer.weight.id).unwrap());
        for (x, y) in w.iter().zip([0.1, -0.2, 0.3, 0.0]) {
            assert!((x - y).abs() < 1e-6);
        }
        assert!(clip_grad_norm(&layer, &mut GradientsParams::new(), 0.5).is_none());
    }
}
