//! The policy's tanh, computed the same way natively and in wasm.
//!
//! burn-flex's tanh is `f32::tanh`: glibc's natively and compiler-builtins' port of musl's
//! libm in wasm. The two differ by up to 3 ulps on 0.77 % of the `f32` in [−20, 20], so the
//! same seed trained the critic and the GNN on different numbers in the page, and the wasm one
//! (scalar, through `expm1f`) was a sixth of the page's time on `state` observations. On the
//! Flex backend [`tanh`] runs [`siams_kernels::tanh::tanh`] instead, one vectorisable loop in
//! `f64` whose result does not depend on the target, with a backward of its own; every other
//! backend (WebGPU, wgpu) uses burn's tanh.

mod flex;

use burn::backend::Dispatch;
use burn::tensor::{DType, Device, Tensor};

use self::flex::TanhBackend;

/// `tanh(x)`, elementwise (see the module docs for how).
pub fn tanh<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    if x.device().inner() == Device::flex() && x.dtype() == DType::F32 {
        Tensor::from_dispatch(<Dispatch as TanhBackend>::portable_tanh(x.into_dispatch()))
    } else {
        burn::tensor::activation::tanh(x)
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::{Distribution, Tensor};

    use super::*;

    /// The output and the input's gradient of `Σ f(x) ⊙ r`.
    fn run(f: fn(Tensor<3>) -> Tensor<3>, x: &Tensor<3>, r: &Tensor<3>) -> [Vec<f32>; 2] {
        let x = x.clone().require_grad();
        let out = f(x.clone());
        let grads = (out.clone() * r.clone()).sum().backward();
        let read = |t: Tensor<3>| t.into_data().try_to_vec::<f32>().unwrap();
        [read(out), read(x.grad(&grads).unwrap())]
    }

    #[test]
    fn equals_burns_tanh_forward_and_backward() {
        let device = Device::flex().autodiff();
        let x = Tensor::<3>::random([4, 7, 9], Distribution::Normal(0.0, 3.0), &device);
        let r = Tensor::<3>::random([4, 7, 9], Distribution::Normal(0.0, 1.0), &device);
        let ours = run(tanh, &x, &r);
        let burns = run(burn::tensor::activation::tanh, &x, &r);
        for (what, (a, b)) in ["output", "∂x"].iter().zip(ours.iter().zip(&burns)) {
            for (i, (p, q)) in a.iter().zip(b).enumerate() {
                assert!((p - q).abs() <= 1e-6, "{what}[{i}]: {p} vs burn's {q}");
            }
        }
    }

    #[test]
    fn runs_without_autodiff_and_on_permuted_tensors() {
        let device = Device::flex();
        let x = Tensor::<2>::random([5, 3], Distribution::Normal(0.0, 2.0), &device);
        let ours = tanh(x.clone().transpose())
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        let want: Vec<f32> = x
            .transpose()
            .into_data()
            .try_to_vec::<f32>()
            .unwrap()
            .into_iter()
            .map(siams_kernels::tanh::tanh)
            .collect();
        assert_eq!(ours, want);
    }
}
