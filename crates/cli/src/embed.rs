//! `siams embed --checkpoint FILE --episodes N --out DIR`: the paper's Fig. 5 — the policy's
//! concatenated state and task embeddings at every step of its own rollouts, projected to 3-D
//! by PCA.
//!
//! Episodes draw tasks from every curriculum level and specs from the run's training
//! distribution (starts from `episode_seed(seed ^ EMBED_STREAM, episode, 0)`, actions sampled
//! with `seed`). Every step with a next symbol is one point. The folder gets `embed.csv`
//! (episode, step, next symbol, its spec's fields, the three components), `embed.json` (what
//! was run, the explained variance ratios, the components) and the figures `fig5a` (points
//! coloured by next symbol) and `fig5b` (only the steps whose next symbol is a letter or cone
//! spec, coloured by the spec: θ as hue from red to violet, d as brightness), PNG and SVG.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow};
use serde_json::json;
use siams_env::{Env, TaskEnv, TaskSource, episode_seed};
use siams_report::{Figure, Pca, PointColour, Scatter3, ScatterPoint, hue_brightness};
use siams_spec::SymbolSpec;
use siams_train::{Agent, block_on};

use crate::files::{write_atomic, write_json_atomic};
use crate::output::{bad_input, write_json_line};

/// XORed into the seed for the embedding rollouts' starts: never a training or test episode.
pub const EMBED_STREAM: u64 = 0xE3B0_5EED_E3B0_5EED;
/// The part of the hue circle θ spans in Fig. 5 (b): red at the lowest θ to violet at the
/// highest, never wrapping back to red.
const HUE_SPAN: f64 = 0.75;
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

/// One collected step.
struct Point {
    episode: usize,
    step: u32,
    symbol: String,
    spec: SymbolSpec,
    embedding: Vec<f32>,
}

/// Rolls out, projects, writes the files; prints one JSON line with the counts and paths.
pub fn embed(request: &EmbedRequest, out: &mut dyn Write) -> Result<()> {
    if !(1..=MAX_EPISODES).contains(&request.episodes) {
        return Err(bad_input(format!(
            "--episodes must lie in 1..={MAX_EPISODES}, got {}",
            request.episodes
        )));
    }
    let bytes = std::fs::read(&request.checkpoint)
        .map_err(|e| bad_input(format!("{}: {e}", request.checkpoint.display())))?;
    let mut agent = Agent::from_bytes(&bytes, request.seed)
        .map_err(|e| bad_input(format!("{}: {e}", request.checkpoint.display())))?;
    let config = agent.config().clone();
    let mut env = TaskEnv::new(config.scenario, config.obs)?;
    env.set_spec_sampling(true);
    env.set_spec_region(config.training_region())?;
    env.set_task_source(TaskSource::Curriculum {
        level: config.scenario.max_level(),
    });
    let props = config.scenario.propositions();
    let mut points = Vec::new();
    for episode in 0..request.episodes {
        env.reset(episode_seed(request.seed ^ EMBED_STREAM, episode as u64, 0));
        while !env.is_done() {
            if let Some(next) = env.next_symbol() {
                let embedding = block_on(agent.embed(&mut env))?;
                points.push(Point {
                    episode,
                    step: env.steps(),
                    symbol: props[next].clone(),
                    spec: env.spec(&props[next])?,
                    embedding,
                });
            }
            let action = block_on(agent.act(&mut env))?;
            env.step(&action)?;
        }
    }
    if points.len() < 4 {
        return Err(anyhow!(
            "only {} steps had a next symbol: too few to project",
            points.len()
        ));
    }
    let rows: Vec<Vec<f32>> = points.iter().map(|p| p.embedding.clone()).collect();
    let pca = Pca::fit(&rows, 3).map_err(|e| anyhow!("PCA: {e}"))?;
    let xyz = pca.transform3(&rows).map_err(|e| anyhow!("PCA: {e}"))?;
    std::fs::create_dir_all(&request.out)
        .with_context(|| format!("creating {}", request.out.display()))?;
    write_csv(&request.out.join("embed.csv"), &points, &xyz)?;
    let labels: Vec<&str> = points.iter().map(|p| p.symbol.as_str()).collect();
    let by_symbol = Scatter3::categorical(
        format!("{}: embeddings by next symbol (PCA)", config.scenario),
        &xyz,
        &labels,
    )
    .map_err(|e| anyhow!("{e}"))?;
    let fig_a = by_symbol
        .write(request.out.join("fig5a"), None)
        .map_err(|e| anyhow!("drawing fig5a: {e}"))?;
    let ranges = env.ranges();
    let mut spec_points = Vec::new();
    for (p, xyz) in points.iter().zip(&xyz) {
        let (theta, d) = match p.spec {
            SymbolSpec::Area(s) => (
                ranges.area.theta_deg.normalise(s.theta_deg),
                ranges.area.d.normalise(s.d),
            ),
            SymbolSpec::Cone(s) => (
                ranges.cone.theta_deg.normalise(s.theta_deg),
                ranges.cone.d.normalise(s.d),
            ),
            SymbolSpec::Reach(_) => continue,
        };
        // normalise maps to [-1, 1]; θ's hue runs from red (lowest) to violet (highest), three
        // quarters of the circle, so the two ends of the range never share a colour.
        let hue = f64::from(theta + 1.0) / 2.0 * HUE_SPAN;
        let colour = hue_brightness(hue, f64::from(d + 1.0) / 2.0).map_err(|e| anyhow!("{e}"))?;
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
                .write(request.out.join("fig5b"), None)
                .map_err(|e| anyhow!("drawing fig5b: {e}"))?,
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
            "fig5a": paths(&fig_a),
            "fig5b": fig_b.as_ref().map(paths),
            "csv": request.out.join("embed.csv").display().to_string(),
        }),
    )
}

fn write_csv(path: &Path, points: &[Point], xyz: &[[f32; 3]]) -> Result<()> {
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
            p.symbol,
            field(d),
            field(r_c),
            field(theta)
        );
    }
    write_atomic(path, text)
}
