//! End to end: SIAMS with state observations learns navigation scenario 1's curriculum
//! level 1 — every single-symbol task (`F reach_bluebox`, `F reach_redbox`,
//! `F check_letter_left`, `F check_letter_right`, specs sampled per episode) — and the symbol
//! curriculum promotes it to level 2.
//!
//! The configuration is the paper's and LTL2Action's throughout — 16 environments × 128
//! steps, 4 epochs of minibatches of 256, lr 3e-4, tests of 20 episodes per task every 25
//! updates, promotion above 0.9 — with the `state` observation instead of pixels (the CNN is
//! what a 2-core debug build cannot afford in a test). The state holds no spec: the policy must
//! read the letters' specs through FiLM. Seeded; the loop stops at
//! the promotion or after `STEP_BUDGET` steps.

use siams_env::{ObsMode, Scenario};
use siams_policy::Method;
use siams_train::{CurriculumKind, PpoConfig, TestConfig, TrainConfig, Trainer};

/// Stop (and fail) after this many environment steps without promotion.
const STEP_BUDGET: u64 = 1_500_000;

#[test]
fn siams_state_passes_nav1_level_1() {
    let config = TrainConfig {
        scenario: Scenario::Nav1,
        method: Method::Siams,
        curriculum: CurriculumKind::Symbol,
        obs: ObsMode::State,
        seed: 1,
        total_steps: Some(STEP_BUDGET),
        ppo: PpoConfig::default(),
        test: TestConfig::default(),
        threads: 1,
        ..TrainConfig::default()
    };
    let mut trainer = Trainer::new(config).unwrap();
    while trainer.level() < 2 && !trainer.done() {
        let m = trainer.step_blocking().unwrap();
        if let Some(tests) = &m.tests {
            let line: Vec<String> = tests
                .iter()
                .map(|t| format!("{} {:.2}", t.task, t.success))
                .collect();
            eprintln!(
                "update {} steps {} return {:?} success {:?} kl {:.4} ent {:.3} | test: {}",
                m.update,
                m.env_steps,
                m.episode_return,
                m.episode_success,
                m.approx_kl,
                m.entropy,
                line.join(", ")
            );
        }
    }
    let curriculum = trainer.curriculum();
    assert_eq!(
        trainer.level(),
        2,
        "not promoted within {STEP_BUDGET} steps; tests: {:?}",
        curriculum.history
    );
    // The promoting test covered exactly the four level-1 tasks, with a mean above 0.9.
    let promoting = curriculum.latest().unwrap();
    assert_eq!(promoting.level, 1);
    assert_eq!(promoting.new_level, Some(2));
    assert_eq!(promoting.tasks.len(), 4);
    assert!(promoting.mean_success > 0.9, "{promoting:?}");
    // The curriculum judges the mean; no single task lags far behind it.
    for task in &promoting.tasks {
        assert_eq!(task.level, 1);
        assert!(task.success >= 0.8, "{task:?}");
    }
    // The single-symbol tasks are solved on fresh episodes and specs as well.
    let report = trainer
        .evaluate_blocking(&siams_train::EvalConfig {
            tasks: trainer.tasks(1).to_vec(),
            episodes: 20,
            seed: 99,
            ..siams_train::EvalConfig::default()
        })
        .unwrap();
    eprintln!("evaluation: {report:?}");
    assert!(report.mean_success > 0.85, "{report:?}");
    for task in &report.tasks {
        assert!(task.success_rate >= 0.75, "{task:?}");
    }
}
