//! Views of a taskable environment for people: the agent's camera and a top-down map with every
//! detectable area drawn (`siams env render`, the page's map).

use glam::{Vec2, Vec3};
use siams_render::{Quad, Rasterizer, Rgb, Scene, Surface};

use crate::EnvError;
use crate::task::{TaskEnv, target_of};

/// Which picture [`render_view`] draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum View {
    /// The agent's own camera.
    Agent,
    /// The world from above, with the agent and the detectable areas.
    Top,
}

impl std::str::FromStr for View {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "agent" => Ok(View::Agent),
            "top" => Ok(View::Top),
            other => Err(format!("unknown view `{other}` (expected agent or top)")),
        }
    }
}

/// How many segments approximate a detectable area's disc in the top view.
const DISC_SEGMENTS: usize = 32;
/// The colours detectable areas are drawn in, by proposition index (cycled): the palette of
/// every view (the top view here, the page's map and 3D view).
pub const AREA_COLOURS: [Rgb; 6] = [
    [120, 200, 120],
    [230, 150, 80],
    [150, 150, 235],
    [220, 120, 200],
    [110, 200, 210],
    [210, 200, 100],
];

/// Renders `view` of `env` at `width × height` into a new RGB8 buffer. The agent view is
/// rendered at the given size with the agent's camera (80×60 is the observation).
pub fn render_view(
    env: &TaskEnv,
    view: View,
    width: u32,
    height: u32,
) -> Result<Vec<u8>, EnvError> {
    let mut out = vec![0; width as usize * height as usize * 3];
    let mut rasterizer = Rasterizer::new(width, height);
    let world = env.world();
    let result = match view {
        View::Agent => {
            let camera = world.camera(env.target().map(|t| t.focus));
            rasterizer.render(world.scene(), &camera, &mut out)
        }
        View::Top => {
            let mut scene = world.scene().clone();
            add_areas(env, &mut scene);
            world.add_agent_marker(&mut scene);
            rasterizer.render_top(&scene, &world.top_view(), &mut out)
        }
    };
    result.map_err(|e| EnvError::Mismatch(e.to_string()))?;
    Ok(out)
}

/// Adds every binding's detectable region as a flat disc (at floor level for planar specs, at
/// the sphere's height for cones).
fn add_areas(env: &TaskEnv, scene: &mut Scene) {
    for (i, binding) in env.bindings().iter().enumerate() {
        let Some(target) = target_of(&binding.anchor, &binding.spec) else {
            continue;
        };
        let lift = if target.centre.z == 0.0 { 0.005 } else { 0.0 };
        let colour = AREA_COLOURS[i % AREA_COLOURS.len()];
        add_disc(scene, target.centre + Vec3::Z * lift, target.radius, colour);
    }
}

/// A horizontal disc as a fan of degenerate quads (triangles).
fn add_disc(scene: &mut Scene, centre: Vec3, radius: f32, colour: Rgb) {
    let point = |k: usize| {
        let angle = std::f32::consts::TAU * k as f32 / DISC_SEGMENTS as f32;
        centre + (Vec2::new(libm::cosf(angle), libm::sinf(angle)) * radius).extend(0.0)
    };
    for k in 0..DISC_SEGMENTS {
        scene.add_quad(Quad {
            corners: [centre, point(k), point(k + 1), centre],
            surface: Surface::Flat(colour),
        });
    }
}
