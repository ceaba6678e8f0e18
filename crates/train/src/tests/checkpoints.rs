//! Checkpoints: round trips, resumes that train as if the run never stopped, and bad bytes or
//! weights refused with a reason.

use burn::tensor::{Bytes, DType};
use siams_env::Scenario;
use siams_policy::Method;

use super::{losses, outputs, tiny, weights_retyped};
use crate::checkpoint::{Parts, decode, encode};
use crate::*;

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
