//! What the page shows that Rust knows: the playground's preset formulas, the keys that drive
//! each world (with their help text, from the worlds' action constants), the spec fields'
//! names, labels and steps, and the detectable areas' palette. web/*.js draws these as sent and
//! restates none of them.

use serde::Serialize;
use siams_env::{Action, Scenario, arm, nav};
use siams_spec::{SpecKind, SymbolSpec};

/// The playground's presets: a label and a formula (one in LTL2Action's prefix form).
pub const PRESETS: [(&str, &str); 6] = [
    (
        "Arm: read the meter, then check the rusty valve",
        "F(read_meter & F check_rust_valve)",
    ),
    (
        "Navigation: the red box, then the left letter",
        "F(reach_redbox & F check_letter_left)",
    ),
    (
        "Navigation: blue box, left letter, red box, right letter",
        "F(reach_bluebox & F(check_letter_left & F(reach_redbox & F check_letter_right)))",
    ),
    (
        "Navigation: avoid the left letter until the blue box",
        "!check_letter_left U reach_bluebox",
    ),
    (
        "Navigation: never the red box, eventually the right letter",
        "G !reach_redbox & F check_letter_right",
    ),
    (
        "Prefix form (LTL2Action): the red box, and no left letter before the blue box",
        r#"["and", ["eventually", "reach_redbox"], ["until", ["not", "check_letter_left"], "reach_bluebox"]]"#,
    ),
];

/// A preset as the page lists it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Preset {
    /// What it is, in words.
    pub label: &'static str,
    /// The formula.
    pub formula: &'static str,
}

/// The presets, for the page.
pub fn presets() -> Vec<Preset> {
    PRESETS
        .iter()
        .map(|&(label, formula)| Preset { label, formula })
        .collect()
}

/// How many steps the page's success ramp has ([`success_colours`]): a rate is shown at the
/// nearest of `0, 1/255, …, 1`.
pub const SUCCESS_STEPS: usize = 256;

/// Fig. 5's colours for the page ([`siams_report::success_colour`], sampled).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SuccessColours {
    /// `ramp[i]`: the colour of a success rate of `i / (SUCCESS_STEPS − 1)`.
    pub ramp: Vec<String>,
    /// A cell not tested.
    pub untested: String,
}

/// The success ramp at [`SUCCESS_STEPS`] rates and the colour of an untested cell.
pub fn success_colours() -> SuccessColours {
    let last = (SUCCESS_STEPS - 1) as f64;
    SuccessColours {
        ramp: (0..SUCCESS_STEPS)
            .map(|i| {
                siams_report::success_colour(Some(i as f64 / last))
                    .unwrap_or(siams_report::UNTESTED)
                    .hex()
            })
            .collect(),
        untested: siams_report::UNTESTED.hex(),
    }
}

/// A scenario as the page's selects list it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScenarioChoice {
    /// Its name (`nav1`, `nav2`, `arm`): the option's value, the link's `s`, the config's.
    pub name: &'static str,
    /// What the selects show.
    pub label: &'static str,
}

/// What the page calls `scenario`.
pub fn scenario_label(scenario: Scenario) -> &'static str {
    match scenario {
        Scenario::Nav1 => "Navigation 1 (4 symbols)",
        Scenario::Nav2 => "Navigation 2 (letters twice)",
        Scenario::Arm => "Arm inspection (3 symbols)",
    }
}

/// Every scenario, in [`Scenario::ALL`]'s order, for the page's selects (the world's and the
/// training panel's).
pub fn scenario_choices() -> Vec<ScenarioChoice> {
    Scenario::ALL
        .iter()
        .map(|&s| ScenarioChoice {
            name: s.name(),
            label: scenario_label(s),
        })
        .collect()
}

/// One key that drives a world: the key (as `KeyboardEvent.key`, letters lower case), what
/// it does, and the action it takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveKey {
    /// The key.
    pub key: &'static str,
    /// Its label in the help text.
    pub label: &'static str,
    /// The action.
    pub action: Action,
}

/// The room's keys: turn left, turn right, forward (its discrete actions 0, 1, 2).
pub const NAV_KEYS: [DriveKey; 3] = [
    DriveKey {
        key: "ArrowLeft",
        label: "←",
        action: Action::Discrete(0),
    },
    DriveKey {
        key: "ArrowRight",
        label: "→",
        action: Action::Discrete(1),
    },
    DriveKey {
        key: "ArrowUp",
        label: "↑",
        action: Action::Discrete(2),
    },
];

/// The arm's keys: a full displacement along one axis each.
pub const ARM_KEYS: [DriveKey; 6] = [
    DriveKey {
        key: "w",
        label: "W",
        action: Action::Continuous([0.0, 1.0, 0.0]),
    },
    DriveKey {
        key: "s",
        label: "S",
        action: Action::Continuous([0.0, -1.0, 0.0]),
    },
    DriveKey {
        key: "a",
        label: "A",
        action: Action::Continuous([-1.0, 0.0, 0.0]),
    },
    DriveKey {
        key: "d",
        label: "D",
        action: Action::Continuous([1.0, 0.0, 0.0]),
    },
    DriveKey {
        key: "q",
        label: "Q",
        action: Action::Continuous([0.0, 0.0, 1.0]),
    },
    DriveKey {
        key: "e",
        label: "E",
        action: Action::Continuous([0.0, 0.0, -1.0]),
    },
];

/// The keys of `world` (`nav` or `arm`).
pub fn drive_keys(world: &str) -> &'static [DriveKey] {
    match world {
        "nav" => &NAV_KEYS,
        _ => &ARM_KEYS,
    }
}

/// The help text for `world`'s keys, with the sizes of its steps.
pub fn key_help(world: &str) -> String {
    match world {
        "nav" => format!(
            "← / → turn {}°, ↑ forward {} m",
            nav::TURN_STEP_DEG,
            nav::FORWARD_STEP
        ),
        _ => format!(
            "W / S forward / back, A / D left / right, Q / E up / down ({} cm a step)",
            arm::MAX_DISPLACEMENT * 100.0
        ),
    }
}

/// One field of a spec, as the page's spec table shows it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpecField {
    /// The field's name in the spec (`d`, `theta_deg`, …), in [`SymbolSpec::field_names`]
    /// order.
    pub name: &'static str,
    /// Its label with its unit.
    pub label: &'static str,
    /// The step of its number field.
    pub step: f32,
}

/// The fields of a `kind` spec, in the order the command line and links write them.
pub fn spec_fields(kind: SpecKind) -> Vec<SpecField> {
    SymbolSpec::field_names(kind)
        .split(", ")
        .map(|name| {
            let (label, step) = match (kind, name) {
                (_, "theta_deg") => ("θ (°)", if kind == SpecKind::Cone { 5.0 } else { 1.0 }),
                (SpecKind::Cone, "d") => ("d (m)", 0.01),
                (_, "d") => ("d (m)", 0.1),
                (SpecKind::Cone, "r_d") => ("r_d (m)", 0.01),
                (_, "r_d") => ("r_d (m)", 0.1),
                (_, "r_c") => ("r_c (m)", 0.01),
                _ => ("distance (m)", 0.05),
            };
            SpecField { name, label, step }
        })
        .collect()
}

/// A spec in words, with the spec table's labels: `d (m) 2.5, θ (°) 30, r_d (m) 1`.
pub fn spec_text(spec: &SymbolSpec) -> String {
    spec_fields(spec.kind())
        .iter()
        .zip(spec.values())
        .map(|(field, value)| format!("{} {}", field.label, round_for_text(value)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `value` with at most two decimals and no trailing zeros.
fn round_for_text(value: f32) -> String {
    let text = format!("{value:.2}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}

/// The colours the page's map draws a world in (`#rrggbb`), the worlds' own.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MapColours {
    /// Around the world.
    pub background: String,
    /// The floor.
    pub floor: String,
    /// The walls' outline (`null` for the arm, which has none around it).
    pub wall: Option<String>,
    /// The agent (or end effector).
    pub agent: String,
    /// The second agent beside it, when the page runs two (a colour no world uses).
    pub rival: String,
}

/// The second agent's colour on the map: a cyan that stands out on both floors and from
/// every detectable area's colour.
const RIVAL: [u8; 3] = [0, 220, 255];

/// `world`'s map colours.
pub fn map_colours(world: &str) -> MapColours {
    match world {
        "nav" => MapColours {
            background: hex(nav::SKY),
            floor: hex(nav::FLOOR),
            wall: Some(hex(nav::WALL)),
            agent: hex(nav::AGENT),
            rival: hex(RIVAL),
        },
        _ => MapColours {
            background: hex(arm::SKY),
            floor: hex(arm::FLOOR),
            wall: None,
            agent: hex(arm::END_EFFECTOR),
            rival: hex(RIVAL),
        },
    }
}

fn hex([r, g, b]: [u8; 3]) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// The colour of the `index`-th proposition's detectable area (`#rrggbb`), the top view's.
pub fn area_colour(index: usize) -> String {
    hex(siams_env::view::AREA_COLOURS[index % siams_env::view::AREA_COLOURS.len()])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_fields_follow_the_specs_field_order() {
        let names = |kind| spec_fields(kind).iter().map(|f| f.name).collect::<Vec<_>>();
        assert_eq!(names(SpecKind::Area), ["d", "theta_deg", "r_d"]);
        assert_eq!(names(SpecKind::Cone), ["d", "r_c", "theta_deg", "r_d"]);
        assert_eq!(names(SpecKind::Reach), ["distance"]);
        assert_eq!(spec_fields(SpecKind::Cone)[2].step, 5.0);
    }

    #[test]
    fn spec_text_labels_each_value() {
        let area = SymbolSpec::from_values(SpecKind::Area, &[2.5, 30.0, 1.0]).unwrap();
        assert_eq!(spec_text(&area), "d (m) 2.5, θ (°) 30, r_d (m) 1");
        let cone = SymbolSpec::from_values(SpecKind::Cone, &[0.404, 0.15, -0.001, 0.12]).unwrap();
        assert_eq!(
            spec_text(&cone),
            "d (m) 0.4, r_c (m) 0.15, θ (°) 0, r_d (m) 0.12"
        );
    }

    #[test]
    fn keys_and_help_come_from_the_worlds() {
        assert_eq!(key_help("nav"), "← / → turn 30°, ↑ forward 0.5 m");
        assert!(key_help("arm").contains("(2 cm a step)"));
        assert_eq!(drive_keys("nav").len(), 3);
        assert_eq!(area_colour(0), "#78c878");
        assert_eq!(area_colour(6), area_colour(0));
        let room = map_colours("nav");
        assert_eq!(
            (room.floor.as_str(), room.wall.as_deref()),
            ("#5c5c60", Some("#b0a896"))
        );
        assert_eq!(map_colours("arm").wall, None);
    }
}
