//! Runs on tiny configurations: steps and tests on schedule, evaluation, the curriculum
//! strategies, the arm, pixels, divergence, and an agent acting in a world.

use siams_env::{ObsMode, Scenario};
use siams_policy::Method;

use super::tiny;
use crate::*;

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
