//! Walking a policy's parameters (float tensors) in module order, the order every copy of a
//! policy shares: materialising and numbering them when a policy is built, flattening and
//! counting them for the helper workers (`shards.rs`) and the weights' bytes (`weights.rs`),
//! replacing their values while keeping their ids (a copy of the weights on flex in
//! `weights.rs`, a helper's policy in `shards.rs`), and reading and registering a shard's
//! gradient by parameter. Every `ModuleVisitor` and `ModuleMapper` over whole policies is here;
//! the gradient clip's and Adam's own walks stay with them (`clip.rs`, `adam.rs`).

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param, ParamId};
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};

use siams_policy::ActorCritic;

/// Materialises every lazily initialised parameter, in module order.
pub(crate) struct Materialise;

impl ModuleVisitor for Materialise {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let _ = param.val();
    }
}

/// Gives the parameters the ids 0, 1, 2, … in module order. burn draws fresh ids for every
/// module built, and checkpoints key the weights and Adam's moments by id, so without this two
/// runs with the same seed would write different bytes.
#[derive(Default)]
pub(crate) struct NumberParams(u64);

impl ModuleMapper for NumberParams {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let (_, tensor, mapper) = param.consume();
        let id = ParamId::from(self.0);
        self.0 += 1;
        Param::from_mapped_value(id, tensor, mapper)
    }
}

/// Every parameter of `model` in module order, flattened.
pub(crate) fn parameters(model: &ActorCritic) -> Vec<Vec<f32>> {
    struct Collect(Vec<Vec<f32>>);
    impl ModuleVisitor for Collect {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let values = param
                .val()
                .into_data()
                .try_into_vec::<f32>()
                .unwrap_or_default();
            self.0.push(values);
        }
    }
    let mut collect = Collect(Vec::new());
    model.visit(&mut collect);
    collect.0
}

/// How many parameters (tensors) `model` has.
pub(crate) fn parameter_count(model: &ActorCritic) -> usize {
    struct Count(usize);
    impl ModuleVisitor for Count {
        fn visit_float<const D: usize>(&mut self, _: &Param<Tensor<D>>) {
            self.0 += 1;
        }
    }
    let mut count = Count(0);
    model.visit(&mut count);
    count.0
}

/// Replaces each float parameter, in module order, by the values given (on `device`, tracked
/// for gradients when `require_grad`), keeping its id: a copy of the weights read on flex here,
/// a helper's policy given the trainer's parameters in `shards.rs`.
pub(crate) struct ReplaceValues {
    /// One parameter's values after another.
    pub values: std::vec::IntoIter<Vec<f32>>,
    /// Where the new values live.
    pub device: Device,
    /// Whether they are tracked for gradients.
    pub require_grad: bool,
}

impl ModuleMapper for ReplaceValues {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let (id, tensor, mapper) = param.consume();
        let shape = tensor.shape();
        let values = self.values.next().unwrap_or_default();
        let mut value = Tensor::from_data(TensorData::new(values, shape), &self.device);
        if self.require_grad {
            value = value.require_grad();
        }
        Param::from_mapped_value(id, value, mapper)
    }
}

/// Every parameter of `model` in module order, reshaped to one dimension (still on its device:
/// for one read of them all).
pub(crate) fn flat_tensors(model: &ActorCritic) -> Vec<Tensor<1>> {
    struct Flatten(Vec<Tensor<1>>);
    impl ModuleVisitor for Flatten {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let t = param.val();
            let n = t.shape().num_elements();
            self.0.push(t.reshape([n]));
        }
    }
    let mut flatten = Flatten(Vec::new());
    model.visit(&mut flatten);
    flatten.0
}

/// `grads`' gradient of each parameter of `model` in module order, flattened (`None` where
/// the loss does not reach the parameter).
pub(crate) fn gradient_values(
    model: &ActorCritic,
    grads: &GradientsParams,
) -> Vec<Option<Vec<f32>>> {
    struct Read<'a>(&'a GradientsParams, Vec<Option<Vec<f32>>>);
    impl ModuleVisitor for Read<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let g = self.0.get::<D>(param.id);
            self.1
                .push(g.map(|g| g.into_data().try_into_vec::<f32>().unwrap_or_default()));
        }
    }
    let mut read = Read(grads, Vec::new());
    model.visit(&mut read);
    read.1
}

/// The gradients `values` (per parameter of `model` in module order, as [`gradient_values`]
/// gives them) as burn's, on `device`, for clipping and Adam.
pub(crate) fn gradients_from_values(
    model: &ActorCritic,
    values: Vec<Option<Vec<f32>>>,
    device: &Device,
) -> GradientsParams {
    struct Register<'a> {
        grads: std::vec::IntoIter<Option<Vec<f32>>>,
        out: GradientsParams,
        device: &'a Device,
    }
    impl ModuleVisitor for Register<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            if let Some(Some(values)) = self.grads.next() {
                let data = TensorData::new(values, param.lazy_shape());
                self.out
                    .register::<D>(param.id, Tensor::from_data(data, self.device));
            }
        }
    }
    let mut register = Register {
        grads: values.into_iter(),
        out: GradientsParams::new(),
        device,
    };
    model.visit(&mut register);
    register.out
}
