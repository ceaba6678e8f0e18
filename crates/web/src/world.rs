//! The page's world view: a taskable environment ([`siams_env::TaskEnv`]) that a person drives
//! by keyboard, with detectable areas to drag.

use siams_env::{ObsMode, TaskEnv, world_by_name};
use siams_ltl::sample::Scenario;

/// One environment as the page plays it.
pub struct WorldSession {
    env: TaskEnv,
}

impl WorldSession {
    /// The world `env` (`nav` or `arm`) with `scenario`'s propositions (`nav1`, `nav2`, `arm`).
    pub fn new(env: &str, scenario: &str) -> Result<Self, String> {
        let world = world_by_name(env).map_err(|e| e.to_string())?;
        let scenario = Scenario::by_name(scenario).map_err(|e| e.to_string())?;
        let env = TaskEnv::new(world, scenario, ObsMode::Pixels).map_err(|e| e.to_string())?;
        Ok(WorldSession { env })
    }

    /// The environment.
    pub fn env(&self) -> &TaskEnv {
        &self.env
    }
}
