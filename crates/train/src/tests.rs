//! Trainer-level tests: steps, tests, evaluation and checkpoints on tiny configurations.

use burn::module::Module;
use burn::tensor::{Bytes, DType, Device};
use siams_env::{ObsMode, Scenario};
use siams_ltl::Store;
use siams_policy::{GraphBatch, Method, Obs, PolicyInput, onehot_next, spec_tensor};

use crate::checkpoint::{Parts, decode, encode};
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

#[test]
fn steps_count_and_test_on_schedule() {
    let mut t = Trainer::new(tiny(Method::Siams)).unwrap();
    let m1 = t.step_blocking().unwrap();
    assert_eq!((m1.update, m1.env_steps), (1, 16));
    assert!(m1.tests.is_none() && m1.test_success.is_none());
    assert_eq!(m1.test_seconds, None, "no test, no test time");
    for x in [
        m1.policy_loss,
        m1.value_loss,
        m1.entropy,
        m1.approx_kl,
        m1.grad_norm,
    ] {
        assert!(x.is_finite(), "{m1:?}");
    }
    // Three actions: the initial entropy is close to ln 3.
    assert!(
        m1.entropy > 0.9 && m1.entropy <= 3f32.ln() + 1e-4,
        "{}",
        m1.entropy
    );
    let m2 = t.step_blocking().unwrap();
    let tests = m2.tests.as_ref().expect("a test at update 2");
    assert_eq!(tests.len(), 4, "the four level-1 tasks");
    assert!(
        tests
            .iter()
            .all(|r| r.level == 1 && (0.0..=1.0).contains(&r.success))
    );
    assert!(m2.test_success.is_some());
    assert!(m2.test_seconds.is_some_and(|s| s > 0.0), "{m2:?}");
    assert_eq!(t.curriculum().history.len(), 1);
    assert!(!t.done());
    let json = serde_json::to_value(&m2).unwrap();
    for key in [
        "update",
        "sps",
        "policy_loss",
        "clip_frac",
        "explained_variance",
        "tests",
    ] {
        assert!(json.get(key).is_some(), "{key} missing in {json}");
    }
    t.step_blocking().unwrap();
    t.step_blocking().unwrap();
    assert!(t.done());
}

#[test]
fn checkpoint_round_trip_gives_identical_outputs_and_resumes() {
    let mut t = Trainer::new(tiny(Method::Siams)).unwrap();
    t.step_blocking().unwrap();
    t.step_blocking().unwrap();
    let bytes = t.checkpoint_blocking().unwrap();
    let mut resumed = Trainer::from_checkpoint(&bytes).unwrap();
    assert_eq!(outputs(&t), outputs(&resumed));
    assert_eq!(resumed.updates(), 2);
    assert_eq!(resumed.env_steps(), 32);
    assert_eq!(resumed.curriculum(), t.curriculum());
    assert_eq!(resumed.config(), t.config());
    let m = resumed.step_blocking().unwrap();
    assert_eq!((m.update, m.env_steps), (3, 48));
    // A second checkpoint of the resumed run reads back too.
    let again = Trainer::from_checkpoint(&resumed.checkpoint_blocking().unwrap()).unwrap();
    assert_eq!(again.updates(), 3);

    let path = std::env::temp_dir().join(format!("siams-train-{}.ckpt", std::process::id()));
    resumed.save(&path).unwrap();
    assert_eq!(Trainer::load(&path).unwrap().updates(), 3);
    std::fs::remove_file(&path).ok();
    let err = Trainer::load(path.with_extension("missing")).err().unwrap();
    assert!(matches!(err, TrainError::Io { .. }), "{err}");
}

/// An update's losses (not its timings), bit for bit.
fn losses(m: &UpdateMetrics) -> [u32; 5] {
    [
        m.policy_loss,
        m.value_loss,
        m.entropy,
        m.approx_kl,
        m.grad_norm,
    ]
    .map(f32::to_bits)
}

/// Updates 3 and 4 of a 4-update run, straight through and resumed from a checkpoint after
/// update 2, and the two policies' outputs at the end.
fn straight_and_resumed(config: TrainConfig) -> [(Vec<[u32; 5]>, Vec<f32>); 2] {
    let mut straight = Trainer::new(config.clone()).unwrap();
    let mut stopped = Trainer::new(config).unwrap();
    for _ in 0..2 {
        straight.step_blocking().unwrap();
        stopped.step_blocking().unwrap();
    }
    let mut resumed = Trainer::from_checkpoint(&stopped.checkpoint_blocking().unwrap()).unwrap();
    [&mut straight, &mut resumed].map(|t| {
        let later = (0..2)
            .map(|_| losses(&t.step_blocking().unwrap()))
            .collect();
        (later, outputs(t))
    })
}

/// Regression: a run killed at a session's end and resumed departed from the same run
/// straight through (fresh episodes where the other's went on), so a grid's numbers depended
/// on where its runs were interrupted. At a fresh-episode point they are the same run.
#[test]
fn a_run_resumed_at_a_fresh_episode_point_trains_as_if_it_never_stopped() {
    let [straight, resumed] = straight_and_resumed(TrainConfig {
        fresh_episodes_every: 2,
        ..tiny(Method::Siams)
    });
    assert_eq!(straight, resumed);
    // Without them, resuming starts other episodes than the run that went on.
    let [straight, resumed] = straight_and_resumed(tiny(Method::Siams));
    assert_ne!(straight.0, resumed.0);
}

/// A run with its own `state` encoder layout trains, and its checkpoint comes back with the
/// same layout and outputs (the layout travels in the checkpoint's config).
#[test]
fn a_three_layer_state_encoder_trains_and_its_checkpoint_reads_back() {
    let config = TrainConfig {
        state_encoder: Some(vec![32, 16, 8]),
        film_layers: Some(siams_policy::FilmLayers::LastTwo),
        ..tiny(Method::Siams)
    };
    let mut t = Trainer::new(config).unwrap();
    assert!(t.step_blocking().unwrap().policy_loss.is_finite());
    let resumed = Trainer::from_checkpoint(&t.checkpoint_blocking().unwrap()).unwrap();
    assert_eq!(resumed.config().state_encoder, Some(vec![32, 16, 8]));
    assert_eq!(resumed.policy_config().mlp.hidden, [32, 16, 8]);
    assert_eq!(outputs(&t), outputs(&resumed));
}

#[test]
fn bad_checkpoints_say_what_is_wrong() {
    let t = Trainer::new(tiny(Method::Siams)).unwrap();
    let good = t.checkpoint_blocking().unwrap();
    let err = |bytes: &[u8]| Trainer::from_checkpoint(bytes).err().expect("an error");

    let not_a = TrainError::NotA {
        name: "checkpoint",
        magic: CHECKPOINT_MAGIC,
    };
    assert_eq!(err(b"PK\x03\x04 not a checkpoint"), not_a);
    assert_eq!(err(b""), not_a);
    assert!(matches!(err(&good[..20]), TrainError::Truncated { .. }));
    let cut = err(&good[..good.len() - 7]);
    assert!(matches!(
        cut,
        TrainError::Truncated { name: "checkpoint", expected, got } if expected == got + 7
    ));

    let mut version = good.clone();
    version[8..12].copy_from_slice(&7u32.to_le_bytes());
    let e = err(&version);
    assert_eq!(
        e,
        TrainError::UnsupportedVersion {
            name: "checkpoint",
            found: 7,
            supported: CHECKPOINT_VERSION,
            reason: "",
        }
    );
    assert!(e.to_string().contains("version 7"));
    // A checkpoint from before the `state` observation says why it cannot be used.
    version[8..12].copy_from_slice(&2u32.to_le_bytes());
    let e = err(&version).to_string();
    assert!(e.contains("version 2") && e.contains("`features`"), "{e}");

    let mut flipped = good.clone();
    let mid = good.len() / 2;
    flipped[mid] ^= 0x40;
    assert!(matches!(err(&flipped), TrainError::Corrupted(_)));
    let mut longer = good.clone();
    longer.push(0);
    assert!(matches!(err(&longer), TrainError::Corrupted(_)));

    // Well-formed containers whose parts disagree.
    let Parts { sections } = decode(&good).unwrap();
    let naive = Trainer::new(tiny(Method::Naive))
        .unwrap()
        .checkpoint_blocking()
        .unwrap();
    let naive = decode(&naive).unwrap().sections;
    let spliced = encode(&Parts {
        sections: [
            sections[0].clone(),
            sections[1].clone(),
            naive[2].clone(),
            naive[3].clone(),
        ],
    });
    let e = err(&spliced);
    assert!(matches!(e, TrainError::Mismatch(_)), "{e}");
    assert!(e.to_string().contains("Siams"), "{e}");

    let bad_config = encode(&Parts {
        sections: [
            br#"{"methd":"care"}"#.to_vec(),
            sections[1].clone(),
            sections[2].clone(),
            sections[3].clone(),
        ],
    });
    assert!(err(&bad_config).to_string().contains("configuration"));
    let garbage_weights = encode(&Parts {
        sections: [
            sections[0].clone(),
            sections[1].clone(),
            b"not burnpack".to_vec(),
            sections[3].clone(),
        ],
    });
    assert!(matches!(err(&garbage_weights), TrainError::Corrupted(_)));
    for dtype in [DType::I32, DType::U32] {
        let other_type = encode(&Parts {
            sections: [
                sections[0].clone(),
                sections[1].clone(),
                weights_retyped(&sections[2], dtype),
                sections[3].clone(),
            ],
        });
        let e = err(&other_type);
        assert!(matches!(e, TrainError::Corrupted(_)), "{e}");
        assert!(
            e.to_string().contains(&format!("as {dtype:?}, not f32")),
            "{e}"
        );
    }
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

#[test]
fn evaluation_reports_every_task() {
    let mut t = Trainer::new(tiny(Method::Siams)).unwrap();
    let eval = EvalConfig {
        tasks: vec![
            "F reach_redbox".into(),
            "F(check_letter_left & F reach_bluebox)".into(),
        ],
        episodes: 3,
        parallel: 4,
        ..EvalConfig::default()
    };
    let report = t.evaluate_blocking(&eval).unwrap();
    assert_eq!(report.tasks.len(), 2);
    for task in &report.tasks {
        assert_eq!(task.episodes, 3);
        assert!((0.0..=1.0).contains(&task.success_rate));
        assert!(task.mean_length >= 1.0 && task.mean_length <= 150.0);
    }
    // The free function on the same policy and seeds gives the same report.
    let free = block_on(evaluate(t.policy(), t.config(), &eval)).unwrap();
    assert_eq!(free, report);
    assert_eq!(report.seeds, [eval.seed, eval.spec_seed]);
    // Fixed specs, other spec seeds and the held-out region change the episodes' specs only.
    let spec = siams_spec::SymbolSpec::Reach(siams_spec::ReachSpec {
        distance: siams_spec::REACH_DISTANCE,
    });
    let given = EvalConfig {
        fixed_specs: vec![("reach_redbox".into(), spec)],
        ..eval.clone()
    };
    t.evaluate_blocking(&given).unwrap();
    let holdout = EvalConfig {
        region: EvalRegion::Holdout,
        ..eval.clone()
    };
    assert_eq!(
        t.evaluate_blocking(&holdout).unwrap().region,
        EvalRegion::Holdout
    );
    let cone = siams_spec::SymbolSpec::Cone(siams_spec::ConeSpec {
        d: 0.4,
        r_c: 0.1,
        theta_deg: 0.0,
        r_d: 0.15,
    });
    let bad_fixed = EvalConfig {
        fixed_specs: vec![("check_letter_left".into(), cone)],
        ..eval.clone()
    };
    assert!(
        t.evaluate_blocking(&bad_fixed).is_err(),
        "a cone for a letter"
    );
    let unknown_fixed = EvalConfig {
        fixed_specs: vec![("read_meter".into(), cone)],
        ..eval.clone()
    };
    let e = t.evaluate_blocking(&unknown_fixed).unwrap_err();
    assert!(e.to_string().contains("read_meter"), "{e}");
    let unknown = EvalConfig {
        tasks: vec!["F open_door".into()],
        ..eval
    };
    let e = t.evaluate_blocking(&unknown).unwrap_err();
    assert!(e.to_string().contains("open_door"), "{e}");
}

#[test]
fn anti_and_none_train_on_their_levels() {
    for kind in [CurriculumKind::Anti, CurriculumKind::None] {
        let config = TrainConfig {
            curriculum: kind,
            ..tiny(Method::Siams)
        };
        let mut t = Trainer::new(config).unwrap();
        assert_eq!(t.level(), 4);
        let m = t.step_blocking().unwrap();
        assert_eq!(m.level, 4);
        let m = t.step_blocking().unwrap();
        let tests = m.tests.unwrap();
        let expected = if kind == CurriculumKind::Anti {
            24
        } else {
            4 + 12 + 24 + 24
        };
        assert_eq!(tests.len(), expected, "{kind:?}");
    }
}

#[test]
fn an_arm_run_steps_with_continuous_actions() {
    let config = TrainConfig {
        scenario: Scenario::Arm,
        ..tiny(Method::Siams)
    };
    let mut t = Trainer::new(config).unwrap();
    let m = t.step_blocking().unwrap();
    assert!(m.policy_loss.is_finite() && m.entropy.is_finite());
}

/// A weights section with one tensor missing, or one under a name the policy does not have
/// (a hand-edited or foreign file), is refused naming the tensor: never loaded with the
/// missing parameter left at its initial value.
#[test]
fn weights_missing_a_tensor_or_naming_another_do_not_load() {
    let ckpt = Trainer::new(tiny(Method::Siams))
        .unwrap()
        .checkpoint_blocking()
        .unwrap();
    let Parts { sections } = decode(&ckpt).unwrap();
    let tensors = |model: &[u8]| {
        burn_pack::Reader::from_bytes(Bytes::from_bytes_vec(model.to_vec()))
            .and_then(burn_pack::Reader::into_tensors)
            .unwrap()
    };
    let last = tensors(&sections[2]).last().unwrap().name.clone();
    for what in ["rewritten unchanged", "missing", "renamed"] {
        let mut edited = tensors(&sections[2]);
        match what {
            "missing" => drop(edited.pop()),
            "renamed" => edited.last_mut().unwrap().name.push_str("_elsewhere"),
            _ => {}
        }
        let model = burn_pack::Writer::new(edited)
            .into_bytes()
            .unwrap()
            .to_vec();
        let [config, state, _, optim] = sections.clone();
        let bad = encode(&Parts {
            sections: [config, state, model, optim],
        });
        if what == "rewritten unchanged" {
            Trainer::from_checkpoint(&bad).expect("the section rewritten as it was loads");
            continue;
        }
        let e = Trainer::from_checkpoint(&bad).err().expect(what);
        assert!(
            matches!(e, TrainError::Mismatch(_)) && e.to_string().contains(&last),
            "{what}: {e}"
        );
    }
}
/// A checkpoint or policy file whose config names the other σ than its weights have (a
/// state-independent `log σ` and a 3-wide actor, or the bounded σ's 6-wide actor and no
/// `log σ`) is refused by every reader, saying so: never a panic, never a policy half loaded.
#[test]
fn weights_of_the_other_gaussian_std_do_not_load() {
    use siams_policy::GaussianStd;
    for (trained, claimed) in [
        (GaussianStd::StateIndependent, GaussianStd::Bounded),
        (GaussianStd::Bounded, GaussianStd::StateIndependent),
    ] {
        let config = TrainConfig {
            scenario: Scenario::Arm,
            gaussian_std: trained,
            ..tiny(Method::Siams)
        };
        let ckpt = Trainer::new(config).unwrap().checkpoint_blocking().unwrap();
        Trainer::from_checkpoint(&ckpt).unwrap();
        let Parts { sections } = decode(&ckpt).unwrap();
        let mut relabelled: TrainConfig = serde_json::from_slice(&sections[0]).unwrap();
        relabelled.gaussian_std = claimed;
        let [_, state, model, optim] = sections;
        let ckpt = encode(&Parts {
            sections: [
                serde_json::to_vec(&relabelled).unwrap(),
                state,
                model,
                optim,
            ],
        });
        let e = Trainer::from_checkpoint(&ckpt).err().unwrap();
        assert!(
            matches!(e, TrainError::Mismatch(_)),
            "{trained:?} as {claimed:?}: {e}"
        );
        let e = e.to_string();
        let says = format!(
            "do not fit a Siams policy with State observations and the {claimed} Gaussian σ"
        );
        assert!(
            e.contains(&says) && e.contains("actor.output.weight"),
            "{e}"
        );

        // A policy file exported from it (`read_policy` takes a checkpoint too).
        let parts = read_policy(&ckpt).unwrap();
        assert_eq!(parts.config.gaussian_std, claimed);
        let file = parts.to_bytes().unwrap();
        for e in [
            Agent::from_bytes(&file, 0).err().unwrap(),
            Trainer::from_policy(&file).err().unwrap(),
        ] {
            assert!(
                matches!(e, TrainError::Mismatch(_)),
                "{trained:?} as {claimed:?}: {e}"
            );
            assert!(e.to_string().contains(&says), "{e}");
        }
    }
}

#[test]
fn a_pixel_run_steps_and_tests() {
    let config = TrainConfig {
        obs: ObsMode::Pixels,
        ppo: PpoConfig {
            envs: 2,
            steps: 4,
            minibatch_size: 4,
            epochs: 1,
            ..PpoConfig::default()
        },
        test: TestConfig {
            episodes_per_task: 1,
            every_updates: 1,
            parallel: 4,
            ..TestConfig::default()
        },
        total_steps: Some(8),
        ..tiny(Method::Siams)
    };
    let mut t = Trainer::new(config).unwrap();
    let m = t.step_blocking().unwrap();
    assert_eq!(m.env_steps, 8);
    assert_eq!(m.tests.unwrap().len(), 4);
    assert!(m.value_loss.is_finite());
}

/// siams's im2col convolution and burn's conv2d train the same: two pixel updates from the
/// same seed give the same losses and gradient norms to 1e-5.
#[test]
fn both_convolutions_give_the_same_pixel_training_steps() {
    let run = |conv: siams_policy::ConvImpl| {
        let config = TrainConfig {
            obs: ObsMode::Pixels,
            conv,
            ppo: PpoConfig {
                envs: 2,
                steps: 6,
                minibatch_size: 6,
                epochs: 2,
                ..PpoConfig::default()
            },
            test: TestConfig {
                every_updates: 0,
                ..TestConfig::default()
            },
            total_steps: Some(24),
            ..tiny(Method::Siams)
        };
        let mut t = Trainer::new(config).unwrap();
        (0..2)
            .map(|_| {
                let m = t.step_blocking().unwrap();
                [
                    m.policy_loss,
                    m.value_loss,
                    m.entropy,
                    m.approx_kl,
                    m.grad_norm,
                ]
            })
            .collect::<Vec<_>>()
    };
    let ours = run(siams_policy::ConvImpl::Auto);
    let burns = run(siams_policy::ConvImpl::Burn);
    for (update, (a, b)) in ours.iter().zip(&burns).enumerate() {
        for (what, (x, y)) in [
            "policy loss",
            "value loss",
            "entropy",
            "approx KL",
            "grad norm",
        ]
        .iter()
        .zip(a.iter().zip(b))
        {
            assert!(
                (x - y).abs() <= 1e-5 * y.abs().max(1.0),
                "update {update}, {what}: {x} (im2col) vs {y} (burn)"
            );
        }
    }
}

#[test]
fn a_trainer_can_move_to_another_thread() {
    fn send<T: Send>() {}
    send::<Trainer>();
}

#[test]
fn an_agent_acts_in_a_pixel_world_with_a_state_policy_and_refuses_other_worlds() {
    let mut t = Trainer::new(tiny(Method::Siams)).unwrap();
    t.step_blocking().unwrap();
    let bytes = t.checkpoint_blocking().unwrap();
    let mut agent = Agent::from_bytes(&bytes, 3).unwrap();
    assert_eq!(agent.config(), t.config());

    // The page's world view renders pixels; the state policy still reads the state.
    let mut env = siams_env::TaskEnv::new(Scenario::Nav1, ObsMode::Pixels).unwrap();
    env.set_formula("F reach_redbox").unwrap();
    siams_env::Env::reset(&mut env, 1);
    let mut actions = Vec::new();
    for _ in 0..20 {
        let a = now_or_never(agent.act(&mut env))
            .expect("flex reads never wait")
            .unwrap();
        actions.push(a);
        let step = siams_env::Env::step(&mut env, &a).unwrap();
        if step.terminated || step.truncated {
            break;
        }
    }
    assert!(!actions.is_empty());
    // Sampled actions follow the agent's seed.
    let mut again = Agent::from_bytes(&bytes, 3).unwrap();
    let mut env2 = siams_env::TaskEnv::new(Scenario::Nav1, ObsMode::Pixels).unwrap();
    env2.set_formula("F reach_redbox").unwrap();
    siams_env::Env::reset(&mut env2, 1);
    for a in &actions {
        assert_eq!(&now_or_never(again.act(&mut env2)).unwrap().unwrap(), a);
        siams_env::Env::step(&mut env2, a).unwrap();
    }

    let mut arm = siams_env::TaskEnv::new(Scenario::Arm, ObsMode::Pixels).unwrap();
    let err = now_or_never(agent.act(&mut arm)).unwrap().unwrap_err();
    assert!(err.to_string().contains("nav scenario nav1"), "{err}");
    assert!(Agent::from_bytes(&bytes[..100], 0).is_err());
}

/// Regression: `ppo.lr` 1e6 turned every loss NaN (logged as null) and the run ended "well"
/// with a NaN policy.
#[test]
fn a_diverging_run_stops_with_an_error_naming_what_diverged() {
    let mut config = tiny(Method::Siams);
    config.ppo.lr = 1e6;
    config.total_steps = Some(16 * 40);
    let mut t = Trainer::new(config).unwrap();
    let mut last_good = 0;
    let err = loop {
        match t.step_blocking() {
            Ok(m) => last_good = m.update,
            Err(e) => break e,
        }
        assert!(!t.done(), "40 updates at lr 1e6 and no divergence seen");
    };
    let message = err.to_string();
    assert!(message.contains("diverged at update"), "{message}");
    let TrainError::Diverged { update, what } = err else {
        panic!("{message}");
    };
    // The diverged update is not counted.
    assert_eq!((update, t.updates()), (last_good + 1, last_good));
    assert!(!what.is_empty());
}

/// A state run whose minibatches are computed in `shards` shards.
fn sharded(shards: usize) -> TrainConfig {
    let mut c = tiny(Method::Siams);
    c.ppo.envs = 4;
    c.ppo.minibatch_size = 16;
    c.ppo.shards = shards;
    c.ppo.normalize_advantages = true;
    c.test.every_updates = 0;
    c
}

/// The bits of every parameter.
fn parameter_bits(trainer: &Trainer) -> Vec<u32> {
    crate::params::parameters(&trainer.model)
        .into_iter()
        .flatten()
        .map(f32::to_bits)
        .collect()
}

/// The checkpoint of a new 3-shard run, for runs compared bit for bit to start from: a
/// policy's initial weights come from the device's seeded generator, which tests running beside
/// the caller draw from too.
fn sharded_start() -> Vec<u8> {
    Trainer::new(sharded(3))
        .unwrap()
        .checkpoint_blocking()
        .unwrap()
}

/// Shards computed by helper threads (their own policies and formula stores, sent the
/// parameters and samples as bytes) give the bits of the same shards computed by the trainer
/// in turn: where shards are computed does not change a run.
#[test]
fn helper_threads_train_bit_for_bit_as_the_trainer_alone() {
    let start = sharded_start();
    let mut alone = Trainer::from_checkpoint(&start).unwrap();
    let mut helped = Trainer::from_checkpoint(&start).unwrap();
    let pool = crate::shards::ThreadPool::new(helped.config(), 2).unwrap();
    helped.set_shard_pool(Box::new(pool));
    for _ in 0..3 {
        let (a, b) = (
            alone.step_blocking().unwrap(),
            helped.step_blocking().unwrap(),
        );
        assert_eq!(losses(&a), losses(&b));
        assert_eq!(a.clip_frac.to_bits(), b.clip_frac.to_bits());
    }
    assert_eq!(parameter_bits(&alone), parameter_bits(&helped));
    assert_eq!(outputs(&alone), outputs(&helped));
}

/// A pool whose helpers answer through a [`ThreadPool`](crate::shards::ThreadPool) until
/// its `works`-th request, and from then on fail (`garbage`: answer bytes that do not decode).
struct FailingPool {
    threads: crate::shards::ThreadPool,
    calls: std::sync::atomic::AtomicUsize,
    works: usize,
    garbage: bool,
}

impl ShardPool for FailingPool {
    fn helpers(&self) -> usize {
        self.threads.helpers()
    }

    fn compute(&self, helper: usize, request: Vec<u8>) -> ShardFuture {
        let call = self.calls.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        if call < self.works {
            return self.threads.compute(helper, request);
        }
        let answer = if self.garbage {
            Ok(vec![7; 12])
        } else {
            Err(format!("helper {helper} was stopped"))
        };
        Box::pin(std::future::ready(answer))
    }
}

/// A helper that fails mid-run, with an error or with an answer that does not decode, costs
/// the run its pool and nothing else: the trainer computes those shards itself, the run's
/// bits are the trainer's alone, and it says once why the pool went.
#[test]
fn a_failing_helper_costs_the_pool_not_the_run() {
    let start = sharded_start();
    let mut alone = Trainer::from_checkpoint(&start).unwrap();
    let mut expected = Vec::new();
    for _ in 0..3 {
        expected.push(losses(&alone.step_blocking().unwrap()));
    }
    for garbage in [false, true] {
        let mut helped = Trainer::from_checkpoint(&start).unwrap();
        let threads = crate::shards::ThreadPool::new(helped.config(), 2).unwrap();
        // The fifth request fails: in the first update's third minibatch.
        let pool = FailingPool {
            threads,
            calls: Default::default(),
            works: 4,
            garbage,
        };
        helped.set_shard_pool(Box::new(pool));
        assert!(helped.pool.is_some());
        let first = helped.step_blocking().unwrap();
        assert!(helped.pool.is_none(), "the pool is let go");
        let why = helped.take_pool_failure().expect("a reason");
        let expected_why = if garbage { "gradient" } else { "was stopped" };
        assert!(why.contains(expected_why), "{why}");
        assert_eq!(helped.take_pool_failure(), None, "said once");
        let mut got = vec![losses(&first)];
        for _ in 1..3 {
            got.push(losses(&helped.step_blocking().unwrap()));
        }
        assert_eq!(helped.take_pool_failure(), None);
        assert_eq!(got, expected, "garbage: {garbage}");
        assert_eq!(parameter_bits(&alone), parameter_bits(&helped));
    }
}

/// The shards' gradients add up to the minibatch's, and their loss terms to its terms.
#[test]
fn sharded_gradients_add_up_to_the_minibatch_gradient() {
    let mut t = Trainer::new(sharded(1)).unwrap();
    block_on(t.collect()).unwrap();
    let chunk: Vec<usize> = (0..16).map(|i| (i * 5) % 32).collect();
    let advantages: Vec<f32> = chunk.iter().map(|&i| t.rollout.advantages[i]).collect();
    let whole = block_on(t.sharded_gradient(&chunk, &advantages)).unwrap();
    t.config.ppo.shards = 5;
    let parts = block_on(t.sharded_gradient(&chunk, &advantages)).unwrap();
    let (mut compared, mut reached) = (0, 0);
    for (w, p) in whole.grads.iter().zip(&parts.grads) {
        assert_eq!(
            w.is_some(),
            p.is_some(),
            "the same parameters get gradients"
        );
        if let (Some(w), Some(p)) = (w, p) {
            reached += 1;
            let scale = w.iter().fold(1e-6f32, |m, v| m.max(v.abs()));
            for (a, b) in w.iter().zip(p) {
                assert!((a - b).abs() <= 1e-4 * scale, "{a} vs {b} (scale {scale})");
                compared += 1;
            }
        }
    }
    assert!(
        reached > 10 && compared > 1000,
        "{reached} parameters, {compared} values"
    );
    for (a, b) in whole.terms.iter().zip(parts.terms) {
        assert!((a - b).abs() <= 1e-5 * a.abs().max(1.0), "{a} vs {b}");
    }
    // And one shard is the minibatch's loss as the unsharded update computes it (means).
    assert!(whole.terms.iter().all(|v| v.is_finite()));
}

/// A helper refuses requests that are cut short, padded, or meant for another policy, with
/// an error, and still computes the next good one.
#[test]
fn a_helper_refuses_bad_requests_and_goes_on() {
    let config = sharded(2);
    let mut t = Trainer::new(config.clone()).unwrap();
    block_on(t.collect()).unwrap();
    let chunk: Vec<usize> = (0..8).collect();
    let advantages: Vec<f32> = chunk.iter().map(|&i| t.rollout.advantages[i]).collect();
    let samples =
        crate::shards::ShardSamples::gather(&t.rollout, &t.space.store, &chunk, &advantages, 16);
    let params = crate::params::parameters(&t.model);
    let request = crate::shards::encode_request(&params, &samples);
    let mut helper = ShardWorker::new(t.config()).unwrap();
    // Samples that read but do not fit the policy: a shorter state, an action it lacks.
    let mut short = samples.clone();
    short.obs_len -= 1;
    short.states.truncate(short.obs_len * short.len());
    let mut action = samples.clone();
    action.rows.actions[0] = 3;
    let bad = [
        request[..request.len() - 3].to_vec(),
        [request.as_slice(), &[0u8; 4]].concat(),
        crate::shards::encode_request(&params[1..], &samples),
        vec![0xff; 16],
        crate::shards::encode_request(&params, &short),
        crate::shards::encode_request(&params, &action),
    ];
    for bytes in bad {
        let error = helper.compute(&bytes).unwrap_err().to_string();
        assert!(
            error.contains("shard's request") || error.contains("parameters"),
            "{error}"
        );
    }
    let answer = helper.compute(&request).unwrap();
    let count = crate::params::parameter_count(&t.model);
    let theirs = crate::shards::ShardGradient::decode(&answer, count).unwrap();
    let ours = t.local_shard(&chunk, &samples.rows, 16).unwrap();
    assert_eq!(theirs, ours);
}
