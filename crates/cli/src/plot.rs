//! `siams plot --runs DIR --out DIR [--svg]`: the figures of the paper's experiments from run
//! folders, each as PNG (and SVG with `--svg`).
//!
//! - `curves-SCENARIO`: the curriculum tests' mean success against environment steps, one
//!   line per row of `siams table` (method, or whatever else tells the runs apart), the mean
//!   over seeds with a band from the lowest to the highest seed. Seeds are aligned by test
//!   (every run of a row tests at the same updates); a point averages the seeds that reached
//!   that test.
//! - `heatmap-SCENARIO-ROW` (the paper's Fig. 5): for each curriculum level, its tasks (rows)
//!   × the tests (columns, at their mean environment steps), brightness the success averaged
//!   over the seeds that tested the task then; blank where no seed tested it (levels not yet
//!   reached, and nav2's sampled tests).
//!
//! Fig. 6 comes from `siams embed`.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result, anyhow};
use serde_json::json;
use siams_env::Scenario;
use siams_ltl::Store;
use siams_report::{CurvePoint, Curves, Figure, Heatmap, HeatmapLevel, Series};

use crate::files::check_output_folder;
use crate::output::{bad_input, write_json_line};
use crate::table::{RunFolder, read_runs, row_keys, row_label};

/// Draws every figure of the runs under `runs_dir` into `out_dir` as PNG (and SVG when `svg`);
/// prints one JSON line per figure (`{"figure", "png", "svg"}`, `svg` null without it).
pub fn plot(runs_dir: &Path, out_dir: &Path, svg: bool, out: &mut dyn Write) -> Result<()> {
    check_output_folder(out_dir)?;
    let runs = read_runs(runs_dir)?;
    if runs.is_empty() {
        return Err(bad_input(format!(
            "{} holds no run folders",
            runs_dir.display()
        )));
    }
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let keys = row_keys(&runs);
    for scenario in Scenario::ALL {
        let mut rows: BTreeMap<String, Vec<&RunFolder>> = BTreeMap::new();
        for run in runs.iter().filter(|r| r.config.scenario == scenario) {
            rows.entry(row_label(&keys, &run.fields))
                .or_default()
                .push(run);
        }
        if rows.is_empty() {
            continue;
        }
        let curves = learning_curves(scenario, &rows);
        if !curves.series.is_empty() {
            let stem = out_dir.join(format!("curves-{scenario}"));
            write_figure(out, "curves", &curves, &stem, svg)?;
        }
        for (label, members) in &rows {
            let heatmap = heatmap(scenario, label, members)?;
            if heatmap.levels.iter().all(|l| l.columns.is_empty()) {
                continue;
            }
            let stem = out_dir.join(format!("heatmap-{scenario}-{}", file_part(label)));
            write_figure(out, "heatmap", &heatmap, &stem, svg)?;
        }
    }
    Ok(())
}

/// Writes `fig` (the `figure` kind) at `stem.png`, and at `stem.svg` when `svg`, in its
/// default size; prints its JSON line.
fn write_figure(
    out: &mut dyn Write,
    figure: &str,
    fig: &impl Figure,
    stem: &Path,
    svg: bool,
) -> Result<()> {
    let drawing = |e| anyhow!("drawing the {figure}: {e}");
    let size = fig.default_size();
    let png = stem.with_extension("png");
    fig.write_png(&png, size).map_err(drawing)?;
    let svg = if svg {
        let path = stem.with_extension("svg");
        fig.write_svg(&path, size).map_err(drawing)?;
        Some(path.display().to_string())
    } else {
        None
    };
    write_json_line(
        out,
        &json!({"figure": figure, "png": png.display().to_string(), "svg": svg}),
    )
}

/// `label` as part of a file name.
fn file_part(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect::<String>()
        .split('-')
        .filter(|s| !s.is_empty())
        .collect::<Vec<_>>()
        .join("-")
}

/// The tests of each row's runs, aligned by test index.
fn learning_curves(scenario: Scenario, rows: &BTreeMap<String, Vec<&RunFolder>>) -> Curves {
    let series = rows
        .iter()
        .filter_map(|(label, members)| {
            let longest = members.iter().map(|r| r.tests.len()).max().unwrap_or(0);
            let points: Vec<CurvePoint> = (0..longest)
                .filter_map(|k| {
                    let at: Vec<_> = members.iter().filter_map(|r| r.tests.get(k)).collect();
                    if at.is_empty() {
                        return None;
                    }
                    let n = at.len() as f64;
                    let values = at.iter().map(|t| t.mean_success);
                    Some(CurvePoint {
                        x: at.iter().map(|t| t.env_steps as f64).sum::<f64>() / n,
                        mean: values.clone().sum::<f64>() / n,
                        low: values.clone().fold(f64::INFINITY, f64::min),
                        high: values.fold(f64::NEG_INFINITY, f64::max),
                    })
                })
                .collect();
            (!points.is_empty()).then(|| Series {
                label: format!("{label} (n={})", members.len()),
                points,
            })
        })
        .collect();
    Curves {
        title: format!("{scenario}: curriculum test success (mean, min–max over seeds)"),
        x_label: "environment steps".into(),
        y_label: "test success".into(),
        series,
    }
}

/// The paper's Fig. 5 for one row of one scenario.
fn heatmap(scenario: Scenario, label: &str, members: &[&RunFolder]) -> Result<Heatmap> {
    let mut store = Store::new();
    let curriculum = scenario
        .curriculum(&mut store)
        .map_err(|e| anyhow!("{scenario}'s curriculum: {e}"))?;
    let tests = members.iter().map(|r| r.tests.len()).max().unwrap_or(0);
    let columns: Vec<u64> = (0..tests)
        .map(|k| {
            let at: Vec<u64> = members
                .iter()
                .filter_map(|r| r.tests.get(k).map(|t| t.env_steps))
                .collect();
            at.iter().sum::<u64>() / at.len().max(1) as u64
        })
        .collect();
    let levels = (1..=curriculum.max_level())
        .map(|level| {
            let tasks: Vec<String> = curriculum
                .tasks(level)
                .iter()
                .map(|t| store.display(t.formula).to_string())
                .collect();
            let index: BTreeMap<&str, usize> = tasks
                .iter()
                .enumerate()
                .map(|(i, t)| (t.as_str(), i))
                .collect();
            // Sums and counts of each (task, test) over seeds.
            let mut sums = vec![vec![(0.0f64, 0usize); tests]; tasks.len()];
            for run in members {
                for (k, test) in run.tests.iter().enumerate() {
                    for (task, _, success) in test.tasks.iter().filter(|t| t.1 == level) {
                        if let Some(&row) = index.get(task.as_str()) {
                            sums[row][k].0 += success;
                            sums[row][k].1 += 1;
                        }
                    }
                }
            }
            let cells = sums
                .into_iter()
                .map(|row| {
                    row.into_iter()
                        .map(|(sum, n)| (n > 0).then(|| sum / n as f64))
                        .collect()
                })
                .collect();
            HeatmapLevel {
                level,
                tasks,
                columns: columns.clone(),
                cells,
            }
        })
        .collect();
    Ok(Heatmap {
        title: format!(
            "{scenario} · {label}: test success per task (n={})",
            members.len()
        ),
        levels,
    })
}
