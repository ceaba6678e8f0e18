//! The paper's scenarios, each the one owner of what it implies: its world, its propositions
//! (and the world symbol each is evaluated as), its curriculum, and its defaults.
//!
//! | scenario | world | propositions | levels | FiLM layers | paper's budget |
//! |---|---|---|---|---|---|
//! | `nav1` | `nav` | the four symbols once each | 1..4 | last | 40 M steps |
//! | `nav2` | `nav` | the boxes once, each letter twice (`check_letter_left_1`, `_2`, …) | 1..6 | last | 50 M steps |
//! | `arm` | `arm` | the three objects once each | 1..2 | all | 30 M steps |
//!
//! In scenario 2 the two propositions of a letter are evaluated as the same world symbol, each
//! with its own mapping specification.

use serde::{Deserialize, Serialize};
use siams_ltl::Store;
use siams_ltl::sample::{Curriculum, SamplerError};

use crate::world::World;
use crate::{EnvError, arm, nav};

/// One of the paper's curriculum scenarios.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
pub enum Scenario {
    /// Navigation scenario 1: the four navigation symbols once each, levels 1..4.
    #[default]
    #[serde(rename = "nav1")]
    Nav1,
    /// Navigation scenario 2: `{p1, p2, p3, p3, p4, p4}`, each letter checked twice with
    /// different specs, levels 1..6.
    #[serde(rename = "nav2")]
    Nav2,
    /// The arm inspection scenario: three objects, levels 1 and 2 (as the paper trains it).
    #[serde(rename = "arm")]
    Arm,
}

/// One proposition of a scenario and the world symbol it is evaluated as.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct ScenarioSymbol {
    /// The proposition that stands for this entry in task formulas.
    pub proposition: String,
    /// The world symbol it is evaluated as (with this entry's own spec).
    pub symbol: &'static str,
}

impl Scenario {
    /// Every scenario, in the paper's table order.
    pub const ALL: [Scenario; 3] = [Scenario::Nav1, Scenario::Nav2, Scenario::Arm];

    /// Its short name: `nav1`, `nav2` or `arm`.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Nav1 => "nav1",
            Scenario::Nav2 => "nav2",
            Scenario::Arm => "arm",
        }
    }

    /// The name of the world it runs in: `nav` or `arm`.
    pub fn world_name(self) -> &'static str {
        match self {
            Scenario::Nav1 | Scenario::Nav2 => "nav",
            Scenario::Arm => "arm",
        }
    }

    /// A fresh world for it.
    pub fn world(self) -> Box<dyn World> {
        match self {
            Scenario::Nav1 | Scenario::Nav2 => Box::new(nav::NavWorld::new()),
            Scenario::Arm => Box::new(arm::ArmWorld::new()),
        }
    }

    /// Its propositions in order, each with the world symbol it is evaluated as.
    pub fn symbols(self) -> Vec<ScenarioSymbol> {
        let once = |symbols: &[&'static str]| {
            symbols
                .iter()
                .map(|&symbol| ScenarioSymbol {
                    proposition: symbol.to_owned(),
                    symbol,
                })
                .collect()
        };
        match self {
            Scenario::Nav1 => once(&nav::SYMBOLS),
            Scenario::Arm => once(&arm::SYMBOLS),
            Scenario::Nav2 => nav::SYMBOLS
                .iter()
                .flat_map(|&symbol| {
                    let copies = if symbol.starts_with("check_letter") {
                        2
                    } else {
                        1
                    };
                    (1..=copies).map(move |i| ScenarioSymbol {
                        proposition: if copies == 1 {
                            symbol.to_owned()
                        } else {
                            format!("{symbol}_{i}")
                        },
                        symbol,
                    })
                })
                .collect(),
        }
    }

    /// Its propositions' names, in order.
    pub fn propositions(self) -> Vec<String> {
        self.symbols().into_iter().map(|s| s.proposition).collect()
    }

    /// The highest curriculum level (the paper's: 4, 6 and 2).
    pub fn max_level(self) -> usize {
        match self {
            Scenario::Nav1 => 4,
            Scenario::Nav2 => 6,
            Scenario::Arm => 2,
        }
    }

    /// Its curriculum's task sets, built in `store`.
    pub fn curriculum(self, store: &mut Store) -> Result<Curriculum, SamplerError> {
        let names = self.propositions();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        Curriculum::new(store, &names, self.max_level())
    }

    /// How many of the state encoder's last layers FiLM modulates by default: the last one for
    /// navigation, all three for the arm, as Table 2's caption says the paper's other results
    /// use ("applying modulations only to the last layer for navigation and to all layers for
    /// inspection").
    ///
    /// The paper contradicts itself for navigation: Table 2's bold (best) navigation cell is
    /// "last and 2nd layers" (0.90 ± 0.16, against 0.88 ± 0.20 for the last layer alone), and
    /// Table 1's nav2 SIAMS figure, 0.90 ± 0.16, is that row's, not the last layer's. siams
    /// follows the caption's words; Table 2's grids run all three placements, so the choice
    /// is measured rather than assumed (`docs/results`).
    pub fn film_last_layers(self) -> usize {
        match self {
            Scenario::Nav1 | Scenario::Nav2 => 1,
            Scenario::Arm => 3,
        }
    }

    /// The paper's training budget in environment steps: 40 M (nav1), 50 M (nav2), 30 M (arm).
    pub fn paper_steps(self) -> u64 {
        match self {
            Scenario::Nav1 => 40_000_000,
            Scenario::Nav2 => 50_000_000,
            Scenario::Arm => 30_000_000,
        }
    }
}

impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Scenario {
    type Err = EnvError;

    fn from_str(s: &str) -> Result<Self, EnvError> {
        Scenario::ALL
            .into_iter()
            .find(|scenario| scenario.name() == s)
            .ok_or_else(|| EnvError::UnknownScenario(s.to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_ones_are_named() {
        for scenario in Scenario::ALL {
            assert_eq!(scenario.name().parse::<Scenario>().unwrap(), scenario);
            let json = serde_json::to_string(&scenario).unwrap();
            assert_eq!(json, format!("\"{}\"", scenario.name()));
        }
        let err = "nav3".parse::<Scenario>().unwrap_err().to_string();
        assert!(
            err.contains("nav3") && err.contains("nav1, nav2, arm"),
            "{err}"
        );
    }

    #[test]
    fn each_scenario_knows_its_world_and_levels() {
        let mut store = Store::new();
        let sizes: Vec<Vec<usize>> = Scenario::ALL
            .iter()
            .map(|s| {
                let c = s.curriculum(&mut store).unwrap();
                (1..=c.max_level()).map(|l| c.tasks(l).len()).collect()
            })
            .collect();
        assert_eq!(sizes[0], [4, 12, 24, 24]);
        assert_eq!(sizes[1], [6, 30, 120, 360, 720, 720]);
        assert_eq!(sizes[2], [3, 6]);
        assert_eq!(Scenario::Nav2.world().name(), "nav");
        assert_eq!(Scenario::Arm.world_name(), "arm");
        let letters: Vec<_> = Scenario::Nav2
            .symbols()
            .into_iter()
            .filter(|s| s.symbol == "check_letter_right")
            .map(|s| s.proposition)
            .collect();
        assert_eq!(letters, ["check_letter_right_1", "check_letter_right_2"]);
        // Every proposition is evaluated as one of its world's symbols.
        for scenario in Scenario::ALL {
            let world = scenario.world();
            for entry in scenario.symbols() {
                assert!(world.symbols().contains(&entry.symbol));
            }
        }
    }
}
