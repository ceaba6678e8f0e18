//! Whole-policy tests: shapes of every method, conditioning, gradients, large batches.

use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Distribution, Tensor};
use siams_ltl::graph::Vocabulary;
use siams_ltl::{Formula, Store};
use siams_spec::SPEC_DIM;

use crate::*;

struct Fixture {
    store: Store,
    vocab: Vocabulary,
    formulas: Vec<Formula>,
}

fn fixture() -> Fixture {
    let mut store = Store::new();
    let names = [
        "reach_bluebox",
        "reach_redbox",
        "check_letter_left",
        "check_letter_right",
    ];
    let props = names.iter().map(|n| store.prop(n).unwrap()).collect();
    let vocab = Vocabulary::new(props, DEFAULT_PROP_SLOTS).unwrap();
    let formulas = [
        "F(reach_bluebox & F(check_letter_left & F reach_redbox))",
        "F check_letter_right",
        "!reach_redbox U (check_letter_left & F reach_bluebox)",
    ]
    .iter()
    .map(|t| store.parse(t).unwrap())
    .collect();
    Fixture {
        store,
        vocab,
        formulas,
    }
}

fn config(method: Method, action: ActionHead, observation: ObservationConfig) -> PolicyConfig {
    PolicyConfig {
        method,
        action,
        observation,
        ..PolicyConfig::default()
    }
}

const GAUSSIAN: ActionHead = ActionHead::Gaussian {
    dim: 3,
    mean_scale: 1.0,
    init_log_std: 0.0,
};
const CATEGORICAL: ActionHead = ActionHead::Categorical { n: 3 };

/// A batch of `b` samples cycling over the fixture's formulas, with seeded random inputs.
fn input(fx: &Fixture, config: &PolicyConfig, b: usize, device: &Device) -> PolicyInput {
    let obs = match config.observation {
        ObservationConfig::Pixels => Obs::Pixels(Tensor::random(
            [b, 3, 60, 80],
            Distribution::Uniform(0.0, 1.0),
            device,
        )),
        ObservationConfig::State { len } => Obs::State(Tensor::random(
            [b, len],
            Distribution::Uniform(-1.0, 1.0),
            device,
        )),
    };
    let samples: Vec<Formula> = (0..b).map(|i| fx.formulas[i % fx.formulas.len()]).collect();
    let next: Vec<Option<usize>> = (0..b).map(|i| (i % 3 != 2).then_some(i % 4)).collect();
    PolicyInput {
        obs,
        spec: Tensor::random([b, SPEC_DIM], Distribution::Uniform(-1.0, 1.0), device),
        next_symbol: onehot_next(&next, config.max_symbols, device).unwrap(),
        tasks: GraphBatch::build(&fx.store, &fx.vocab, &samples, device).unwrap(),
    }
}

fn values(t: Tensor<2>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

#[test]
fn every_method_gives_the_heads_shapes() {
    let device = Device::flex();
    let fx = fixture();
    for method in Method::ALL {
        for (action, observation) in [
            (CATEGORICAL, ObservationConfig::Pixels),
            (GAUSSIAN, ObservationConfig::Pixels),
            (CATEGORICAL, ObservationConfig::State { len: 10 }),
        ] {
            let config = config(method, action, observation);
            let policy = config.init(&device).unwrap();
            let input = input(&fx, &config, 4, &device);
            let out = policy.forward(&input).unwrap();
            assert_eq!(out.value.dims(), [4], "{method:?}");
            match out.dist {
                DistParams::Categorical { logits } => {
                    assert_eq!(action, CATEGORICAL);
                    assert_eq!(logits.dims(), [4, 3], "{method:?}");
                }
                DistParams::Gaussian { mean, log_std } => {
                    assert_eq!(action, GAUSSIAN);
                    assert_eq!(mean.dims(), [4, 3], "{method:?}");
                    assert_eq!(log_std.dims(), [4, 3], "{method:?}");
                    // μ = tanh(·) stays inside the action box.
                    assert!(values(mean).iter().all(|m| m.abs() <= 1.0));
                }
            }
        }
    }
}

#[test]
fn siams_output_depends_on_the_spec_through_film_only() {
    let device = Device::flex();
    let fx = fixture();
    for film_layers in [FilmLayers::Last, FilmLayers::LastTwo, FilmLayers::All] {
        let config = PolicyConfig {
            film_layers,
            ..PolicyConfig::default()
        };
        let policy = config.init(&device).unwrap();
        let base = input(&fx, &config, 2, &device);
        let other = PolicyInput {
            spec: base.spec.clone().neg().add_scalar(0.3),
            ..base.clone()
        };
        let a = policy.embed(&base).unwrap();
        let b = policy.embed(&other).unwrap();
        let diff = values((a - b).abs()).into_iter().fold(0.0f32, f32::max);
        assert!(
            diff > 1e-4,
            "{film_layers:?}: spec changed nothing ({diff})"
        );

        // With the spec encoder zeroed (α = 1, β = 0) the state embedding is the plain CNN's.
        let Body::Siams(body) = policy.body else {
            unreachable!()
        };
        let plain = body.encoder.forward(&base.obs, None).unwrap();
        let body = SiamsBody {
            film: body.film.zeroed(),
            ..body
        };
        let z1 = body.forward(&base).unwrap();
        let z2 = body.forward(&other).unwrap();
        z1.clone().into_data().assert_eq(&plain.into_data(), true);
        z1.into_data().assert_eq(&z2.into_data(), true);
    }
}

#[test]
fn task_embedding_of_a_sample_is_its_formula_alone() {
    let device = Device::flex();
    let fx = fixture();
    let config = PolicyConfig::default();
    let policy = config.init(&device).unwrap();
    let batch = input(&fx, &config, 6, &device);
    assert_eq!(batch.tasks.samples(), 6);
    assert_eq!(batch.tasks.graphs(), 3);
    let all = values(policy.task_embedding(&batch));
    for i in 0..6 {
        let alone =
            GraphBatch::build(&fx.store, &fx.vocab, &[fx.formulas[i % 3]], &device).unwrap();
        let one = values(policy.gnn.forward(&alone));
        for j in 0..32 {
            assert!((all[i * 32 + j] - one[j]).abs() < 1e-5);
        }
    }
}

/// One Adam step on `−mean log π(target)` lowers that loss.
fn adam_step_lowers_the_loss(method: Method, action: ActionHead) {
    let device = Device::flex().autodiff();
    let fx = fixture();
    let config = config(method, action, ObservationConfig::Pixels);
    let mut policy = config.init(&device).unwrap();
    let input = input(&fx, &config, 4, &device);
    let target = match action {
        ActionHead::Categorical { .. } => Actions::discrete(&[0, 1, 2, 1], &device),
        ActionHead::Gaussian { .. } => Actions::continuous(
            &[
                0.5, -0.5, 0.2, 0.1, 0.0, -0.3, 0.9, 0.4, -0.8, 0.3, 0.3, 0.3,
            ],
            3,
            &device,
        )
        .unwrap(),
    };
    let loss = |policy: &ActorCritic| {
        let out = policy.forward(&input).unwrap();
        out.dist.log_prob(&target).unwrap().mean().neg()
    };
    let before = loss(&policy);
    let grads = before.backward();
    if let Some(log_std) = &policy.log_std {
        let g = log_std.val().grad(&grads).expect("log σ has a gradient");
        assert!(g.abs().sum().into_scalar::<f32>() > 0.0);
    }
    let grads = GradientsParams::from_grads(grads, &policy);
    let mut adam = AdamConfig::new().with_epsilon(1e-8).init();
    policy = adam.step(1e-3, policy, grads);
    let before = before.into_scalar::<f32>();
    let after = loss(&policy).into_scalar::<f32>();
    assert!(after < before, "{method:?} {action:?}: {before} → {after}");
}

#[test]
fn adam_lowers_the_loss_categorical() {
    for method in Method::ALL {
        adam_step_lowers_the_loss(method, CATEGORICAL);
    }
}

#[test]
fn adam_lowers_the_loss_gaussian() {
    for method in Method::ALL {
        adam_step_lowers_the_loss(method, GAUSSIAN);
    }
}

#[test]
fn a_batch_of_256_pixel_samples_runs() {
    let device = Device::flex();
    let fx = fixture();
    let config = PolicyConfig::default();
    let policy = config.init(&device).unwrap();
    let input = input(&fx, &config, 256, &device);
    assert_eq!(input.tasks.graphs(), 3);
    let out = policy.forward(&input).unwrap();
    assert_eq!(out.value.dims(), [256]);
    let DistParams::Categorical { logits } = out.dist else {
        unreachable!()
    };
    assert!(values(logits).iter().all(|x| x.is_finite()));
}

#[test]
fn shape_errors_name_the_tensor() {
    let device = Device::flex();
    let fx = fixture();
    let config = PolicyConfig::default();
    let policy = config.init(&device).unwrap();
    let good = input(&fx, &config, 2, &device);
    let err = |input: PolicyInput| policy.forward(&input).unwrap_err().to_string();

    let msg = err(PolicyInput {
        obs: Obs::Pixels(Tensor::zeros([2, 3, 80, 60], &device)),
        ..good.clone()
    });
    assert!(
        msg.contains("obs (pixels)") && msg.contains("[B, 3, 60, 80]"),
        "{msg}"
    );
    let msg = err(PolicyInput {
        spec: Tensor::zeros([3, SPEC_DIM], &device),
        ..good.clone()
    });
    assert!(msg.contains("`spec`") && msg.contains("[2, 5]"), "{msg}");
    let msg = err(PolicyInput {
        next_symbol: Tensor::zeros([2, 4], &device),
        ..good.clone()
    });
    assert!(msg.contains("next_symbol"), "{msg}");
    let msg = err(PolicyInput {
        obs: Obs::State(Tensor::zeros([2, 7], &device)),
        ..good.clone()
    });
    assert!(msg.contains("configured for Pixels"), "{msg}");
    let small = Vocabulary::new(fx.vocab_props(), 4).unwrap();
    let msg = err(PolicyInput {
        tasks: GraphBatch::build(&fx.store, &small, &fx.formulas[..2], &device).unwrap(),
        ..good
    });
    assert!(msg.contains("tasks.features"), "{msg}");
}

impl Fixture {
    fn vocab_props(&self) -> Vec<siams_ltl::Prop> {
        [
            "reach_bluebox",
            "reach_redbox",
            "check_letter_left",
            "check_letter_right",
        ]
        .iter()
        .map(|n| self.store.lookup_prop(n).unwrap())
        .collect()
    }
}

#[test]
fn config_serde_defaults_and_method_names() {
    let config = PolicyConfig::default();
    assert_eq!(config.vocab_size, 23);
    let json = serde_json::to_string(&config).unwrap();
    assert_eq!(serde_json::from_str::<PolicyConfig>(&json).unwrap(), config);
    let arm: PolicyConfig = serde_json::from_str(
        r#"{"method":"soft_module","film_layers":"all",
            "action":{"kind":"gaussian","dim":3},
            "observation":{"kind":"state","len":12}}"#,
    )
    .unwrap();
    assert_eq!(arm.method, Method::SoftModule);
    assert_eq!(
        arm.action,
        ActionHead::Gaussian {
            dim: 3,
            mean_scale: 1.0,
            init_log_std: 0.0
        }
    );
    assert_eq!(arm.actor_hidden, [64, 64, 64]);
    assert!(serde_json::from_str::<PolicyConfig>(r#"{"methd":"care"}"#).is_err());
    assert_eq!("care".parse::<Method>(), Ok(Method::Care));
    assert!("film".parse::<Method>().is_err());
}

#[test]
fn care_attention_and_soft_module_routing_are_distributions() {
    let device = Device::flex();
    let fx = fixture();
    let care_config = config(Method::Care, CATEGORICAL, ObservationConfig::Pixels);
    let care = care_config.init(&device).unwrap();
    let batch = input(&fx, &care_config, 3, &device);
    let context = crate::baselines::context(&batch);
    let Body::Care(body) = &care.body else {
        unreachable!()
    };
    assert_eq!(body.encoders.len(), 6);
    let (weights, _) = body.attention(context.clone());
    assert_eq!(weights.dims(), [3, 6]);
    for s in values(weights.sum_dim(1)) {
        assert!((s - 1.0).abs() < 1e-5);
    }

    let soft = config(Method::SoftModule, CATEGORICAL, ObservationConfig::Pixels)
        .init(&device)
        .unwrap();
    let Body::SoftModule(body) = &soft.body else {
        unreachable!()
    };
    let z = burn::tensor::activation::relu(body.context_embed.forward(context));
    let p = body.routing(0, z);
    assert_eq!(p.dims(), [3, 2, 2]);
    for s in p.sum_dim(2).into_data().try_to_vec::<f32>().unwrap() {
        assert!((s - 1.0).abs() < 1e-5);
    }
}

/// The baselines condition on the next symbol and its spec, as SIAMS does, and on nothing
/// else of the task: every body gives the same state embedding for two batches that differ
/// only in their formulas (the GNN's embedding joins afterwards, for every method alike).
#[test]
fn no_body_reads_the_task_beyond_its_next_symbol() {
    let device = Device::flex();
    let fx = fixture();
    for method in Method::ALL {
        let config = config(method, CATEGORICAL, ObservationConfig::Pixels);
        let model = config.init(&device).unwrap();
        let batch = input(&fx, &config, 3, &device);
        let mut other = batch.clone();
        let reversed: Vec<Formula> = (0..3)
            .map(|i| fx.formulas[(i + 1) % fx.formulas.len()])
            .collect();
        other.tasks = GraphBatch::build(&fx.store, &fx.vocab, &reversed, &device).unwrap();
        assert_ne!(
            values(model.task_embedding(&batch)),
            values(model.task_embedding(&other)),
            "{method:?}: the two batches' tasks differ"
        );
        assert_eq!(
            values(model.body.forward(&batch).unwrap()),
            values(model.body.forward(&other).unwrap()),
            "{method:?}"
        );
    }
}
