//! Policy files: export from a checkpoint, read back, act and evaluate exactly as the
//! checkpoint does; every defect is an error.

use siams_env::{Env, ObsMode, Scenario, TaskEnv};
use siams_policy::Method;

use crate::*;

/// A tiny state run of nav1 after two updates, as a checkpoint.
fn checkpoint() -> Vec<u8> {
    let mut t = Trainer::new(crate::tests::tiny(Method::Siams)).unwrap();
    t.step_blocking().unwrap();
    t.step_blocking().unwrap();
    t.checkpoint_blocking().unwrap()
}

fn eval_config(region: EvalRegion) -> EvalConfig {
    EvalConfig {
        tasks: vec!["F reach_redbox".into(), "F check_letter_left".into()],
        episodes: 3,
        parallel: 4,
        region,
        ..EvalConfig::default()
    }
}

#[test]
fn a_policy_file_holds_the_checkpoints_policy_and_acts_and_evaluates_as_it_does() {
    let ckpt = checkpoint();
    let mut parts = read_policy(&ckpt).unwrap();
    assert_eq!((parts.about.updates, parts.about.env_steps), (2, 32));
    assert_eq!((parts.about.level, parts.about.max_level), (1, 4));
    assert_eq!(parts.about.fresh, None);

    let mut from_ckpt = Trainer::from_checkpoint(&ckpt).unwrap();
    let fresh = from_ckpt
        .evaluate_blocking(&eval_config(EvalRegion::Training))
        .unwrap();
    let holdout = from_ckpt
        .evaluate_blocking(&eval_config(EvalRegion::Holdout))
        .unwrap();
    parts.about.fresh = Some(EvalSummary::from(&fresh));
    parts.about.holdout = Some(EvalSummary::from(&holdout));
    let file = parts.to_bytes().unwrap();
    assert_eq!(&file[..8], POLICY_MAGIC);
    assert!(
        file.len() < ckpt.len() / 2,
        "{} of {} bytes",
        file.len(),
        ckpt.len()
    );

    let back = read_policy(&file).unwrap();
    assert_eq!(back.config, parts.config);
    assert_eq!(back.about, parts.about);
    assert_eq!(back.weights, parts.weights);
    assert_eq!(back.about.fresh.as_ref().unwrap().episodes_per_task, 3);

    // Evaluated from the policy file, the same report to the bit.
    let mut from_file = Trainer::from_policy(&file).unwrap();
    assert_eq!(
        from_file
            .evaluate_blocking(&eval_config(EvalRegion::Training))
            .unwrap(),
        fresh
    );
    assert_eq!(
        from_file
            .evaluate_blocking(&eval_config(EvalRegion::Holdout))
            .unwrap(),
        holdout
    );

    // Acting: the same actions from either file, greedy and sampled.
    for greedy in [true, false] {
        let mut a = Agent::from_bytes(&ckpt, 9).unwrap();
        let mut b = Agent::from_bytes(&file, 9).unwrap();
        a.set_greedy(greedy);
        b.set_greedy(greedy);
        assert_eq!(b.about(), &parts.about);
        let env = || {
            let mut env = TaskEnv::new(Scenario::Nav1, ObsMode::State).unwrap();
            env.set_formula("F check_letter_left").unwrap();
            env.reset(4);
            env
        };
        let (mut env_a, mut env_b) = (env(), env());
        for _ in 0..15 {
            let x = now_or_never(a.act(&mut env_a)).unwrap().unwrap();
            assert_eq!(now_or_never(b.act(&mut env_b)).unwrap().unwrap(), x);
            env_b.step(&x).unwrap();
            if env_a.step(&x).map(|s| s.terminated || s.truncated).unwrap() {
                break;
            }
        }
    }
}

#[test]
fn a_defective_policy_file_is_an_error_saying_what_is_wrong() {
    let ckpt = checkpoint();
    let parts = read_policy(&ckpt).unwrap();
    let file = parts.to_bytes().unwrap();
    let err = |bytes: &[u8]| read_policy(bytes).expect_err("an error").to_string();

    assert!(err(b"PK\x03\x04 a zip").contains("neither `SIAMSCKP` nor `SIAMSPOL`"));
    let cut = err(&file[..file.len() - 3]);
    assert!(cut.starts_with("truncated policy file"), "{cut}");
    // A length field near u64::MAX (a fuzzer's find: the expected size overflowed).
    let mut huge = file.clone();
    huge[12..20].copy_from_slice(&(u64::MAX - 3).to_le_bytes());
    let e = err(&huge);
    assert!(e.contains(&format!("expected {} bytes", u64::MAX)), "{e}");
    let mut flipped = file.clone();
    let at = flipped.len() - 10;
    flipped[at] ^= 1;
    let e = err(&flipped);
    assert!(
        e.contains("checksum") && e.contains("the policy file was altered"),
        "{e}"
    );
    let mut version = file.clone();
    version[8..12].copy_from_slice(&9u32.to_le_bytes());
    assert!(
        err(&version).contains("policy file format version 9"),
        "{}",
        err(&version)
    );

    // Evaluations that cannot be: a rate above 1, a held-out figure filed as fresh.
    let summary = |region, mean_success| EvalSummary {
        mean_success,
        tasks: 2,
        episodes_per_task: 3,
        region,
        seeds: [1, 1],
    };
    for (fresh, holdout) in [
        (Some(summary(EvalRegion::Training, 5.0)), None),
        (Some(summary(EvalRegion::Holdout, 0.5)), None),
        (None, Some(summary(EvalRegion::Training, 0.5))),
    ] {
        let mut bad = parts.clone();
        bad.about.fresh = fresh;
        bad.about.holdout = holdout;
        assert!(err(&bad.to_bytes().unwrap()).contains("evaluation"));
    }

    // Weights of another method than the configuration builds.
    let mut other = parts.clone();
    other.config.method = Method::Naive;
    let e = Agent::from_bytes(&other.to_bytes().unwrap(), 0)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("do not fit"), "{e}");

    // Weights of another type than f32 (a fuzzer's find: burn's loader panicked on them).
    let mut ints = parts.clone();
    ints.weights = crate::tests::weights_retyped(&parts.weights, burn::tensor::DType::I32);
    let ints = ints.to_bytes().unwrap();
    let e = Agent::from_bytes(&ints, 0).err().unwrap().to_string();
    assert!(e.contains("as I32, not f32"), "{e}");
    let e = Trainer::from_policy(&ints).err().unwrap().to_string();
    assert!(e.contains("as I32, not f32"), "{e}");
}
