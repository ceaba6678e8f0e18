//! `siams env …`: look at the environments from the command line.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use serde_json::json;
use siams_env::view::{View, render_view};
use siams_env::{ObsMode, TaskEnv, world_by_name};
use siams_ltl::sample::Scenario;
use siams_spec::Pose;

use crate::output::{bad_input, write_json_line};

/// The largest image side `siams env render` draws.
pub const MAX_SIDE: u32 = 4096;

/// What `siams env render` draws.
#[derive(Clone, Debug)]
pub struct RenderRequest<'a> {
    /// The world: `nav` or `arm`.
    pub env: &'a str,
    /// The scenario whose propositions and default specs apply (default: the world's first).
    pub scenario: Option<&'a str>,
    /// The reset seed.
    pub seed: u64,
    /// Which view.
    pub view: View,
    /// The image size; the default is 80×60 for the agent view and 400×400 for the top view.
    pub size: Option<(u32, u32)>,
    /// A task formula (its next symbol decides where the arm camera looks).
    pub formula: Option<&'a str>,
    /// Where the PNG goes.
    pub out: &'a Path,
}

/// Resets the environment with the seed, renders the view to a PNG and prints one JSON line
/// describing it: `{"env", "scenario", "view", "seed", "width", "height", "checksum", "out",
/// "formula", "pose"}`.
pub fn render(request: &RenderRequest<'_>, out: &mut dyn Write) -> Result<()> {
    let world = world_by_name(request.env).map_err(|e| bad_input(e.to_string()))?;
    let scenario = match request.scenario {
        Some(name) => Scenario::by_name(name).map_err(|e| bad_input(e.to_string()))?,
        None if request.env == "arm" => Scenario::arm(),
        None => Scenario::navigation_1(),
    };
    let (width, height) = request.size.unwrap_or(match request.view {
        View::Agent => (siams_render::OBS_WIDTH, siams_render::OBS_HEIGHT),
        View::Top => (400, 400),
    });
    if !(1..=MAX_SIDE).contains(&width) || !(1..=MAX_SIDE).contains(&height) {
        return Err(bad_input(format!(
            "the image size must be between 1 and {MAX_SIDE} on each side, got {width}×{height}"
        )));
    }
    let mut env =
        TaskEnv::new(world, scenario, ObsMode::Pixels).map_err(|e| bad_input(e.to_string()))?;
    if let Some(formula) = request.formula {
        env.set_formula(formula)
            .map_err(|e| bad_input(e.to_string()))?;
    }
    siams_env::Env::reset(&mut env, request.seed);
    let pixels = render_view(&env, request.view, width, height)?;
    siams_render::write_png(request.out, width, height, &pixels)
        .with_context(|| format!("writing {}", request.out.display()))?;
    let pose = match env.world().pose() {
        Pose::Planar { position, heading } => json!({
            "position": [position.x, position.y],
            "heading_deg": heading.to_degrees(),
        }),
        Pose::Spatial { position } => json!({ "position": position.to_array() }),
    };
    write_json_line(
        out,
        &json!({
            "env": request.env,
            "scenario": env.scenario().name,
            "view": request.view,
            "seed": request.seed,
            "width": width,
            "height": height,
            "checksum": format!("{:016x}", siams_render::checksum(&pixels)),
            "out": request.out.display().to_string(),
            "formula": env.store().display(env.task()).to_string(),
            "pose": pose,
        }),
    )
}
