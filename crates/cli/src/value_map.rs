//! `siams value-map`: what a policy makes of each place for a task and specs — the critic's
//! value over a grid of the floor, the best of the world's headings at each cell with the
//! policy's most likely action there as an arrow (`siams_train::ValueMap`, the page's value overlay) — drawn as a PNG or
//! SVG, and written whole as JSON with `--json`.

use std::io::Write;
use std::path::Path;

use anyhow::{Result, anyhow};
use serde_json::json;
use siams_env::{Env, TaskEnv, target_of};
use siams_report::{FieldDisc, FieldLandmark, Figure, ValueField};
use siams_train::{Agent, ValueGrid, ValueMap, block_on};

use crate::env::task_env;
use crate::files::{check_output_file, write_json_atomic};
use crate::output::{bad_input, write_json_line};
use crate::specs::SpecArgs;

/// What `siams value-map` draws.
#[derive(Clone, Debug)]
pub struct ValueMapRequest<'a> {
    /// The checkpoint or policy file.
    pub checkpoint: &'a Path,
    /// The task formula.
    pub formula: &'a str,
    /// The specs fixed by --spec and --specs (the others keep the world's defaults).
    pub specs: &'a SpecArgs,
    /// The reset seed (the arm's end-effector height; the room has no other state).
    pub seed: u64,
    /// Cells along each side.
    pub cells: usize,
    /// The figure (`.png` or `.svg`).
    pub out: &'a Path,
    /// Where the whole map goes as JSON, if anywhere.
    pub json: Option<&'a Path>,
}

/// Computes the value map, writes the figure (and the JSON), and prints one line: `{"scenario",
/// "formula", "columns", "rows", "headings", "lowest", "highest", "best": {"x", "y",
/// "heading_deg"}, "out", "json"}`.
pub fn value_map(request: &ValueMapRequest<'_>, out: &mut dyn Write) -> Result<()> {
    let grid = ValueGrid::square(request.cells);
    grid.check()
        .map_err(|e| bad_input(format!("--cells: {e}")))?;
    let svg = match request.out.extension().and_then(|e| e.to_str()) {
        Some("png") => false,
        Some("svg") => true,
        _ => {
            return Err(bad_input(format!(
                "--out {}: the figure is a .png or .svg file",
                request.out.display()
            )));
        }
    };
    let inputs = [request.checkpoint];
    check_output_file(request.out, &inputs)?;
    if let Some(json) = request.json {
        check_output_file(json, &inputs)?;
    }
    let bytes = std::fs::read(request.checkpoint)
        .map_err(|e| bad_input(format!("{}: {e}", request.checkpoint.display())))?;
    let mut agent = Agent::from_bytes(&bytes, request.seed)
        .map_err(|e| bad_input(format!("{}: {e}", request.checkpoint.display())))?;
    let config = agent.config().clone();
    let mut env = task_env(
        config.scenario,
        config.obs,
        Some(request.formula),
        request.specs,
    )?;
    env.reset(request.seed);
    let map = block_on(agent.value_map(&mut env, grid))?;
    let field = figure(&map, &env, &config.scenario.to_string());
    if svg {
        field.write_svg(request.out, field.default_size())
    } else {
        field.write_png(request.out, field.default_size())
    }
    .map_err(|e| anyhow!("drawing {}: {e}", request.out.display()))?;
    if let Some(json) = request.json {
        write_json_atomic(json, &map)?;
    }
    let best = map
        .cells
        .iter()
        .filter(|c| c.value.is_some())
        .max_by(|a, b| {
            a.value
                .partial_cmp(&b.value)
                .unwrap_or(std::cmp::Ordering::Equal)
        });
    write_json_line(
        out,
        &json!({
            "scenario": config.scenario,
            "formula": map.formula,
            "columns": map.grid.columns,
            "rows": map.grid.rows,
            "headings": map.headings,
            "lowest": map.lowest,
            "highest": map.highest,
            "best": best.map(|c| json!({"x": c.x, "y": c.y, "heading_deg": c.heading_deg})),
            "out": request.out.display().to_string(),
            "json": request.json.map(|p| p.display().to_string()),
        }),
    )
}

/// The figure of `map`: its cells, the world's landmarks and every detectable area (the next
/// symbol's outlined thick).
fn figure(map: &ValueMap, env: &TaskEnv, scenario: &str) -> ValueField {
    let next = env.next_symbol().map(|i| env.propositions()[i]);
    let discs = env
        .bindings()
        .iter()
        .filter_map(|b| {
            let target = target_of(&b.anchor, &b.spec)?;
            Some(FieldDisc {
                label: env.store().prop_name(b.prop).to_owned(),
                centre: [target.centre.x as f64, target.centre.y as f64],
                radius: target.radius as f64,
                highlighted: Some(b.prop) == next,
            })
        })
        .collect();
    let landmarks = env
        .world()
        .landmarks()
        .into_iter()
        .map(|l| FieldLandmark {
            label: l.name.to_owned(),
            centre: [l.centre.x as f64, l.centre.y as f64],
            half_extents: [l.half_extents.x as f64, l.half_extents.y as f64],
            yaw_deg: (l.yaw as f64).to_degrees(),
            colour: l.colour,
        })
        .collect();
    ValueField {
        title: if map.headings > 1 {
            format!(
                "{scenario}: value of {} (best of {} headings)",
                map.formula, map.headings
            )
        } else {
            format!("{scenario}: value of {}", map.formula)
        },
        min: map.min.map(f64::from),
        max: map.max.map(f64::from),
        columns: map.grid.columns,
        rows: map.grid.rows,
        values: map.cells.iter().map(|c| c.value.map(f64::from)).collect(),
        arrows: map
            .cells
            .iter()
            .map(|c| c.arrow.map(|a| a.map(f64::from)))
            .collect(),
        landmarks,
        discs,
    }
}
