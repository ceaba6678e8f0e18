//! The value map (`Agent::value_map`): each cell is the best of the critic's values over the
//! headings with the agent really put there, the map follows the area when it moves, cells the
//! agent cannot stand in have none, and the environment is left as it was.

use glam::Vec2;
use siams_env::{Env, Obs, ObsMode, Scenario, TaskEnv};
use siams_spec::{AreaSpec, SymbolSpec};
use siams_train::{Agent, TrainConfig, Trainer, ValueGrid, ValueMap, block_on};

/// The shipped navigation-scenario-1 agent (a `state` policy, trained natively).
const NAV1: &[u8] = include_bytes!("../../../web/policies/nav1.bin");

fn nav1_env(obs: ObsMode, formula: &str) -> TaskEnv {
    let mut env = TaskEnv::new(Scenario::Nav1, obs).unwrap();
    env.set_formula(formula).unwrap();
    env.reset(1);
    env
}

/// The environment's observation now, as bytes.
fn observation(env: &TaskEnv) -> Vec<u8> {
    match env.observation() {
        Obs::Pixels(p) => p.to_vec(),
        Obs::State(s) => s.iter().flat_map(|x| x.to_le_bytes()).collect(),
    }
}

/// The cell with the highest value.
fn best(map: &ValueMap) -> Vec2 {
    let cell = map
        .cells
        .iter()
        .filter(|c| c.value.is_some())
        .max_by(|a, b| a.value.partial_cmp(&b.value).unwrap())
        .unwrap();
    Vec2::new(cell.x, cell.y)
}

/// Each cell's value again, one placed agent and one forward at a time.
fn check_cells_one_by_one(agent: &mut Agent, env: &mut TaskEnv, map: &ValueMap) {
    let headings = env.map_headings();
    for cell in &map.cells {
        let mut values = Vec::new();
        for k in 0..headings {
            let heading = k as f32 * std::f32::consts::TAU / headings as f32;
            if let Some(v) = env.with_agent_at(Vec2::new(cell.x, cell.y), heading, |e| {
                block_on(agent.value(e)).unwrap()
            }) {
                values.push(v);
            }
        }
        let expected = values.into_iter().reduce(f32::max);
        match (cell.value, expected) {
            (Some(got), Some(want)) => assert!(
                (got - want).abs() <= 1e-5 * want.abs().max(1.0),
                "cell ({}, {}): {got} in the map, {want} alone",
                cell.x,
                cell.y
            ),
            (got, want) => assert_eq!(got, want, "cell ({}, {})", cell.x, cell.y),
        }
    }
}

#[test]
fn the_map_is_the_critic_at_each_place_and_moves_with_the_area() {
    let mut agent = Agent::from_bytes(NAV1, 0).unwrap();
    let mut env = nav1_env(ObsMode::State, "F check_letter_left");
    let before = observation(&env);
    let map = block_on(agent.value_map(&mut env, ValueGrid::square(12))).unwrap();
    assert_eq!(map.cells.len(), 144);
    assert_eq!(map.headings, 12);
    assert_eq!(map.formula, "F check_letter_left");
    assert_eq!(observation(&env), before, "the env is left as it was");
    assert_eq!(env.steps(), 0);
    check_cells_one_by_one(&mut agent, &mut env, &map);
    // Inside the boxes the agent does not fit: those cells have no value, the others all have.
    let empty = map.cells.iter().filter(|c| c.value.is_none()).count();
    assert!((1..20).contains(&empty), "{empty} cells without a value");
    let (lowest, highest) = (map.lowest.unwrap(), map.highest.unwrap());
    assert!(lowest < highest);
    // The highest value is where the letter is checked, and follows the area when it moves.
    let near =
        |map: &ValueMap, env: &TaskEnv| best(map).distance(env.target().unwrap().centre.truncate());
    assert!(
        near(&map, &env) < 1.5,
        "best cell {:?}, area at {:?}",
        best(&map),
        env.target()
    );
    let moved = SymbolSpec::Area(AreaSpec {
        d: 3.0,
        theta_deg: -45.0,
        r_d: 1.0,
    });
    env.set_spec("check_letter_left", moved).unwrap();
    let map_moved = block_on(agent.value_map(&mut env, ValueGrid::square(12))).unwrap();
    assert!(
        near(&map_moved, &env) < 1.5,
        "best cell {:?}, area at {:?}",
        best(&map_moved),
        env.target()
    );
    assert!(
        best(&map).distance(best(&map_moved)) > 1.0,
        "the best place moved with the area"
    );
}

#[test]
fn a_pixel_policy_reads_the_frame_rendered_at_each_place() {
    let config = TrainConfig {
        obs: ObsMode::Pixels,
        seed: 3,
        ..TrainConfig::default()
    };
    let trainer = Trainer::new(config).unwrap();
    let bytes = block_on(trainer.checkpoint()).unwrap();
    let mut agent = Agent::from_bytes(&bytes, 0).unwrap();
    let mut env = nav1_env(ObsMode::Pixels, "F reach_redbox");
    let map = block_on(agent.value_map(
        &mut env,
        ValueGrid {
            columns: 3,
            rows: 2,
        },
    ))
    .unwrap();
    assert_eq!(map.cells.len(), 6);
    assert!(
        map.cells
            .iter()
            .all(|c| c.action.is_some() && c.mean.is_none())
    );
    check_cells_one_by_one(&mut agent, &mut env, &map);
    let err = block_on(agent.value_map(&mut env, ValueGrid::square(0))).unwrap_err();
    assert!(err.to_string().contains("value map: 0 columns"), "{err}");
}

#[test]
fn the_arm_map_is_a_slice_at_the_end_effector_height_with_the_mean_action() {
    const ARM: &[u8] = include_bytes!("../../../web/policies/arm.bin");
    let mut agent = Agent::from_bytes(ARM, 0).unwrap();
    let mut env = TaskEnv::new(Scenario::Arm, ObsMode::State).unwrap();
    env.set_formula("F read_meter").unwrap();
    env.reset(2);
    let before = observation(&env);
    let map = block_on(agent.value_map(&mut env, ValueGrid::square(6))).unwrap();
    assert_eq!(observation(&env), before);
    assert_eq!(map.headings, 1);
    for cell in &map.cells {
        assert!(cell.heading_deg.is_none() && cell.action.is_none());
        assert_eq!(
            cell.value.is_some(),
            cell.mean.as_ref().is_some_and(|m| m.len() == 3)
        );
    }
    // The top view is larger than the workspace: cells outside it have no value.
    let outside = map.cells.iter().filter(|c| c.value.is_none()).count();
    assert!(
        outside > 0 && outside < map.cells.len(),
        "{outside} cells outside"
    );
    check_cells_one_by_one(&mut agent, &mut env, &map);
}
