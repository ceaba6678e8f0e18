//! Scripted controllers that walk the agent to a [`Target`]: the "autopilot" of the page and of
//! the tests that check every symbol is reachable. They read the pose and the obstacles, never
//! the formula. Worlds expose them as [`crate::World::scripted_action`].

use glam::Vec2;
use siams_spec::Pose;

use crate::Action;
use crate::world::{Target, wrap_angle};

/// How far inside the target's radius the navigation script aims, as a fraction of it.
const NAV_INNER: f32 = 0.6;

/// The navigation action that brings a planar agent closer to `target`. Outside the inner part
/// of the area it considers its three headings after this step (unchanged, 30° left, 30° right)
/// and takes the one closest to the area's centre whose next forward step is not `blocked`
/// (moving forward when that is the current heading): this walks straight where it can and
/// slides around boxes where it cannot. Inside, it turns to the required heading. `None` when
/// the pose is not planar.
pub fn navigation_action(
    pose: &Pose,
    target: &Target,
    blocked: impl Fn(Vec2) -> bool,
) -> Option<Action> {
    let Pose::Planar { position, heading } = *pose else {
        return None;
    };
    let turn = crate::nav::TURN_STEP_DEG.to_radians();
    let delta = target.centre.truncate() - position;
    if delta.length() <= target.radius * NAV_INNER {
        let Some(required) = target.heading else {
            return Some(Action::Discrete(0));
        };
        let error = wrap_angle(required - heading);
        return Some(Action::Discrete(if error >= 0.0 { 0 } else { 1 }));
    }
    let goal = libm::atan2f(delta.y, delta.x);
    let options = [(2, heading), (0, heading + turn), (1, heading - turn)];
    let best = options
        .iter()
        .filter(|(_, h)| {
            let ahead = Vec2::new(libm::cosf(*h), libm::sinf(*h));
            !blocked(position + ahead * crate::nav::FORWARD_STEP)
        })
        .min_by(|a, b| {
            let error = |h: f32| wrap_angle(goal - h).abs();
            error(a.1).total_cmp(&error(b.1))
        });
    Some(Action::Discrete(best.map_or(0, |(action, _)| *action)))
}

/// The arm action that moves the end-effector straight towards `target`'s centre at full
/// speed, slowing down to land on it. `None` when the pose is not spatial.
pub fn arm_action(pose: &Pose, target: &Target) -> Option<Action> {
    let Pose::Spatial { position } = *pose else {
        return None;
    };
    let delta = (target.centre - position) / crate::arm::MAX_DISPLACEMENT;
    let scale = delta.abs().max_element().max(1.0);
    Some(Action::Continuous((delta / scale).to_array()))
}
