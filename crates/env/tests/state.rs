//! The `state` observation holds the world and nothing derived from a mapping specification or
//! the task: for random poses and random specs, changing any spec leaves it unchanged, and
//! changing the pose changes it.

use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use siams_env::{Action, Env, Obs, ObsMode, Scenario, TaskEnv, TaskSource};

fn state_of(env: &TaskEnv) -> Vec<f32> {
    match env.observation() {
        Obs::State(s) => s.to_vec(),
        Obs::Pixels(_) => panic!("a state env observed pixels"),
    }
}

/// A pose-changing action for each world: a turn in the room (always turns), a move towards
/// the middle of the arm's workspace (never clamped away entirely from the start region).
fn pose_changing_action(scenario: Scenario) -> Action {
    match scenario {
        Scenario::Arm => Action::Continuous([0.0, 1.0, 0.0]),
        _ => Action::Discrete(0),
    }
}

/// A random action of the scenario's world.
fn random_action(scenario: Scenario, rng: &mut ChaCha8Rng) -> Action {
    use rand::Rng;
    match scenario {
        Scenario::Arm => Action::Continuous([
            rng.random_range(-1.0..=1.0),
            rng.random_range(-1.0..=1.0),
            rng.random_range(-1.0..=1.0),
        ]),
        _ => Action::Discrete(rng.random_range(0..3)),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn the_state_ignores_every_spec_and_follows_the_pose(
        scenario in prop::sample::select(Scenario::ALL.to_vec()),
        seed in any::<u64>(),
        moves in 0usize..40,
    ) {
        let mut env = TaskEnv::new(scenario, ObsMode::State).unwrap();
        env.set_spec_sampling(true);
        env.set_task_source(TaskSource::Curriculum { level: scenario.max_level() });
        env.reset(seed);
        // A stream of the test's own: the environment's reset RNG is seeded with `seed` too.
        let mut rng = ChaCha8Rng::seed_from_u64(!seed);
        for _ in 0..moves {
            if env.is_done() {
                break;
            }
            env.step(&random_action(scenario, &mut rng)).unwrap();
        }
        let before = state_of(&env);
        let next_spec = env.next_spec_vector();
        // Every proposition gets a fresh random spec: the state stays, the spec vector moves.
        let props: Vec<String> = scenario.propositions();
        for prop in &props {
            let kind = env.spec(prop).unwrap().kind();
            let spec = env.ranges().sample(kind, &mut rng);
            env.set_spec(prop, spec).unwrap();
        }
        prop_assert_eq!(&state_of(&env), &before);
        // The spec does reach the policy, through the next symbol's spec vector only (a reach
        // spec has nothing to adjust).
        if let Some(next) = env.next_symbol() {
            let kind = env.spec(&props[next]).unwrap().kind();
            if kind != siams_spec::SpecKind::Reach {
                prop_assert_ne!(env.next_spec_vector(), next_spec);
            }
        }
        // Moving the agent changes the state.
        if !env.is_done() {
            env.step(&pose_changing_action(scenario)).unwrap();
            prop_assert_ne!(&state_of(&env), &before);
        }
    }

    #[test]
    fn the_same_start_gives_the_same_state_whatever_specs_are_drawn(
        scenario in prop::sample::select(Scenario::ALL.to_vec()),
        seed in any::<u64>(),
    ) {
        let mut sampled = TaskEnv::new(scenario, ObsMode::State).unwrap();
        sampled.set_spec_sampling(true);
        let mut fixed = TaskEnv::new(scenario, ObsMode::State).unwrap();
        sampled.reset(seed);
        fixed.reset(seed);
        prop_assert_eq!(state_of(&sampled), state_of(&fixed));
    }
}
