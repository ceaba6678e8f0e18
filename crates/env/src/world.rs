//! The [`World`] trait: an environment's physics, geometry and views, without any task.
//!
//! A world knows where its symbols' anchors are and how the agent moves; the taskable wrapper
//! ([`crate::TaskEnv`]) adds the formula, the mapping specifications and the reward.

use glam::{Vec2, Vec3};
use rand_chacha::ChaCha8Rng;
use siams_render::{Camera, Scene, TopView};
use siams_spec::{Anchor, Pose, SpecKind, SymbolSpec};

use crate::{Action, EnvError, Space};

/// Where the next symbol is satisfied: what scripted controllers steer to and the arm camera
/// looks at. Never part of an observation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// The detectable region's centre (on the floor, z = 0, for planar specs).
    pub centre: Vec3,
    /// The detectable region's radius.
    pub radius: f32,
    /// The heading the agent must face within the region, if the spec asks for one (radians).
    pub heading: Option<f32>,
    /// The centre of the object the symbol is about (the point the arm camera looks at).
    pub focus: Vec3,
}

/// A thing in the world a map draws: a box, a lettered sign, an inspected object.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Landmark {
    /// What it is (`red box`, `LE`, `meter`, …).
    pub name: &'static str,
    /// Its centre.
    pub centre: Vec3,
    /// Its half extents before its yaw.
    pub half_extents: Vec3,
    /// Its rotation about +z (radians).
    pub yaw: f32,
    /// Its colour.
    pub colour: siams_render::Rgb,
}

/// An environment's physics and geometry: reset, move, pose, views, state.
///
/// Implementations must be deterministic: the same RNG state and actions give the same poses.
pub trait World: Send {
    /// Short name (`nav`, `arm`).
    fn name(&self) -> &'static str;
    /// The world's symbols, in a fixed order.
    fn symbols(&self) -> &'static [&'static str];
    /// Where symbol `index` is anchored.
    fn anchor(&self, index: usize) -> Anchor;
    /// The kind of spec symbol `index` takes.
    fn spec_kind(&self, index: usize) -> SpecKind;
    /// The spec symbol `index` gets when nobody chose one.
    fn default_spec(&self, index: usize) -> SymbolSpec;
    /// The action space.
    fn action_space(&self) -> Space;
    /// The episode's time limit in steps.
    fn max_steps(&self) -> u32;
    /// Starts a new episode: draws the start pose from `rng`.
    fn reset(&mut self, rng: &mut ChaCha8Rng);
    /// Applies one action (already checked against [`World::action_space`]).
    fn apply(&mut self, action: &Action);
    /// The agent's pose, as the evaluation functions ψ read it.
    fn pose(&self) -> Pose;
    /// The agent's camera; `focus` is the next target's object centre, if any (the arm's
    /// camera looks at it, the navigation camera ignores it).
    fn camera(&self, focus: Option<Vec3>) -> Camera;
    /// The static scene the camera sees.
    fn scene(&self) -> &Scene;
    /// The world rectangle a top-down view shows.
    fn top_view(&self) -> TopView;
    /// Adds a marker for the agent (and its heading) to `scene`, for top-down views.
    fn add_agent_marker(&self, scene: &mut Scene);
    /// The length of the `state` observation.
    fn state_len(&self) -> usize;
    /// Writes the `state` observation into `out` (`state_len` values): the full state of the
    /// world as numbers, whatever the camera shows. It must not depend on any mapping
    /// specification or task.
    fn write_state(&self, out: &mut [f32]);
    /// The things a map of the world draws.
    fn landmarks(&self) -> Vec<Landmark>;
    /// The scripted controller's action towards `target`: the page's autopilot and the tests
    /// that check every symbol is reachable. It reads the pose and the obstacles, never the
    /// formula.
    fn scripted_action(&self, target: &Target) -> Action;
    /// The headings a value map considers at each floor point: the navigation agent's 12
    /// (every 30° turn step); the arm's end effector has no heading, so 1.
    fn map_headings(&self) -> usize;
    /// The arrow a value map draws for `action` taken facing `heading`: the direction it
    /// takes the agent on the floor, at most 1 long (the rooms: along the heading after the
    /// action, 1 for a step forward and ½ for a turn; the arm: the end effector's (dx, dy)).
    fn map_arrow(&self, heading: f32, action: &Action) -> Vec2;
    /// The agent's floor point and heading now (the arm: the end effector's x and y, heading 0).
    fn floor_pose(&self) -> (Vec2, f32);
    /// Puts the agent at floor point `at` facing `heading` (the arm: its end effector above
    /// `at` at its height now; the heading ignored); returns whether it is there (false, and
    /// nothing moved, where the agent does not fit: inside a box or a wall, outside the arm's
    /// workspace).
    fn place_on_floor(&mut self, at: Vec2, heading: f32) -> bool;
}

/// The index of `symbol` among the world's symbols.
pub(crate) fn symbol_index(world: &dyn World, symbol: &str) -> Result<usize, EnvError> {
    world
        .symbols()
        .iter()
        .position(|s| *s == symbol)
        .ok_or_else(|| EnvError::UnknownSymbol {
            env: world.name(),
            symbol: symbol.to_owned(),
            known: world.symbols().join(", "),
        })
}

/// `angle` wrapped into `[-π, π)`.
pub(crate) fn wrap_angle(angle: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    let wrapped = angle - TAU * libm::floorf((angle + PI) / TAU);
    if wrapped >= PI {
        wrapped - TAU
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_wrap_into_the_half_open_circle() {
        use std::f32::consts::PI;
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-6);
        assert!((wrap_angle(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-6);
        assert!((wrap_angle(0.25) - 0.25).abs() < 1e-7);
        let w = wrap_angle(PI);
        assert!((-PI..PI).contains(&w));
    }
}
