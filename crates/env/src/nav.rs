//! The navigation room (paper §VI-B), built as Miniworld would build it.
//!
//! ```text
//!  y=10 ┌──────────────────────────────┐
//!       │        ■ red        ■ blue   │   boxes at (3, 8.5) and (7, 8.5), 0.8 m cubes
//!       │                              │
//!  y=5  LE ▸                       ◂ RI   letters on the walls, facing into the room
//!       │                              │
//!       │              ▲ agent         │   starts near (5, 1.2), random heading
//!  y=0  └──────────────────────────────┘
//!      x=0                           x=10
//! ```
//!
//! Actions (Miniworld's numbering): `0` turn left 30°, `1` turn right 30°, `2` move forward
//! 0.5 m. A forward move that would make the agent's disc (radius 0.4) overlap a wall or a box
//! does not happen, as in Miniworld. Episodes last [`MAX_STEPS`] steps.
//!
//! Choices where the paper is silent, each a named constant: the box and letter positions, the
//! start region ([`START_CENTRE`] ± [`START_HALF_SPREAD`]), and the reach distance (the spec
//! crate's `REACH_DISTANCE`, Miniworld's `near()`).

use std::f32::consts::PI;

use glam::{Vec2, Vec3};
use parry2d::math::Pose;
use parry2d::query::PointQuery;
use parry2d::shape::Cuboid;
use rand_chacha::ChaCha8Rng;
use siams_render::{Camera, Quad, Rgb, Scene, Surface, Texture, TopView};
use siams_spec::{
    Anchor, AreaSpec, PlanarAnchor, Pose as AgentPose, ReachSpec, SpecKind, SymbolSpec, uniform,
};

use crate::world::{Landmark, Target, World, wrap_angle};
use crate::{Action, Space};

/// The room's side length (m).
pub const ROOM_SIZE: f32 = 10.0;
/// The walls' height (m), for rendering.
pub const WALL_HEIGHT: f32 = 2.5;
/// The agent's collision radius (m), Miniworld's.
pub const AGENT_RADIUS: f32 = 0.4;
/// The camera's height above the floor (m), Miniworld's.
pub const CAMERA_HEIGHT: f32 = 1.5;
/// The camera's vertical field of view (degrees), Miniworld's.
pub const FOV_Y_DEG: f32 = 60.0;
/// How far one forward move goes (m), the paper's.
pub const FORWARD_STEP: f32 = 0.5;
/// How far one turn rotates (degrees), the paper's.
pub const TURN_STEP_DEG: f32 = 30.0;
/// The episode's time limit (steps), the paper's.
pub const MAX_STEPS: u32 = 150;
/// Half the side of each box (m).
pub const BOX_HALF_SIZE: f32 = 0.4;
/// The red box's centre on the floor.
pub const RED_BOX: Vec2 = Vec2::new(3.0, 8.5);
/// The blue box's centre on the floor.
pub const BLUE_BOX: Vec2 = Vec2::new(7.0, 8.5);
/// Where "LE" hangs: the middle of the left wall.
pub const LETTER_LEFT: Vec2 = Vec2::new(0.0, 5.0);
/// Where "RI" hangs: the middle of the right wall.
pub const LETTER_RIGHT: Vec2 = Vec2::new(ROOM_SIZE, 5.0);
/// The middle of the start region.
pub const START_CENTRE: Vec2 = Vec2::new(5.0, 1.2);
/// Half the start region's size along x and y (the start position is uniform in it).
pub const START_HALF_SPREAD: Vec2 = Vec2::new(0.5, 0.3);
/// The letters' quad size (width, height) in metres, and the height of their lower edge.
pub const LETTER_SIZE: Vec2 = Vec2::new(1.6, 0.8);
/// The height of the letters' lower edge (m).
pub const LETTER_BOTTOM: f32 = 1.1;
/// How far each sign stands out from its wall into the room (m), so the wall never shows
/// through it.
pub const LETTER_INSET: f32 = 0.01;

/// The navigation symbols (paper §VI-B), in the world's fixed order.
pub const SYMBOLS: [&str; 4] = [
    "reach_bluebox",
    "reach_redbox",
    "check_letter_left",
    "check_letter_right",
];

/// The length of the navigation `state` observation.
pub const STATE_LEN: usize = 24;

const RED: Rgb = [200, 40, 40];
const BLUE: Rgb = [40, 70, 200];
/// The walls' colour (the page's map draws them in it too).
pub const WALL: Rgb = [176, 168, 150];
/// The floor's colour.
pub const FLOOR: Rgb = [92, 92, 96];
/// The sky's colour (the map's background).
pub const SKY: Rgb = [150, 190, 225];
/// The letters' ink (the glyphs' colour on the signs).
pub const LETTER_INK: Rgb = [20, 20, 20];
/// The signs' background colour, around the glyphs.
pub const LETTER_PAPER: Rgb = [245, 245, 240];
/// The agent's marker colour.
pub const AGENT: Rgb = [240, 200, 40];

/// The navigation room: the agent's position and heading, and the static scene.
#[derive(Clone, Debug)]
pub struct NavWorld {
    position: Vec2,
    heading: f32,
    scene: Scene,
    obstacles: [(Pose, Cuboid); 2],
}

impl Default for NavWorld {
    fn default() -> Self {
        Self::new()
    }
}

impl NavWorld {
    /// The room, with the agent at the middle of the start region facing +y (call
    /// [`World::reset`] to draw a start pose).
    pub fn new() -> Self {
        let cuboid = Cuboid::new(Vec2::splat(BOX_HALF_SIZE));
        NavWorld {
            position: START_CENTRE,
            heading: PI / 2.0,
            scene: build_scene(),
            obstacles: [
                (Pose::from_translation(RED_BOX), cuboid),
                (Pose::from_translation(BLUE_BOX), cuboid),
            ],
        }
    }

    /// The agent's position on the floor.
    pub fn position(&self) -> Vec2 {
        self.position
    }

    /// The agent's heading (radians, counter-clockwise from +x, in `[-π, π)`).
    pub fn heading(&self) -> f32 {
        self.heading
    }

    /// Puts the agent at `position` facing `heading`, if its disc fits there; returns whether it
    /// moved (scripted tests and the page's "place agent" use this).
    pub fn place(&mut self, position: Vec2, heading: f32) -> bool {
        if !position.is_finite() || !heading.is_finite() || self.blocked(position) {
            return false;
        }
        self.position = position;
        self.heading = wrap_angle(heading);
        true
    }

    /// Whether the agent's disc at `position` would overlap a wall or a box.
    pub fn blocked(&self, position: Vec2) -> bool {
        let inside = AGENT_RADIUS..=ROOM_SIZE - AGENT_RADIUS;
        if !inside.contains(&position.x) || !inside.contains(&position.y) {
            return true;
        }
        self.obstacles
            .iter()
            .any(|(pose, cuboid)| cuboid.distance_to_point(pose, position, true) < AGENT_RADIUS)
    }

    fn direction(&self) -> Vec2 {
        Vec2::new(libm::cosf(self.heading), libm::sinf(self.heading))
    }
}

fn letter_anchor(position: Vec2) -> PlanarAnchor {
    let normal = if position.x < ROOM_SIZE / 2.0 {
        Vec2::X
    } else {
        Vec2::NEG_X
    };
    PlanarAnchor { position, normal }
}

fn box_anchor(position: Vec2) -> PlanarAnchor {
    PlanarAnchor {
        position,
        normal: Vec2::NEG_Y,
    }
}

/// The room's static scene: floor, four walls, two boxes, two lettered signs.
fn build_scene() -> Scene {
    let mut scene = Scene::new(SKY);
    let (s, h) = (ROOM_SIZE, WALL_HEIGHT);
    let quad = |corners: [[f32; 3]; 4], surface| Quad {
        corners: corners.map(Vec3::from),
        surface,
    };
    // Corners counter-clockwise as seen from inside the room.
    scene.add_quad(quad(
        [[0.0, 0.0, 0.0], [s, 0.0, 0.0], [s, s, 0.0], [0.0, s, 0.0]],
        Surface::Flat(FLOOR),
    ));
    for corners in [
        [[0.0, 0.0, 0.0], [0.0, s, 0.0], [0.0, s, h], [0.0, 0.0, h]],
        [[s, s, 0.0], [s, 0.0, 0.0], [s, 0.0, h], [s, s, h]],
        [[s, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, h], [s, 0.0, h]],
        [[0.0, s, 0.0], [s, s, 0.0], [s, s, h], [0.0, s, h]],
    ] {
        scene.add_quad(quad(corners, Surface::Flat(WALL)));
    }
    for (centre, colour) in [(RED_BOX, RED), (BLUE_BOX, BLUE)] {
        scene.add_box(
            centre.extend(BOX_HALF_SIZE),
            Vec3::splat(BOX_HALF_SIZE),
            0.0,
            colour,
        );
    }
    let (half_width, top) = (LETTER_SIZE.x / 2.0, LETTER_BOTTOM + LETTER_SIZE.y);
    for (text, anchor) in [
        ("LE", letter_anchor(LETTER_LEFT)),
        ("RI", letter_anchor(LETTER_RIGHT)),
    ] {
        // A viewer in the room facing the sign looks along −normal; their right-hand side is
        // that direction turned clockwise, (−n.y, n.x). `Quad::vertical` from the viewer's left
        // end to their right end faces them and reads from left to right.
        let right = Vec2::new(-anchor.normal.y, anchor.normal.x);
        let base = anchor.position + anchor.normal * LETTER_INSET;
        let (left_end, right_end) = (base - right * half_width, base + right * half_width);
        let surface = match Texture::text(text, LETTER_INK, LETTER_PAPER, 4) {
            Ok(texture) => Surface::Textured(scene.add_texture(texture)),
            Err(_) => Surface::Flat(LETTER_PAPER),
        };
        scene.add_quad(Quad::vertical(
            left_end,
            right_end,
            LETTER_BOTTOM,
            top,
            surface,
        ));
    }
    scene
}

/// Writes `(distance / ROOM_SIZE, cos, sin)` of the bearing from the agent to `anchor`, then
/// `(cos, sin)` of the direction its normal faces, both relative to the agent's heading.
fn egocentric(position: Vec2, heading: f32, anchor: &PlanarAnchor, out: &mut [f32]) {
    let delta = anchor.position - position;
    let bearing = libm::atan2f(delta.y, delta.x) - heading;
    let facing = libm::atan2f(anchor.normal.y, anchor.normal.x) - heading;
    out[0] = delta.length() / ROOM_SIZE;
    out[1] = libm::cosf(bearing);
    out[2] = libm::sinf(bearing);
    out[3] = libm::cosf(facing);
    out[4] = libm::sinf(facing);
}

/// The four anchors in symbol order: blue box, red box, "LE", "RI".
fn anchors() -> [PlanarAnchor; 4] {
    [
        box_anchor(BLUE_BOX),
        box_anchor(RED_BOX),
        letter_anchor(LETTER_LEFT),
        letter_anchor(LETTER_RIGHT),
    ]
}

impl World for NavWorld {
    fn name(&self) -> &'static str {
        "nav"
    }

    fn symbols(&self) -> &'static [&'static str] {
        &SYMBOLS
    }

    fn anchor(&self, index: usize) -> Anchor {
        Anchor::Planar(anchors()[index.min(3)])
    }

    fn spec_kind(&self, index: usize) -> SpecKind {
        if index < 2 {
            SpecKind::Reach
        } else {
            SpecKind::Area
        }
    }

    /// Reach symbols: Miniworld's `near()` distance. Letters: the middle of the paper's
    /// ranges, straight out from the letter (d = 2.5, θ = 0°, r_d = 1).
    fn default_spec(&self, index: usize) -> SymbolSpec {
        match self.spec_kind(index) {
            SpecKind::Reach => SymbolSpec::Reach(ReachSpec {
                distance: siams_spec::REACH_DISTANCE,
            }),
            _ => SymbolSpec::Area(AreaSpec {
                d: 2.5,
                theta_deg: 0.0,
                r_d: 1.0,
            }),
        }
    }

    fn action_space(&self) -> Space {
        Space::Discrete { n: 3 }
    }

    fn max_steps(&self) -> u32 {
        MAX_STEPS
    }

    fn reset(&mut self, rng: &mut ChaCha8Rng) {
        let low = START_CENTRE - START_HALF_SPREAD;
        let high = START_CENTRE + START_HALF_SPREAD;
        self.position = Vec2::new(uniform(rng, low.x, high.x), uniform(rng, low.y, high.y));
        self.heading = uniform(rng, -PI, PI);
    }

    fn apply(&mut self, action: &Action) {
        let turn = TURN_STEP_DEG.to_radians();
        match action {
            Action::Discrete(0) => self.heading = wrap_angle(self.heading + turn),
            Action::Discrete(1) => self.heading = wrap_angle(self.heading - turn),
            Action::Discrete(2) => {
                let next = self.position + self.direction() * FORWARD_STEP;
                if !self.blocked(next) {
                    self.position = next;
                }
            }
            _ => {}
        }
    }

    fn pose(&self) -> AgentPose {
        AgentPose::Planar {
            position: self.position,
            heading: self.heading,
        }
    }

    fn camera(&self, _focus: Option<Vec3>) -> Camera {
        Camera {
            position: self.position.extend(CAMERA_HEIGHT),
            yaw: self.heading,
            pitch: 0.0,
            fov_y_deg: FOV_Y_DEG,
        }
    }

    fn scene(&self) -> &Scene {
        &self.scene
    }

    fn top_view(&self) -> TopView {
        TopView {
            min: Vec2::ZERO,
            max: Vec2::splat(ROOM_SIZE),
        }
    }

    fn add_agent_marker(&self, scene: &mut Scene) {
        let height = WALL_HEIGHT + 0.1;
        scene.add_box(
            self.position.extend(height),
            Vec3::new(AGENT_RADIUS, AGENT_RADIUS, 0.05),
            self.heading,
            AGENT,
        );
        let nose = self.position + self.direction() * AGENT_RADIUS;
        scene.add_box(
            nose.extend(height + 0.1),
            Vec3::new(0.25, 0.08, 0.05),
            self.heading,
            [20, 20, 20],
        );
    }

    fn state_len(&self) -> usize {
        STATE_LEN
    }

    fn landmarks(&self) -> Vec<Landmark> {
        let boxes = [("red box", RED_BOX, RED), ("blue box", BLUE_BOX, BLUE)].map(
            |(name, centre, colour)| Landmark {
                name,
                centre: centre.extend(BOX_HALF_SIZE),
                half_extents: Vec3::splat(BOX_HALF_SIZE),
                yaw: 0.0,
                colour,
            },
        );
        let letters = [("LE", LETTER_LEFT), ("RI", LETTER_RIGHT)].map(|(name, at)| Landmark {
            name,
            centre: at.extend(LETTER_BOTTOM + LETTER_SIZE.y / 2.0),
            half_extents: Vec3::new(0.05, LETTER_SIZE.x / 2.0, LETTER_SIZE.y / 2.0),
            yaw: 0.0,
            colour: [245, 245, 240],
        });
        boxes.into_iter().chain(letters).collect()
    }

    fn scripted_action(&self, target: &Target) -> Action {
        scripted_step(self.position, self.heading, target, |p| self.blocked(p))
    }

    fn map_headings(&self) -> usize {
        (360.0 / TURN_STEP_DEG) as usize
    }

    fn map_arrow(&self, heading: f32, action: &Action) -> Vec2 {
        let turn = TURN_STEP_DEG.to_radians();
        let (after, length) = match action {
            Action::Discrete(0) => (heading + turn, 0.5),
            Action::Discrete(1) => (heading - turn, 0.5),
            _ => (heading, 1.0),
        };
        Vec2::new(libm::cosf(after), libm::sinf(after)) * length
    }

    fn floor_pose(&self) -> (Vec2, f32) {
        (self.position, self.heading)
    }

    fn place_on_floor(&mut self, at: Vec2, heading: f32) -> bool {
        self.place(at, heading)
    }

    /// The navigation state: the agent's absolute pose and every landmark in every direction
    /// (not only those in the camera's 75° view), egocentric and scaled to about `[-1, 1]`. Nothing in it depends on a mapping specification or on the task.
    ///
    /// | index | value |
    /// |---|---|
    /// | 0, 1 | position x, y mapped from `[0, 10]` to `[-1, 1]` |
    /// | 2, 3 | cos, sin of the heading |
    /// | 4..9 | blue box: distance / 10, cos and sin of its bearing, cos and sin of the direction its anchor's normal faces, both relative to the heading |
    /// | 9..14 | red box, likewise |
    /// | 14..19 | "LE", likewise (its normal points into the room) |
    /// | 19..24 | "RI", likewise |
    fn write_state(&self, out: &mut [f32]) {
        let (p, h) = (self.position, self.heading);
        let scale = ROOM_SIZE / 2.0;
        out[0] = p.x / scale - 1.0;
        out[1] = p.y / scale - 1.0;
        out[2] = libm::cosf(h);
        out[3] = libm::sinf(h);
        for (i, anchor) in anchors().iter().enumerate() {
            egocentric(p, h, anchor, &mut out[4 + 5 * i..9 + 5 * i]);
        }
    }
}

/// How far inside the target's radius the scripted controller aims, as a fraction of it.
const SCRIPT_INNER: f32 = 0.6;

/// The scripted controller's action ([`World::scripted_action`]: the page's autopilot and the
/// tests that check every symbol is reachable), from the agent at `position` facing `heading`
/// towards `target`. Outside the inner part of the area it considers its three headings after
/// this step (unchanged, 30° left, 30° right) and takes the one closest to the area's centre
/// whose next forward step is not `blocked` (moving forward when that is the current heading):
/// this walks straight where it can and slides around boxes where it cannot. Inside, it turns
/// to the required heading. It reads the pose and the obstacles, never the formula.
fn scripted_step(
    position: Vec2,
    heading: f32,
    target: &Target,
    blocked: impl Fn(Vec2) -> bool,
) -> Action {
    let turn = TURN_STEP_DEG.to_radians();
    let delta = target.centre.truncate() - position;
    if delta.length() <= target.radius * SCRIPT_INNER {
        let Some(required) = target.heading else {
            return Action::Discrete(0);
        };
        let error = wrap_angle(required - heading);
        return Action::Discrete(if error >= 0.0 { 0 } else { 1 });
    }
    let goal = libm::atan2f(delta.y, delta.x);
    let options = [(2, heading), (0, heading + turn), (1, heading - turn)];
    let best = options
        .iter()
        .filter(|(_, h)| {
            let ahead = Vec2::new(libm::cosf(*h), libm::sinf(*h));
            !blocked(position + ahead * FORWARD_STEP)
        })
        .min_by(|a, b| {
            let error = |h: f32| wrap_angle(goal - h).abs();
            error(a.1).total_cmp(&error(b.1))
        });
    Action::Discrete(best.map_or(0, |(action, _)| *action))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn resets_stay_in_the_start_region_and_depend_on_the_seed() {
        let mut world = NavWorld::new();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut headings = Vec::new();
        for _ in 0..100 {
            world.reset(&mut rng);
            let offset = (world.position() - START_CENTRE).abs();
            assert!(offset.cmple(START_HALF_SPREAD).all(), "{offset}");
            assert!((-PI..PI).contains(&world.heading()));
            headings.push(world.heading());
        }
        assert!(headings.iter().any(|h| *h < -2.0) && headings.iter().any(|h| *h > 2.0));
    }

    #[test]
    fn turns_rotate_by_thirty_degrees_and_forward_moves_half_a_metre() {
        let mut world = NavWorld::new();
        assert!(world.place(Vec2::new(5.0, 5.0), 0.0));
        world.apply(&Action::Discrete(0));
        assert!((world.heading() - 30f32.to_radians()).abs() < 1e-6);
        world.apply(&Action::Discrete(1));
        world.apply(&Action::Discrete(1));
        assert!((world.heading() + 30f32.to_radians()).abs() < 1e-6);
        world.apply(&Action::Discrete(0));
        world.apply(&Action::Discrete(2));
        assert!((world.position() - Vec2::new(5.5, 5.0)).length() < 1e-6);
    }

    #[test]
    fn walls_and_boxes_block_forward_moves() {
        let mut world = NavWorld::new();
        assert!(world.place(Vec2::new(9.5, 5.0), 0.0));
        world.apply(&Action::Discrete(2));
        assert_eq!(
            world.position(),
            Vec2::new(9.5, 5.0),
            "the right wall blocks"
        );
        // Facing the red box from below: 0.4 (box) + 0.4 (agent) must stay free.
        assert!(world.place(Vec2::new(3.0, 7.0), PI / 2.0));
        world.apply(&Action::Discrete(2));
        assert_eq!(world.position(), Vec2::new(3.0, 7.5));
        world.apply(&Action::Discrete(2));
        assert_eq!(world.position(), Vec2::new(3.0, 7.5), "the red box blocks");
        assert!(!world.place(RED_BOX, 0.0), "nobody stands inside a box");
        assert!(!world.place(Vec2::new(f32::NAN, 1.0), 0.0));
    }

    #[test]
    fn the_state_describes_the_room_egocentrically() {
        let mut world = NavWorld::new();
        assert!(world.place(Vec2::new(5.0, 5.0), PI / 2.0));
        let mut out = [9.0; STATE_LEN];
        world.write_state(&mut out);
        assert_eq!(&out[0..2], &[0.0, 0.0]);
        let le = &out[14..19];
        // "LE" at (0, 5) is to the left of an agent facing +y: bearing +90°, 5 m away.
        assert!((le[0] - 0.5).abs() < 1e-6);
        assert!(le[1].abs() < 1e-6 && (le[2] - 1.0).abs() < 1e-6);
        // Its normal faces +x, 90° to the right of the heading.
        assert!(le[3].abs() < 1e-6 && (le[4] + 1.0).abs() < 1e-6);
        // Turning the agent turns every bearing, not the distances.
        assert!(world.place(Vec2::new(5.0, 5.0), 0.0));
        let mut turned = [0.0; STATE_LEN];
        world.write_state(&mut turned);
        assert_eq!(turned[14], out[14]);
        assert!(
            (turned[15] + 1.0).abs() < 1e-6 && turned[16].abs() < 1e-5,
            "behind"
        );
    }
}
