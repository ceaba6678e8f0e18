//! `siams embed --checkpoint FILE --episodes N --out DIR`: the paper's Fig. 6 — the policy's
//! concatenated state and task embeddings at every step of its own rollouts, projected to 3-D
//! by PCA.
//!
//! The rollouts are `siams_train::EmbedRollouts` (tasks from every curriculum level, specs
//! from the run's training distribution, starts from their own stream, actions sampled with
//! `seed`), the same as the page's Fig. 6 card. Every step with a next symbol is one point.
//! The folder gets `embed.csv` (episode, step, next symbol, its spec's fields, the three
//! components), `embed.json` (what was run, the explained variance ratios, the components)
//! and the figures `fig6a` (points coloured by next symbol) and `fig6b` (only the steps whose
//! next symbol is a letter or cone spec, coloured by the spec: θ as hue from red to violet, d
//! as brightness), PNG and SVG.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow};
use serde_json::json;
use siams_report::{Figure, Pca, PointColour, Scatter3, ScatterPoint, hue_ramp};
use siams_spec::SymbolSpec;
use siams_train::{Agent, EmbedPoint, EmbedRollouts, block_on, spec_units};

use crate::files::{check_output_folder, write_atomic, write_json_atomic};
use crate::output::{bad_input, write_json_line};

/// The most episodes one call collects.
pub const MAX_EPISODES: usize = 100_000;

/// What `siams embed` runs.
#[derive(Clone, Debug)]
pub struct EmbedRequest {
    /// The checkpoint.
    pub checkpoint: PathBuf,
    /// Episodes to roll out.
    pub episodes: usize,
    /// The seed of the starts, specs and actions.
    pub seed: u64,
    /// Where the files go.
    pub out: PathBuf,
}

/// Rolls out, projects, writes the files; prints one JSON line with the counts and paths.
pub fn embed(request: &EmbedRequest, out: &mut dyn Write) -> Result<()> {
    if !(1..=MAX_EPISODES).contains(&request.episodes) {
        return Err(bad_input(format!(
            "--episodes must lie in 1..={MAX_EPISODES}, got {}",
            request.episodes
        )));
    }
    check_output_folder(&request.out)?;
    let bytes = std::fs::read(&request.checkpoint)
        .map_err(|e| bad_input(format!("{}: {e}", request.checkpoint.display())))?;
    let mut agent = Agent::from_bytes(&bytes, request.seed)
        .map_err(|e| bad_input(format!("{}: {e}", request.checkpoint.display())))?;
    let config = agent.config().clone();
    let mut rollouts = EmbedRollouts::new(&agent, request.seed)?;
    for _ in 0..request.episodes {
        block_on(rollouts.run_episode(&mut agent))?;
    }
    let points = rollouts.points();
    if points.len() < 4 {
        return Err(anyhow!(
            "only {} steps had a next symbol: too few to project",
            points.len()
        ));
    }
    let props = rollouts.propositions();
    let rows: Vec<Vec<f32>> = points.iter().map(|p| p.embedding.clone()).collect();
    let pca = Pca::fit(&rows, 3).map_err(|e| anyhow!("PCA: {e}"))?;
    let xyz = pca.transform3(&rows).map_err(|e| anyhow!("PCA: {e}"))?;
    std::fs::create_dir_all(&request.out)
        .with_context(|| format!("creating {}", request.out.display()))?;
    write_csv(&request.out.join("embed.csv"), points, props, &xyz)?;
    let labels: Vec<&str> = points.iter().map(|p| props[p.symbol].as_str()).collect();
    let by_symbol = Scatter3::categorical(
        format!("{}: embeddings by next symbol (PCA)", config.scenario),
        &xyz,
        &labels,
    )
    .map_err(|e| anyhow!("{e}"))?;
    let fig_a = by_symbol
        .write(request.out.join("fig6a"), None)
        .map_err(|e| anyhow!("drawing fig6a: {e}"))?;
    let mut spec_points = Vec::new();
    for (p, xyz) in points.iter().zip(&xyz) {
        // θ is the hue (red at its lowest to violet at its highest), d the brightness.
        let Some((theta, d)) = spec_units(&p.spec, rollouts.ranges()) else {
            continue;
        };
        let colour = hue_ramp(f64::from(theta), f64::from(d)).map_err(|e| anyhow!("{e}"))?;
        spec_points.push(ScatterPoint {
            xyz: *xyz,
            colour: PointColour::Rgb(colour),
        });
    }
    let fig_b = if spec_points.is_empty() {
        None
    } else {
        let by_spec = Scatter3 {
            title: format!(
                "{}: embeddings of adjustable symbols by spec (hue θ, brightness d)",
                config.scenario
            ),
            points: spec_points,
            legend: Vec::new(),
        };
        Some(
            by_spec
                .write(request.out.join("fig6b"), None)
                .map_err(|e| anyhow!("drawing fig6b: {e}"))?,
        )
    };
    let summary = json!({
        "checkpoint": request.checkpoint.display().to_string(),
        "scenario": config.scenario,
        "method": config.method,
        "episodes": request.episodes,
        "seed": request.seed,
        "points": points.len(),
        "embedding_dim": rows[0].len(),
        "explained_variance_ratio": pca.explained_variance_ratio(),
        "components": pca.components(),
    });
    write_json_atomic(&request.out.join("embed.json"), &summary)?;
    let paths = |files: &[PathBuf; 2]| files.each_ref().map(|f| f.display().to_string());
    write_json_line(
        out,
        &json!({
            "points": points.len(),
            "explained_variance_ratio": pca.explained_variance_ratio(),
            "fig6a": paths(&fig_a),
            "fig6b": fig_b.as_ref().map(paths),
            "csv": request.out.join("embed.csv").display().to_string(),
        }),
    )
}

fn write_csv(path: &Path, points: &[EmbedPoint], props: &[String], xyz: &[[f32; 3]]) -> Result<()> {
    let mut text = String::from("episode,step,next_symbol,kind,d,r_c,theta_deg,pc1,pc2,pc3\n");
    for (p, [x, y, z]) in points.iter().zip(xyz) {
        let (kind, d, r_c, theta) = match p.spec {
            SymbolSpec::Area(s) => ("area", s.d, f32::NAN, s.theta_deg),
            SymbolSpec::Cone(s) => ("cone", s.d, s.r_c, s.theta_deg),
            SymbolSpec::Reach(s) => ("reach", s.distance, f32::NAN, f32::NAN),
        };
        let field = |v: f32| {
            if v.is_nan() {
                String::new()
            } else {
                v.to_string()
            }
        };
        let _ = writeln!(
            text,
            "{},{},{},{kind},{},{},{},{x},{y},{z}",
            p.episode,
            p.step,
            props[p.symbol],
            field(d),
            field(r_c),
            field(theta)
        );
    }
    write_atomic(path, text)
}
