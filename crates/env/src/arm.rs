//! The arm inspection task (paper §VI-C), simplified to its end-effector.
//!
//! ```text
//!   side view (y → away from the robot, z ↑)        top view (x →, y ↑)
//!
//!                 ┌─┐ meter (−0.35, 0.85, 0.65)       meter    valve     pipe
//!     camera ●──▶ │ │                                   ▭        ▭        ╱
//!          ╱      └─┘                                    ↓ axis   ↓       ↙ axis
//!   robot ▮       ┌─┐ valve (0, 0.9, 0.35)
//!   base          └─┘                                          ● end-effector
//! ```
//!
//! The end-effector is a point moving inside the workspace box [`WORKSPACE_MIN`] ..
//! [`WORKSPACE_MAX`]: an action `[dx, dy, dz]` in `[-1, 1]³` moves it by
//! `MAX_DISPLACEMENT · [dx, dy, dz]`, clamped to the box (no joint limits, no collisions: the
//! box keeps it in front of the objects). Its camera looks at the next target object's centre
//! (as the paper computes the camera orientation from the target's coordinates), or straight
//! ahead (+y) when there is none. Each object's inspection axis points from its centre towards
//! the robot; the cone specs of `read_meter`, `check_rust_valve` and `check_leak_pipe` hang on
//! those axes. Episodes last [`MAX_STEPS`] steps.
//!
//! The paper uses Isaac Gym and a full arm; the positions, axes, workspace and step size here
//! are this crate's choices, each a named constant.

use glam::{Vec2, Vec3};
use rand_chacha::ChaCha8Rng;
use siams_render::{Camera, Quad, Rgb, Scene, Surface, TopView};
use siams_spec::{Anchor, ConeSpec, Pose, SpatialAnchor, SpecKind, SymbolSpec, uniform};

use crate::world::{Landmark, Target, World};
use crate::{Action, DType, Space};

/// The end-effector's reachable box, lower corner (m).
pub const WORKSPACE_MIN: Vec3 = Vec3::new(-0.7, -0.1, 0.02);
/// The end-effector's reachable box, upper corner (m).
pub const WORKSPACE_MAX: Vec3 = Vec3::new(0.7, 0.78, 1.1);
/// The largest displacement per step along each axis (m), reached at action ±1.
pub const MAX_DISPLACEMENT: f32 = 0.02;
/// The episode's time limit (steps), the paper's.
pub const MAX_STEPS: u32 = 500;
/// Where the end-effector starts, on average.
pub const START: Vec3 = Vec3::new(0.0, 0.1, 0.6);
/// The start position's uniform spread along each axis (±).
pub const START_HALF_SPREAD: f32 = 0.05;
/// The camera's vertical field of view (degrees).
pub const FOV_Y_DEG: f32 = 60.0;

/// The arm symbols (paper §VI-C; the paper spells the last one "leap"), in object order.
pub const SYMBOLS: [&str; 3] = ["read_meter", "check_rust_valve", "check_leak_pipe"];

/// The length of the arm `state` observation.
pub const STATE_LEN: usize = 30;

/// One inspected object: its centre, inspection axis, size and colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Object {
    /// The object's centre (the cone's apex).
    pub centre: Vec3,
    /// The unit inspection axis (the cone's axis), pointing towards the robot.
    pub axis: Vec3,
    /// The half extents of the box drawn for it (before its yaw).
    pub half_extents: Vec3,
    /// The colour drawn.
    pub colour: Rgb,
}

impl Object {
    /// The object's anchor: its centre, axis, and θ = 0 reference (straight up where the axis
    /// is horizontal).
    pub fn anchor(&self) -> SpatialAnchor {
        let up = Vec3::Z - self.axis * self.axis.dot(Vec3::Z);
        let reference = if up.length_squared() > 1e-6 {
            up.normalize()
        } else {
            Vec3::X
        };
        SpatialAnchor {
            centre: self.centre,
            axis: self.axis,
            reference,
        }
    }

    /// The yaw that turns the object's face towards its axis.
    fn yaw(&self) -> f32 {
        libm::atan2f(self.axis.y, self.axis.x) + std::f32::consts::FRAC_PI_2
    }
}

/// The three objects, in symbol order: meter, valve, pipe.
pub const OBJECTS: [Object; 3] = [
    Object {
        centre: Vec3::new(-0.35, 0.85, 0.65),
        axis: Vec3::NEG_Y,
        half_extents: Vec3::new(0.1, 0.03, 0.1),
        colour: [225, 225, 215],
    },
    Object {
        centre: Vec3::new(0.0, 0.9, 0.35),
        axis: Vec3::NEG_Y,
        half_extents: Vec3::new(0.12, 0.04, 0.12),
        colour: [170, 80, 40],
    },
    Object {
        centre: Vec3::new(0.4, 0.8, 0.55),
        // normalize(-0.5, -1, 0), written out so the constant is exact.
        axis: Vec3::new(-0.447_213_6, -0.894_427_2, 0.0),
        half_extents: Vec3::new(0.25, 0.05, 0.05),
        colour: [120, 130, 140],
    },
];

/// The sky's colour (the map's background).
pub const SKY: Rgb = [200, 205, 210];
/// The floor's colour.
pub const FLOOR: Rgb = [110, 105, 95];
const BACK_WALL: Rgb = [160, 165, 150];
const BASE: Rgb = [60, 60, 70];
/// The end effector's colour.
pub const END_EFFECTOR: Rgb = [240, 200, 40];

/// The arm inspection world: the end-effector's position and the static scene.
#[derive(Clone, Debug)]
pub struct ArmWorld {
    position: Vec3,
    scene: Scene,
}

impl Default for ArmWorld {
    fn default() -> Self {
        Self::new()
    }
}

impl ArmWorld {
    /// The workspace with the end-effector at [`START`] (call [`World::reset`] to draw one).
    pub fn new() -> Self {
        ArmWorld {
            position: START,
            scene: build_scene(),
        }
    }

    /// The end-effector's position.
    pub fn position(&self) -> Vec3 {
        self.position
    }

    /// Moves the end-effector to `position` clamped into the workspace (scripted tests and the
    /// page use this); a non-finite position changes nothing and returns false.
    pub fn place(&mut self, position: Vec3) -> bool {
        if !position.is_finite() {
            return false;
        }
        self.position = position.clamp(WORKSPACE_MIN, WORKSPACE_MAX);
        true
    }
}

fn build_scene() -> Scene {
    let mut scene = Scene::new(SKY);
    let (lo, hi) = (Vec2::new(-1.5, -1.0), Vec2::new(1.5, 1.2));
    scene.add_quad(Quad {
        corners: [
            Vec3::new(lo.x, lo.y, 0.0),
            Vec3::new(hi.x, lo.y, 0.0),
            Vec3::new(hi.x, hi.y, 0.0),
            Vec3::new(lo.x, hi.y, 0.0),
        ],
        surface: Surface::Flat(FLOOR),
    });
    // The wall behind the objects, seen from the robot.
    scene.add_quad(Quad {
        corners: [
            Vec3::new(lo.x, hi.y, 0.0),
            Vec3::new(hi.x, hi.y, 0.0),
            Vec3::new(hi.x, hi.y, 1.5),
            Vec3::new(lo.x, hi.y, 1.5),
        ],
        surface: Surface::Flat(BACK_WALL),
    });
    scene.add_box(
        Vec3::new(0.0, -0.35, 0.15),
        Vec3::new(0.12, 0.12, 0.15),
        0.0,
        BASE,
    );
    for object in &OBJECTS {
        scene.add_box(
            object.centre,
            object.half_extents,
            object.yaw(),
            object.colour,
        );
        // A post from the floor, so the objects do not float.
        scene.add_box(
            object.centre.with_z(object.centre.z / 2.0) - object.axis * 0.02,
            Vec3::new(0.015, 0.015, object.centre.z / 2.0),
            0.0,
            BASE,
        );
    }
    scene
}

impl World for ArmWorld {
    fn name(&self) -> &'static str {
        "arm"
    }

    fn symbols(&self) -> &'static [&'static str] {
        &SYMBOLS
    }

    fn anchor(&self, index: usize) -> Anchor {
        Anchor::Spatial(OBJECTS[index.min(OBJECTS.len() - 1)].anchor())
    }

    fn spec_kind(&self, _index: usize) -> SpecKind {
        SpecKind::Cone
    }

    /// The middle of the paper's ranges: d = 0.4, r_c = 0.15, θ = 0°, r_d = 0.15.
    fn default_spec(&self, _index: usize) -> SymbolSpec {
        SymbolSpec::Cone(ConeSpec {
            d: 0.4,
            r_c: 0.15,
            theta_deg: 0.0,
            r_d: 0.15,
        })
    }

    fn action_space(&self) -> Space {
        Space::Box {
            low: -1.0,
            high: 1.0,
            shape: vec![3],
            dtype: DType::F32,
        }
    }

    fn max_steps(&self) -> u32 {
        MAX_STEPS
    }

    fn reset(&mut self, rng: &mut ChaCha8Rng) {
        let s = START_HALF_SPREAD;
        let offset = Vec3::new(
            uniform(rng, -s, s),
            uniform(rng, -s, s),
            uniform(rng, -s, s),
        );
        self.position = START + offset;
    }

    fn apply(&mut self, action: &Action) {
        if let Action::Continuous(delta) = action {
            let moved = self.position + Vec3::from(*delta) * MAX_DISPLACEMENT;
            self.position = moved.clamp(WORKSPACE_MIN, WORKSPACE_MAX);
        }
    }

    fn pose(&self) -> Pose {
        Pose::Spatial {
            position: self.position,
        }
    }

    fn camera(&self, focus: Option<Vec3>) -> Camera {
        let target = focus
            .filter(|f| f.distance_squared(self.position) > 1e-8)
            .unwrap_or(self.position + Vec3::Y);
        Camera::look_at(self.position, target, FOV_Y_DEG)
    }

    fn scene(&self) -> &Scene {
        &self.scene
    }

    fn top_view(&self) -> TopView {
        TopView {
            min: Vec2::new(-0.9, -0.5),
            max: Vec2::new(0.9, 1.1),
        }
    }

    fn add_agent_marker(&self, scene: &mut Scene) {
        scene.add_box(self.position, Vec3::splat(0.03), 0.0, END_EFFECTOR);
    }

    fn state_len(&self) -> usize {
        STATE_LEN
    }

    fn landmarks(&self) -> Vec<Landmark> {
        OBJECTS
            .iter()
            .zip(["meter", "valve", "pipe"])
            .map(|(object, name)| Landmark {
                name,
                centre: object.centre,
                half_extents: object.half_extents,
                yaw: object.yaw(),
                colour: object.colour,
            })
            .collect()
    }

    /// The scripted controller: the end-effector straight towards `target`'s centre at full
    /// speed, slowing down to land on it.
    fn scripted_action(&self, target: &Target) -> Action {
        let delta = (target.centre - self.position) / MAX_DISPLACEMENT;
        let scale = delta.abs().max_element().max(1.0);
        Action::Continuous((delta / scale).to_array())
    }

    fn map_headings(&self) -> usize {
        1
    }

    fn map_arrow(&self, _heading: f32, action: &Action) -> Vec2 {
        match action {
            Action::Continuous(d) => {
                let v = Vec2::new(d[0], d[1]);
                if v.length() > 1.0 { v.normalize() } else { v }
            }
            Action::Discrete(_) => Vec2::ZERO,
        }
    }

    fn floor_pose(&self) -> (Vec2, f32) {
        (self.position.truncate(), 0.0)
    }

    fn place_on_floor(&mut self, at: Vec2, _heading: f32) -> bool {
        let inside = |v: f32, lo: f32, hi: f32| (lo..=hi).contains(&v);
        if !inside(at.x, WORKSPACE_MIN.x, WORKSPACE_MAX.x)
            || !inside(at.y, WORKSPACE_MIN.y, WORKSPACE_MAX.y)
        {
            return false;
        }
        self.place(at.extend(self.position.z))
    }

    /// The arm state, in metres unless noted: the end-effector and each object's anchor.
    /// Nothing in it depends on a mapping specification or on the task.
    ///
    /// | index | value |
    /// |---|---|
    /// | 0..3 | end-effector position mapped from the workspace box to `[-1, 1]³` |
    /// | 3..12 | meter: centre − end-effector (3), inspection axis (3), θ = 0 reference direction (3) |
    /// | 12..21 | valve, likewise |
    /// | 21..30 | pipe, likewise |
    fn write_state(&self, out: &mut [f32]) {
        let p = self.position;
        let span = WORKSPACE_MAX - WORKSPACE_MIN;
        let normalised = (p - WORKSPACE_MIN) / span * 2.0 - Vec3::ONE;
        out[0..3].copy_from_slice(&normalised.to_array());
        for (i, object) in OBJECTS.iter().enumerate() {
            let base = 3 + 9 * i;
            let anchor = object.anchor();
            out[base..base + 3].copy_from_slice(&(object.centre - p).to_array());
            out[base + 3..base + 6].copy_from_slice(&anchor.axis.to_array());
            out[base + 6..base + 9].copy_from_slice(&anchor.reference.to_array());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn object_axes_are_unit_and_anchors_orthonormal() {
        for object in &OBJECTS {
            assert!((object.axis.length() - 1.0).abs() < 1e-6);
            let anchor = object.anchor();
            assert!((anchor.reference.length() - 1.0).abs() < 1e-6);
            assert!(anchor.reference.dot(anchor.axis).abs() < 1e-6);
        }
    }

    #[test]
    fn every_cone_in_the_paper_ranges_lies_inside_the_workspace() {
        // The sphere centres for the extreme specs must be reachable.
        for object in &OBJECTS {
            let anchor = object.anchor();
            for d in [0.2, 0.6] {
                for r_c in [0.0, 0.3] {
                    for theta_deg in [-180.0, -90.0, 0.0, 90.0, 180.0] {
                        let spec = ConeSpec {
                            d,
                            r_c,
                            theta_deg,
                            r_d: 0.15,
                        };
                        let c = spec.centre(&anchor);
                        let inside = c.cmpge(WORKSPACE_MIN).all() && c.cmple(WORKSPACE_MAX).all();
                        assert!(inside, "{c} for {spec:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn actions_move_the_end_effector_within_the_workspace() {
        let mut world = ArmWorld::new();
        world.reset(&mut ChaCha8Rng::seed_from_u64(3));
        let start = world.position();
        assert!((start - START).abs().max_element() <= START_HALF_SPREAD);
        world.apply(&Action::Continuous([1.0, 0.0, -0.5]));
        let moved = world.position() - start;
        assert!((moved - Vec3::new(0.02, 0.0, -0.01)).length() < 1e-6);
        for _ in 0..200 {
            world.apply(&Action::Continuous([1.0, 1.0, 1.0]));
        }
        assert_eq!(world.position(), WORKSPACE_MAX);
    }

    #[test]
    fn the_camera_looks_at_the_focus() {
        let world = ArmWorld::new();
        let focus = OBJECTS[0].centre;
        let camera = world.camera(Some(focus));
        let direction = (focus - START).normalize();
        let yaw = libm::atan2f(direction.y, direction.x);
        assert!((camera.yaw - yaw).abs() < 1e-5);
        assert!(camera.pitch > 0.0, "the meter is above the start");
        let ahead = world.camera(None);
        assert!((ahead.yaw - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
    }
}
