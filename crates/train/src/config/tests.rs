//! The configuration's tests: defaults, resolution, validation and size bounds.

use super::*;

#[test]
fn defaults_are_the_papers_and_ltl2actions() {
    let c = TrainConfig::default();
    assert_eq!(c.ppo.batch_size(), 2048);
    assert_eq!(c.ppo.minibatch_size, 256);
    assert_eq!(c.test.episodes_per_task, 20);
    assert_eq!(c.test.every_updates, 25);
    assert!(!c.ppo.normalize_advantages);
    c.validate().unwrap();
    let json = serde_json::to_string(&c).unwrap();
    assert_eq!(serde_json::from_str::<TrainConfig>(&json).unwrap(), c);
    let partial: TrainConfig =
        serde_json::from_str(r#"{"obs":"state","ppo":{"envs":4},"curriculum":"anti"}"#).unwrap();
    assert_eq!(partial.ppo.envs, 4);
    assert_eq!(partial.ppo.steps, 128);
    assert_eq!(partial.curriculum, CurriculumKind::Anti);
    assert!(serde_json::from_str::<TrainConfig>(r#"{"ppo":{"epoch":3}}"#).is_err());
    assert_eq!(c.holdout, Some(Holdout::default()));
    assert_eq!(c.test_tasks_per_level(), None);
    let nav2 = TrainConfig {
        scenario: Scenario::Nav2,
        ..TrainConfig::default()
    };
    assert_eq!(nav2.test_tasks_per_level(), Some(24));
    // Continuous actions train with a smaller entropy bonus unless one is asked for.
    let arm = TrainConfig {
        scenario: Scenario::Arm,
        ..TrainConfig::default()
    };
    assert_eq!((arm.entropy_coef(), c.entropy_coef()), (0.001, 0.01));
    let mut asked = arm.clone();
    asked.ppo.entropy_coef = Some(0.003);
    assert_eq!(asked.entropy_coef(), 0.003);
}

#[test]
fn a_config_naming_the_removed_features_observation_says_why() {
    let err = serde_json::from_str::<TrainConfig>(r#"{"obs":"features"}"#)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("was removed") && err.contains("state"),
        "{err}"
    );
    // The world now follows from the scenario alone.
    let err = serde_json::from_str::<TrainConfig>(r#"{"env":"nav"}"#)
        .unwrap_err()
        .to_string();
    assert!(err.contains("env"), "{err}");
}

/// Regression: `config.json` kept `film_layers: null` though ARCHITECTURE.md says every
/// default is written out. (`test.tasks_per_level` is left unset where it means "every
/// task"; `holdout` and `state_encoder` may be null by choice, not by default.)
#[test]
fn resolved_configs_write_the_scenarios_defaults_out() {
    for scenario in Scenario::ALL {
        let config = TrainConfig {
            scenario,
            ..TrainConfig::default()
        };
        let resolved = config.clone().resolved();
        assert_eq!(resolved.total_steps, Some(scenario.paper_steps()));
        assert_eq!(resolved.ppo.entropy_coef, Some(config.entropy_coef()));
        assert_eq!(
            resolved.film_layers,
            Some(FilmLayers::last(scenario.film_last_layers()))
        );
        let json = serde_json::to_value(&resolved).unwrap();
        for field in ["total_steps", "film_layers"] {
            assert!(!json[field].is_null(), "{scenario}: {field}");
        }
        assert_eq!(json["gaussian_std"], "state_independent", "{scenario}");
        assert!(!json["ppo"]["entropy_coef"].is_null(), "{scenario}");
        // Resolving twice changes nothing, and the policy is the one the defaults give.
        assert_eq!(resolved.clone().resolved(), resolved);
        assert_eq!(
            resolved.policy_config().unwrap(),
            config.policy_config().unwrap()
        );
    }
}

#[test]
fn policy_follows_the_world() {
    let nav = TrainConfig {
        obs: ObsMode::State,
        ..TrainConfig::default()
    };
    let p = nav.policy_config().unwrap();
    assert_eq!(p.action, ActionHead::Categorical { n: 3 });
    assert!(matches!(p.observation, ObservationConfig::State { len } if len > 0));
    assert_eq!(p.vocab_size, 23);
    let arm = TrainConfig {
        scenario: Scenario::Arm,
        ..TrainConfig::default()
    };
    let p = arm.policy_config().unwrap();
    assert!(matches!(p.action, ActionHead::Gaussian { dim: 3, .. }));
    assert_eq!(p.film_layers, FilmLayers::All);
}

/// The arm's bounded σ: read, written and read back, given to the policy; a config of
/// before the field has the state-independent σ; a room refuses it (discrete actions).
#[test]
fn the_gaussian_std_is_the_arms_choice_and_defaults_to_state_independent() {
    let bounded: TrainConfig =
        serde_json::from_str(r#"{"scenario":"arm","obs":"state","gaussian_std":"bounded"}"#)
            .unwrap();
    assert_eq!(bounded.gaussian_std, GaussianStd::Bounded);
    bounded.validate().unwrap();
    let resolved = bounded.clone().resolved();
    let json = serde_json::to_string(&resolved).unwrap();
    assert!(json.contains(r#""gaussian_std":"bounded""#), "{json}");
    assert_eq!(
        serde_json::from_str::<TrainConfig>(&json).unwrap(),
        resolved
    );
    assert!(matches!(
        bounded.policy_config().unwrap().action,
        ActionHead::Gaussian {
            dim: 3,
            std: GaussianStd::Bounded,
            ..
        }
    ));

    let old: TrainConfig = serde_json::from_str(r#"{"scenario":"arm","obs":"state"}"#).unwrap();
    assert_eq!(old.gaussian_std, GaussianStd::StateIndependent);
    assert_eq!(
        old.policy_config().unwrap().action,
        ActionHead::Gaussian {
            dim: 3,
            mean_scale: 1.0,
            init_log_std: 0.0,
            std: GaussianStd::StateIndependent,
        }
    );
    let err = serde_json::from_str::<TrainConfig>(r#"{"gaussian_std":"learned"}"#)
        .unwrap_err()
        .to_string();
    assert!(err.contains("learned") && err.contains("bounded"), "{err}");

    let nav = TrainConfig {
        gaussian_std: GaussianStd::Bounded,
        ..TrainConfig::default()
    };
    let err = nav.validate().unwrap_err().to_string();
    assert!(
        err.contains("`gaussian_std`") && err.contains("nav1's actions are discrete"),
        "{err}"
    );
}

/// With two `state` layers `last_two` is `all`; with three (Table 2's `state` ablation) the
/// three placements modulate one, two and three layers.
#[test]
fn a_three_layer_state_encoder_separates_the_film_placements() {
    use burn::module::Module;
    let params = |hidden: Option<Vec<usize>>, film: FilmLayers| {
        let c = TrainConfig {
            scenario: Scenario::Nav2,
            obs: ObsMode::State,
            film_layers: Some(film),
            state_encoder: hidden,
            ..TrainConfig::default()
        };
        c.validate().unwrap();
        let p = c.policy_config().unwrap();
        p.init(&burn::tensor::Device::flex()).unwrap().num_params()
    };
    let [last, last_two, all] =
        [FilmLayers::Last, FilmLayers::LastTwo, FilmLayers::All].map(|f| params(None, f));
    assert!(
        last < last_two && last_two == all,
        "{last} {last_two} {all}"
    );
    let three = Some(vec![64, 64, 64]);
    let [last, last_two, all] =
        [FilmLayers::Last, FilmLayers::LastTwo, FilmLayers::All].map(|f| params(three.clone(), f));
    assert!(last < last_two && last_two < all, "{last} {last_two} {all}");
    // FiLM's α and β per modulated layer's 64 units, from the spec: the same per layer.
    assert_eq!(last_two - last, all - last_two);
}

#[test]
fn a_state_encoder_layout_is_checked() {
    let state = |hidden: Vec<usize>| TrainConfig {
        obs: ObsMode::State,
        state_encoder: Some(hidden),
        ..TrainConfig::default()
    };
    let err = |c: TrainConfig| c.validate().unwrap_err().to_string();
    assert!(err(state(vec![])).contains("1 to 8 hidden widths"));
    assert!(err(state(vec![64; 9])).contains("got 9"));
    assert!(err(state(vec![64, 0])).contains("at least 1"));
    assert!(err(state(vec![1 << 20])).contains("at most 4096"));
    let pixels = TrainConfig {
        state_encoder: Some(vec![64, 64, 64]),
        ..TrainConfig::default()
    };
    let e = err(pixels);
    assert!(e.contains("state_encoder") && e.contains("pixels"), "{e}");
    state(vec![32, 64, 128]).validate().unwrap();
    // A config of before the field reads as unset: two layers of 64.
    let old: TrainConfig = serde_json::from_str(r#"{"obs":"state"}"#).unwrap();
    assert_eq!(old.state_encoder, None);
    assert_eq!(old.policy_config().unwrap().mlp, MlpConfig::default());
}

#[test]
fn bad_values_name_their_field() {
    let mut c = TrainConfig::default();
    c.ppo.minibatch_size = 0;
    assert!(
        c.validate()
            .unwrap_err()
            .to_string()
            .contains("ppo.minibatch_size")
    );
    let err = serde_json::from_str::<TrainConfig>(r#"{"scenario":"nav9"}"#).unwrap_err();
    assert!(err.to_string().contains("nav9"), "{err}");
    let c = TrainConfig {
        holdout: Some(Holdout {
            area_theta_deg: Some(siams_spec::Range::new(-90.0, 0.0)),
            cone_theta_deg: None,
        }),
        ..TrainConfig::default()
    };
    assert!(c.validate().unwrap_err().to_string().contains("holdout"));
    let mut c = TrainConfig::default();
    c.test.tasks_per_level = Some(0);
    assert!(
        c.validate()
            .unwrap_err()
            .to_string()
            .contains("test.tasks_per_level")
    );
}

/// Regression: `ppo.envs` 1e12 and `test.episodes_per_task` 1e9 aborted on allocation,
/// `ppo.steps` u64::MAX never ended, `threads` 0 passed.
#[test]
fn sizes_beyond_their_bounds_name_the_field_and_the_limit() {
    type Case = (&'static str, fn(&mut TrainConfig), &'static str);
    let cases: [Case; 11] = [
        (
            "ppo.envs",
            |c| c.ppo.envs = 1_000_000_000_000,
            "at most 1024",
        ),
        ("ppo.steps", |c| c.ppo.steps = usize::MAX, "at most 8192"),
        ("ppo.epochs", |c| c.ppo.epochs = 1_000_000, "at most 1000"),
        (
            "test.episodes_per_task",
            |c| c.test.episodes_per_task = 1_000_000_000,
            "at most 10000",
        ),
        ("test.parallel", |c| c.test.parallel = usize::MAX, "at most"),
        ("threads", |c| c.threads = 0, "at least 1"),
        ("threads", |c| c.threads = 100_000, "at most 256"),
        ("ppo.shards", |c| c.ppo.shards = 0, "at least 1"),
        ("ppo.shards", |c| c.ppo.shards = 65, "at most 64"),
        (
            "ppo.shards",
            |c| {
                c.ppo.shards = 8;
                c.ppo.minibatch_size = 4;
            },
            "at most ppo.minibatch_size (4)",
        ),
        (
            "ppo.envs",
            |c| {
                c.ppo.envs = 1024;
                c.ppo.steps = 8192;
            },
            "rollout's size, which must be at most 131072",
        ),
    ];
    for (field, set, says) in cases {
        let mut c = TrainConfig::default();
        set(&mut c);
        let message = c.validate().unwrap_err().to_string();
        assert!(
            message.contains(&format!("`{field}`")) && message.contains(says),
            "{field}: {message}"
        );
    }
}
