//! `siams env …`: look at the environments from the command line.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use serde_json::json;
use siams_env::view::{View, render_view};
use siams_env::{Env, Obs, ObsMode, Scenario, TaskEnv};
use siams_spec::Pose;

use crate::files::{check_output_file, write_atomic};
use crate::output::{bad_input, write_json_line};
use crate::specs::{SpecArgs, read_specs};

/// The largest image side `siams env render` draws.
pub const MAX_SIDE: u32 = 4096;

/// What `siams env render` draws.
#[derive(Clone, Debug)]
pub struct RenderRequest<'a> {
    /// The scenario (its world, propositions and default specs).
    pub scenario: Scenario,
    /// The reset seed.
    pub seed: u64,
    /// Which view.
    pub view: View,
    /// The image size; the default is 80×60 for the agent view and 400×400 for the top view.
    pub size: Option<(u32, u32)>,
    /// A task formula (its next symbol decides where the arm camera looks).
    pub formula: Option<&'a str>,
    /// Specs to set before the reset (the top view draws them).
    pub specs: &'a SpecArgs,
    /// Where the PNG goes.
    pub out: &'a Path,
}

/// Resets the environment with the seed, renders the view to a PNG and prints one JSON line
/// describing it: `{"env", "scenario", "view", "seed", "width", "height", "checksum", "out",
/// "formula", "pose"}`.
pub fn render(request: &RenderRequest<'_>, out: &mut dyn Write) -> Result<()> {
    let (width, height) = request.size.unwrap_or(match request.view {
        View::Agent => (siams_render::OBS_WIDTH, siams_render::OBS_HEIGHT),
        View::Top => (400, 400),
    });
    if !(1..=MAX_SIDE).contains(&width) || !(1..=MAX_SIDE).contains(&height) {
        return Err(bad_input(format!(
            "the image size must be between 1 and {MAX_SIDE} on each side, got {width}×{height}"
        )));
    }
    check_output_file(request.out, &[])?;
    let mut env = task_env(
        request.scenario,
        ObsMode::Pixels,
        request.formula,
        request.specs,
    )?;
    siams_env::Env::reset(&mut env, request.seed);
    let pixels = render_view(&env, request.view, width, height)?;
    let png = siams_render::encode_png(width, height, &pixels)
        .with_context(|| format!("writing {}", request.out.display()))?;
    write_atomic(request.out, png)?;
    write_json_line(
        out,
        &json!({
            "env": request.scenario.world_name(),
            "scenario": request.scenario,
            "view": request.view,
            "seed": request.seed,
            "width": width,
            "height": height,
            "checksum": format!("{:016x}", siams_render::checksum(&pixels)),
            "out": request.out.display().to_string(),
            "formula": env.store().display(env.task()).to_string(),
            "pose": pose_json(&env),
        }),
    )
}

/// `scenario`'s task environment with `formula` (if given) and the specs `specs` fix, not yet
/// reset: what `env render` and `env obs` show. A bad formula or spec is an error naming it.
pub(crate) fn task_env(
    scenario: Scenario,
    obs: ObsMode,
    formula: Option<&str>,
    specs: &SpecArgs,
) -> Result<TaskEnv> {
    let mut env = TaskEnv::new(scenario, obs).map_err(|e| bad_input(e.to_string()))?;
    if let Some(formula) = formula {
        env.set_formula(formula)
            .map_err(|e| bad_input(e.to_string()))?;
    }
    for (prop, spec) in read_specs(specs, &env)? {
        env.set_spec(&prop, spec)
            .map_err(|e| bad_input(e.to_string()))?;
    }
    Ok(env)
}

/// The agent's pose as JSON: position (and heading in degrees in the room).
fn pose_json(env: &TaskEnv) -> serde_json::Value {
    match env.world().pose() {
        Pose::Planar { position, heading } => json!({
            "position": [position.x, position.y],
            "heading_deg": heading.to_degrees(),
        }),
        Pose::Spatial { position } => json!({ "position": position.to_array() }),
    }
}

/// What `siams env obs` shows.
#[derive(Clone, Debug)]
pub struct ObsRequest<'a> {
    /// The scenario.
    pub scenario: Scenario,
    /// The reset seed.
    pub seed: u64,
    /// The observation mode.
    pub obs: ObsMode,
    /// A task formula (default: a level-1 curriculum task drawn by the seed).
    pub formula: Option<&'a str>,
    /// Specs to set before the reset.
    pub specs: &'a SpecArgs,
}

/// Resets the environment with the seed (specs as given, the others at their defaults) and
/// prints one JSON line: `{"scenario", "seed", "obs", "formula", "pose", "state" | "checksum",
/// "next_symbol", "next_spec", "specs"}`.
pub fn observe(request: &ObsRequest<'_>, out: &mut dyn Write) -> Result<()> {
    let mut env = task_env(
        request.scenario,
        request.obs,
        request.formula,
        request.specs,
    )?;
    let observation = match env.reset(request.seed) {
        Obs::State(state) => json!({ "state": state }),
        Obs::Pixels(pixels) => {
            json!({ "checksum": format!("{:016x}", siams_render::checksum(pixels)) })
        }
    };
    let props = env.scenario().propositions();
    let specs: serde_json::Map<String, serde_json::Value> = props
        .iter()
        .filter_map(|p| Some((p.clone(), serde_json::to_value(env.spec(p).ok()?).ok()?)))
        .collect();
    let mut line = json!({
        "scenario": request.scenario,
        "seed": request.seed,
        "obs": request.obs,
        "formula": env.store().display(env.formula()).to_string(),
        "pose": pose_json(&env),
        "next_symbol": env.next_symbol().map(|i| props[i].clone()),
        "next_spec": env.next_spec_vector(),
        "specs": specs,
    });
    if let (Some(line), serde_json::Value::Object(obs)) = (line.as_object_mut(), observation) {
        line.extend(obs);
    }
    write_json_line(out, &line)
}
