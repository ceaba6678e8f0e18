//! Native tests of the world view's session: keys, dragging, ranges, errors, and the fixture the
//! browser tests replay.

use serde_json::Value;
use siams_env::Action;
use siams_ltl::Status;
use siams_spec::{AreaSpec, SymbolSpec};

use crate::WebError;
use crate::world::{WorldSession, explore_ranges};

/// The key path the Playwright tests replay (tests/browser/fixtures).
const FIXTURE: &str = include_str!("../../../tests/browser/fixtures/nav-left-path.json");

fn fixture() -> Value {
    serde_json::from_str(FIXTURE).unwrap()
}

fn nav() -> WorldSession {
    WorldSession::new("nav1").unwrap()
}

fn area(s: &WorldSession, proposition: &str) -> crate::world::AreaState {
    s.state()
        .areas
        .into_iter()
        .find(|a| a.proposition == proposition)
        .unwrap()
}

/// Replays the fixture's keys from its seed; returns the final status.
fn replay(s: &mut WorldSession, f: &Value) -> Status {
    s.reset(f["seed"].as_u64().unwrap());
    let mut status = Status::Pending;
    for key in f["keys"].as_array().unwrap() {
        let report = s.key(key.as_str().unwrap()).unwrap();
        status = report.state.status;
        if report.state.done {
            break;
        }
    }
    status
}

#[test]
fn the_fixture_path_satisfies_the_task_and_not_after_the_area_moves() {
    let f = fixture();
    let mut s = WorldSession::new(f["scenario"].as_str().unwrap()).unwrap();
    s.set_formula(f["formula"].as_str().unwrap()).unwrap();
    assert_eq!(replay(&mut s, &f), Status::True);
    let state = s.state();
    assert_eq!(state.steps as usize, f["keys"].as_array().unwrap().len());
    assert!(state.done && state.symbols == ["check_letter_left"]);
    assert!((state.episode_return - (1.0 - 0.01 * state.steps as f32)).abs() < 1e-4);

    let to = f["drag_to"].as_array().unwrap();
    let (x, y) = (
        to[0].as_f64().unwrap() as f32,
        to[1].as_f64().unwrap() as f32,
    );
    s.drag_area("check_letter_left", x, y).unwrap();
    assert_ne!(replay(&mut s, &f), Status::True);
}

#[test]
fn the_fixture_camera_checksum_is_the_native_one() {
    let f = fixture();
    let mut s = nav();
    s.reset(f["camera"]["seed"].as_u64().unwrap());
    assert_eq!(
        s.camera_checksum(),
        f["camera"]["checksum"].as_str().unwrap()
    );
    let rgba = s.camera_rgba().to_vec();
    assert_eq!(rgba.len(), 80 * 60 * 4);
    assert!(rgba.chunks(4).all(|px| px[3] == 255));
}

/// The number of camera pixels showing a sign's ink (lit as the signs face, ±x).
fn ink_pixels(s: &mut WorldSession) -> usize {
    let inks = [glam::Vec3::X, glam::Vec3::NEG_X]
        .map(|normal| siams_render::shade(siams_env::nav::LETTER_INK, normal));
    s.camera_rgba()
        .chunks(4)
        .filter(|px| inks.iter().any(|ink| px[..3] == ink[..]))
        .count()
}

/// Regression: the signs were culled as back faces, so no camera image showed a letter.
#[test]
fn where_each_letter_is_checked_the_camera_shows_it_with_the_fixture_bytes() {
    let f = fixture();
    let cameras = &f["letter_cameras"];
    let mut s = nav();
    s.set_formula(f["formula"].as_str().unwrap()).unwrap();
    assert_eq!(replay(&mut s, &f), Status::True);
    assert!(ink_pixels(&mut s) > 50, "{}", ink_pixels(&mut s));
    assert_eq!(
        s.camera_checksum(),
        cameras["left"]["checksum"].as_str().unwrap()
    );

    let right = &cameras["right"];
    s.set_formula(right["formula"].as_str().unwrap()).unwrap();
    s.reset(right["seed"].as_u64().unwrap());
    while !s.state().done {
        s.autopilot().unwrap();
    }
    assert_eq!(s.state().status, Status::True);
    assert!(ink_pixels(&mut s) > 50, "{}", ink_pixels(&mut s));
    assert_eq!(s.camera_checksum(), right["checksum"].as_str().unwrap());
}

#[test]
fn keys_map_to_each_worlds_actions() {
    let s = nav();
    assert_eq!(s.action_for_key("ArrowLeft"), Some(Action::Discrete(0)));
    assert_eq!(s.action_for_key("ArrowRight"), Some(Action::Discrete(1)));
    assert_eq!(s.action_for_key("ArrowUp"), Some(Action::Discrete(2)));
    assert_eq!(s.action_for_key("w"), None);
    let arm = WorldSession::new("arm").unwrap();
    assert_eq!(
        arm.action_for_key("W"),
        Some(Action::Continuous([0.0, 1.0, 0.0]))
    );
    assert_eq!(
        arm.action_for_key("q"),
        Some(Action::Continuous([0.0, 0.0, 1.0]))
    );
    assert_eq!(arm.action_for_key("ArrowUp"), None);
    let mut s = nav();
    let err = s.key("x").unwrap_err();
    assert!(
        matches!(&err, WebError::NoSuchKey { key, .. } if key == "x"),
        "{err}"
    );
    assert!(err.to_string().contains("`x`"), "{err}");
    assert_eq!(s.state().steps, 0);
}

#[test]
fn a_step_reports_reward_return_symbols_and_the_progressed_formula() {
    let mut s = nav();
    s.set_formula("F(check_letter_left & F reach_redbox)")
        .unwrap();
    let r = s.key("ArrowUp").unwrap();
    assert_eq!(r.state.reward, Some(-0.01));
    assert_eq!(r.state.steps, 1);
    assert_eq!(r.state.formula, "F(check_letter_left & F reach_redbox)");
    assert_eq!(r.state.next.as_deref(), Some("check_letter_left"));
    assert!(
        r.state
            .areas
            .iter()
            .any(|a| a.is_next && a.proposition == "check_letter_left")
    );
    assert_eq!(r.state.status, Status::Pending);
}

#[test]
fn finished_episodes_refuse_steps_until_reset() {
    let mut s = nav();
    s.set_formula("F check_letter_left").unwrap();
    let f = fixture();
    assert_eq!(replay(&mut s, &f), Status::True);
    let err = s.key("ArrowUp").unwrap_err();
    assert!(matches!(err, WebError::EpisodeOver), "{err}");
    assert!(err.to_string().contains("Reset"), "{err}");
    s.reset(1);
    assert!(s.key("ArrowUp").is_ok());
}

#[test]
fn bad_formulas_and_specs_change_nothing() {
    let mut s = nav();
    s.set_formula("F reach_redbox").unwrap();
    let before = s.state();
    let err = s.set_formula("F read_meter").unwrap_err();
    assert!(matches!(err, WebError::Env(_)), "{err}");
    assert!(err.to_string().contains("read_meter"), "{err}");
    assert!(s.set_formula("F (").is_err());
    let bad = SymbolSpec::Area(AreaSpec {
        d: 0.2,
        theta_deg: 0.0,
        r_d: 1.0,
    });
    let err = s
        .set_spec("check_letter_right", bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains('d'), "{err}");
    assert!(s.set_spec("nonsense", bad).is_err());
    assert!(
        s.drag_area("reach_redbox", 1.0, 1.0).is_err(),
        "reach discs do not move"
    );
    assert!(s.drag_area("check_letter_left", f32::NAN, 1.0).is_err());
    assert_eq!(s.state(), before);
}

#[test]
fn dragging_a_disc_moves_its_centre_within_the_paper_ranges() {
    let mut s = nav();
    let before = area(&s, "check_letter_left");
    assert_eq!(before.centre, vec![2.5, 5.0]);
    s.drag_area("check_letter_left", 2.0, 6.0).unwrap();
    let SymbolSpec::Area(a) = area(&s, "check_letter_left").spec else {
        panic!("an area spec");
    };
    assert!((a.d - 5f32.sqrt()).abs() < 1e-5);
    assert!((a.theta_deg - 26.565_05).abs() < 1e-3, "{}", a.theta_deg);
    // Far away and behind the wall's normal: clamped to d = 4, θ = 60°.
    s.drag_area("check_letter_left", 1.0, 9.9).unwrap();
    let SymbolSpec::Area(a) = area(&s, "check_letter_left").spec else {
        panic!("an area spec");
    };
    assert_eq!((a.d, a.theta_deg), (4.0, 60.0));
    // The right letter's normal points to −x: θ is measured from it.
    s.drag_area("check_letter_right", 8.0, 5.0).unwrap();
    let SymbolSpec::Area(a) = area(&s, "check_letter_right").spec else {
        panic!("an area spec");
    };
    assert!((a.d - 2.0).abs() < 1e-5 && a.theta_deg.abs() < 1e-4);
}

#[test]
fn the_rim_changes_the_radius_only_outside_the_paper_ranges() {
    let mut s = nav();
    assert_eq!(s.grab(2.5, 5.0), Some(("check_letter_left".into(), false)));
    assert_eq!(s.grab(3.5, 5.0), Some(("check_letter_left".into(), true)));
    assert_eq!(s.grab(5.0, 5.0), None);
    s.drag_rim("check_letter_left", 4.0, 5.0).unwrap();
    assert_eq!(
        area(&s, "check_letter_left").radius,
        1.0,
        "the paper fixes r_d = 1"
    );
    let state = s.set_paper_ranges(false).unwrap();
    assert_eq!(state.ranges, explore_ranges());
    s.drag_rim("check_letter_left", 4.0, 5.0).unwrap();
    assert!((area(&s, "check_letter_left").radius - 1.5).abs() < 1e-5);
    // Back to the paper's ranges: specs are clamped into them.
    let state = s.set_paper_ranges(true).unwrap();
    assert!(state.paper_ranges);
    assert_eq!(area(&s, "check_letter_left").radius, 1.0);
}

#[test]
fn the_arm_world_reports_cones_in_three_dimensions() {
    let mut s = WorldSession::new("arm").unwrap();
    s.set_formula("F(read_meter & F check_rust_valve)").unwrap();
    let state = s.state();
    assert_eq!(state.agent.len(), 3);
    assert_eq!(state.heading_deg, None);
    assert_eq!(state.areas.len(), 3);
    assert!(
        state
            .areas
            .iter()
            .all(|a| a.centre.len() == 3 && a.radius == 0.15)
    );
    assert_eq!(state.landmarks.len(), 3);
    let r = s.key("w").unwrap();
    assert!((r.state.agent[1] - state.agent[1] - 0.02).abs() < 1e-6);
    assert!(s.drag_area("read_meter", 0.0, 0.0).is_err());
}

#[test]
fn formulas_find_the_scenario_that_has_their_propositions() {
    assert_eq!(
        WorldSession::scenario_for("F read_meter", "nav1"),
        Some("arm")
    );
    assert_eq!(
        WorldSession::scenario_for("F reach_redbox", "nav2"),
        Some("nav2")
    );
    assert_eq!(
        WorldSession::scenario_for("F reach_redbox", "arm"),
        Some("nav1")
    );
    assert_eq!(
        WorldSession::scenario_for("F check_letter_left_2", "nav1"),
        Some("nav2")
    );
    assert_eq!(WorldSession::scenario_for("F banana", "nav1"), None);
    assert_eq!(WorldSession::scenario_for("F (", "nav1"), None);
}

/// A checkpoint of a tiny navigation-scenario-1 run (state).
fn nav1_checkpoint() -> Vec<u8> {
    let config = serde_json::from_str(crate::train::tests::TINY).unwrap();
    let mut trainer = siams_train::Trainer::new(config).unwrap();
    trainer.step_blocking().unwrap();
    trainer.checkpoint_blocking().unwrap()
}

#[test]
fn a_loaded_policy_drives_the_agent_and_keeps_driving_after_a_drag() {
    let bytes = nav1_checkpoint();
    let mut s = nav();
    s.set_formula("F check_letter_left").unwrap();
    let err = s.policy_step().unwrap_err();
    assert!(matches!(err, WebError::NoPolicy), "{err}");
    assert!(err.to_string().contains("no policy"), "{err}");
    let info = s.set_policy(&bytes, 1).unwrap();
    assert_eq!(
        (info.scenario.name(), info.obs),
        ("nav1", siams_env::ObsMode::State)
    );
    let start = s.state();
    let mut moved = false;
    for k in 0..30 {
        if k == 10 {
            // Dragging the area between steps changes the spec the policy reads.
            s.drag_area("check_letter_left", 2.0, 5.0).unwrap();
        }
        match s.policy_step() {
            Ok(report) => moved |= report.state.agent != start.agent,
            Err(e) => {
                assert!(matches!(e, WebError::EpisodeOver), "{e}");
                break;
            }
        }
    }
    assert!(moved, "the policy never moved the agent");
    assert!(s.state().steps > 0);
}

#[test]
fn a_policy_of_another_world_or_a_bad_file_is_refused_and_the_old_one_stays() {
    let bytes = nav1_checkpoint();
    let mut arm = WorldSession::new("arm").unwrap();
    let err = arm.set_policy(&bytes, 0).unwrap_err().to_string();
    assert!(err.contains("nav scenario nav1"), "{err}");
    let mut s = nav();
    s.set_policy(&bytes, 0).unwrap();
    let err = s.set_policy(&bytes[..64], 0).unwrap_err();
    assert!(matches!(err, WebError::Train(_)), "{err}");
    assert!(s.policy_step().is_ok(), "the first policy stays");
}

/// The value map the browser tests compare the page's with (tests/browser/fixtures), as
/// `siams value-map` computed it natively.
const VALUE_MAP: &str = include_str!("../../../tests/browser/fixtures/value-map-nav1.json");

/// The shipped nav1 agent.
const NAV1: &[u8] = include_bytes!("../../../web/policies/nav1.bin");

#[test]
fn the_value_overlay_is_the_native_value_map_with_its_colours() {
    let f: Value = serde_json::from_str(VALUE_MAP).unwrap();
    let mut s = WorldSession::new(f["scenario"].as_str().unwrap()).unwrap();
    assert!(s.value_map(20).is_err(), "no policy loaded yet");
    s.set_policy(NAV1, 0).unwrap();
    s.set_formula(f["formula"].as_str().unwrap()).unwrap();
    let spec = &f["spec"];
    let area = AreaSpec {
        d: spec["d"].as_f64().unwrap() as f32,
        theta_deg: spec["theta_deg"].as_f64().unwrap() as f32,
        r_d: spec["r_d"].as_f64().unwrap() as f32,
    };
    s.set_spec(
        spec["proposition"].as_str().unwrap(),
        SymbolSpec::Area(area),
    )
    .unwrap();
    s.reset(f["seed"].as_u64().unwrap());
    let before = s.state();
    let overlay = s.value_map(f["cells"].as_u64().unwrap() as usize).unwrap();
    assert_eq!(
        serde_json::to_value(s.state()).unwrap(),
        serde_json::to_value(before).unwrap()
    );
    let cells = f["map"]["cells"].as_array().unwrap();
    assert_eq!(overlay.map.cells.len(), cells.len());
    for (got, want) in overlay.map.cells.iter().zip(cells) {
        match (got.value, want["value"].as_f64()) {
            (Some(g), Some(w)) => assert!(
                (f64::from(g) - w).abs() < 1e-5,
                "{g} vs {w} at ({}, {})",
                got.x,
                got.y
            ),
            (g, w) => assert_eq!(g.is_some(), w.is_some(), "at ({}, {})", got.x, got.y),
        }
        assert_eq!(
            got.heading_deg,
            want["heading_deg"].as_f64().map(|h| h as f32)
        );
    }
    // The colours run along the value ramp from the lowest cell to the highest.
    let (lo, hi) = (overlay.map.lowest.unwrap(), overlay.map.highest.unwrap());
    for (cell, colour) in overlay.map.cells.iter().zip(&overlay.colours) {
        assert_eq!(cell.value.is_some(), colour.is_some());
        if cell.value == Some(lo) {
            assert_eq!(colour.as_deref(), Some("#440154"));
        }
        if cell.value == Some(hi) {
            assert_eq!(colour.as_deref(), Some("#fde725"));
        }
    }
    assert!(
        s.value_map(0)
            .unwrap_err()
            .to_string()
            .contains("value map: 0 columns")
    );
}
