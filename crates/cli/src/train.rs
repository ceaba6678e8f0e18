//! `siams train`, `siams eval` and `siams table`: training runs in a folder, their evaluation,
//! and the paper's Table 1 over many runs.
//!
//! A run folder holds `config.json` (the [`TrainConfig`]), `metrics.jsonl` (one
//! [`siams_train::UpdateMetrics`] object per update, appended), and `checkpoint.bin` (the latest
//! checkpoint: config, weights, optimizer state, curriculum state and counters). `--resume`
//! continues from the checkpoint and appends to the metrics.

use std::collections::BTreeMap;
use std::fs;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use serde_json::Value;
use siams_env::{ObsMode, TaskEnv};
use siams_train::{EvalConfig, EvalRegion, EvalReport, TrainConfig, Trainer};

use crate::output::{bad_input, write_json_line};
use crate::specs::parse_specs;

/// The checkpoint file of a run folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";
/// The metrics file of a run folder.
pub const METRICS_FILE: &str = "metrics.jsonl";
/// The config file of a run folder.
pub const CONFIG_FILE: &str = "config.json";
/// The evaluation file `siams eval --out` writes into a run folder (read by `siams table`).
pub const EVAL_FILE: &str = "eval.json";

/// How `siams train` runs.
#[derive(Clone, Debug)]
pub struct TrainRequest {
    /// The run's config (ignored on `--resume`, where the checkpoint's applies).
    pub config: TrainConfig,
    /// The run folder.
    pub out: PathBuf,
    /// Continue the run in `out` from its checkpoint.
    pub resume: bool,
    /// On resume, the run's new step budget (else the checkpoint's).
    pub resume_steps: Option<u64>,
    /// Write a checkpoint every this many updates (and at the end).
    pub checkpoint_every: u64,
    /// Show a progress bar on stderr.
    pub progress: bool,
}

/// Trains until the config's step budget, checkpointing as it goes; prints one JSON line at the
/// end: `{"out", "updates", "env_steps", "level", "test_success", "seconds"}`.
pub fn train(request: &TrainRequest, out: &mut dyn Write) -> Result<()> {
    let checkpoint = request.out.join(CHECKPOINT_FILE);
    let mut trainer = if request.resume {
        if !checkpoint.exists() {
            return Err(bad_input(format!(
                "--resume: {} has no checkpoint",
                request.out.display()
            )));
        }
        let mut trainer =
            Trainer::load(&checkpoint).map_err(|e| bad_input(format!("--resume: {e}")))?;
        if let Some(steps) = request.resume_steps {
            trainer.set_total_steps(steps);
        }
        drop_metrics_after(&request.out.join(METRICS_FILE), trainer.updates())?;
        trainer
    } else {
        if checkpoint.exists() {
            return Err(bad_input(format!(
                "{} already holds a run: pass --resume to continue it or choose another --out",
                request.out.display()
            )));
        }
        request
            .config
            .validate()
            .map_err(|e| bad_input(e.to_string()))?;
        let trainer = Trainer::new(request.config.clone()).map_err(|e| bad_input(e.to_string()))?;
        fs::create_dir_all(&request.out)
            .with_context(|| format!("creating {}", request.out.display()))?;
        fs::write(
            request.out.join(CONFIG_FILE),
            serde_json::to_string_pretty(trainer.config())?,
        )?;
        trainer
    };
    let mut metrics = fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(request.out.join(METRICS_FILE))
        .with_context(|| format!("opening {}", request.out.join(METRICS_FILE).display()))?;
    let total = trainer.config().step_budget();
    let bar = progress_bar(request.progress, total, trainer.env_steps());
    let started = web_time::Instant::now();
    let every = request.checkpoint_every.max(1);
    while !trainer.done() {
        let m = trainer.step_blocking()?;
        serde_json::to_writer(&mut metrics, &m)?;
        metrics.write_all(b"\n")?;
        if m.update.is_multiple_of(every) {
            save(&trainer, &checkpoint)?;
        }
        bar.set_position(m.env_steps.min(total));
        bar.set_message(format!(
            "level {} | test success {} | {:.0} steps/s",
            m.level,
            m.test_success
                .map_or_else(|| "–".to_owned(), |s| format!("{s:.2}")),
            m.sps
        ));
    }
    metrics.flush()?;
    save(&trainer, &checkpoint)?;
    bar.finish();
    write_json_line(
        out,
        &serde_json::json!({
            "out": request.out.display().to_string(),
            "updates": trainer.updates(),
            "env_steps": trainer.env_steps(),
            "level": trainer.level(),
            "test_success": trainer.curriculum().latest().map(|t| t.mean_success),
            "seconds": started.elapsed().as_secs_f64(),
        }),
    )
}

/// Keeps only the metrics lines of updates the checkpoint holds: a run stopped between two
/// checkpoints logged updates that the resumed run does again.
fn drop_metrics_after(path: &Path, updates: u64) -> Result<()> {
    let Ok(text) = fs::read_to_string(path) else {
        return Ok(());
    };
    let kept: String = text
        .lines()
        .filter(|line| {
            serde_json::from_str::<Value>(line)
                .ok()
                .and_then(|v| v["update"].as_u64())
                .is_some_and(|u| u <= updates)
        })
        .flat_map(|line| [line, "\n"])
        .collect();
    if kept.len() != text.len() {
        fs::write(path, kept).with_context(|| format!("rewriting {}", path.display()))?;
    }
    Ok(())
}

/// Writes the checkpoint next to its final name first, so an interrupted write never leaves a
/// broken checkpoint behind.
fn save(trainer: &Trainer, path: &Path) -> Result<()> {
    let partial = path.with_extension("bin.partial");
    trainer
        .save(&partial)
        .with_context(|| format!("writing {}", partial.display()))?;
    fs::rename(&partial, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

fn progress_bar(show: bool, total: u64, position: u64) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {human_pos}/{human_len} steps  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_position(position);
    bar
}

/// What `siams eval` runs, as the command line gives it.
#[derive(Clone, Debug, Default)]
pub struct EvalRequest {
    /// Task formulas (empty: every curriculum task).
    pub tasks: Vec<String>,
    /// `PROP=v1,v2,…` specs to fix.
    pub specs: Vec<String>,
    /// Episodes per task.
    pub episodes: usize,
    /// The starts' seed.
    pub seed: u64,
    /// The specs' seed.
    pub spec_seed: u64,
    /// Draw specs inside the run's held-out region.
    pub holdout: bool,
    /// Act greedily.
    pub greedy: bool,
}

/// Evaluates a checkpoint: prints the [`EvalReport`] as JSON and, with `save_to`, writes it to
/// that file too.
pub fn eval(
    checkpoint: &Path,
    request: &EvalRequest,
    save_to: Option<&Path>,
    out: &mut dyn Write,
) -> Result<()> {
    if request.episodes == 0 {
        return Err(bad_input("--episodes must be at least 1"));
    }
    let mut trainer = Trainer::load(checkpoint)
        .map_err(|e| bad_input(format!("{}: {e}", checkpoint.display())))?;
    let probe = TaskEnv::new(trainer.config().scenario, ObsMode::State)
        .map_err(|e| bad_input(e.to_string()))?;
    let config = EvalConfig {
        tasks: request.tasks.clone(),
        fixed_specs: parse_specs(&request.specs, &probe)?,
        region: if request.holdout {
            EvalRegion::Holdout
        } else {
            EvalRegion::Training
        },
        episodes: request.episodes,
        seed: request.seed,
        spec_seed: request.spec_seed,
        greedy: request.greedy,
        ..EvalConfig::default()
    };
    let report: EvalReport = trainer
        .evaluate_blocking(&config)
        .map_err(|e| bad_input(e.to_string()))?;
    if let Some(path) = save_to {
        fs::write(path, serde_json::to_string_pretty(&report)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    write_json_line(out, &report)
}

/// One run's result, as `siams table` reads it from its folder.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunResult {
    /// The run folder.
    pub run: String,
    /// `nav1`, `nav2` or `arm`.
    pub scenario: String,
    /// The method's name.
    pub method: String,
    /// The curriculum's name.
    pub curriculum: String,
    /// The observations.
    pub obs: String,
    /// The success rate: the evaluation's mean if `eval.json` exists, else the latest test's.
    pub success: f64,
    /// Where the success rate came from: `eval` or `test`.
    pub source: &'static str,
}

/// One cell of the table: mean ± standard deviation over seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cell {
    /// The mean success rate.
    pub mean: f64,
    /// The sample standard deviation (0 for one run).
    pub std: f64,
    /// How many runs.
    pub runs: usize,
}

/// The table's columns, in the paper's order.
pub const TABLE_COLUMNS: [&str; 3] = ["nav1", "nav2", "arm"];

/// Reads every run folder under `dir`; folders without a config or any result are skipped and
/// named on stderr.
pub fn read_runs(dir: &Path) -> Result<Vec<RunResult>> {
    let mut runs = Vec::new();
    let entries = fs::read_dir(dir).map_err(|e| bad_input(format!("{}: {e}", dir.display())))?;
    let mut folders: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join(CONFIG_FILE).exists())
        .collect();
    folders.sort();
    for folder in folders {
        match read_run(&folder) {
            Ok(Some(run)) => runs.push(run),
            Ok(None) => eprintln!("skipping {}: no test or evaluation yet", folder.display()),
            Err(e) => eprintln!("skipping {}: {e:#}", folder.display()),
        }
    }
    Ok(runs)
}

fn read_run(folder: &Path) -> Result<Option<RunResult>> {
    let config: TrainConfig = serde_json::from_str(&fs::read_to_string(folder.join(CONFIG_FILE))?)
        .context("config.json is not a training config")?;
    let (success, source) = if let Ok(text) = fs::read_to_string(folder.join(EVAL_FILE)) {
        let report: EvalReport = serde_json::from_str(&text).context("eval.json")?;
        (f64::from(report.mean_success), "eval")
    } else {
        let Some(success) = latest_test_success(&folder.join(METRICS_FILE))? else {
            return Ok(None);
        };
        (success, "test")
    };
    Ok(Some(RunResult {
        run: folder.display().to_string(),
        scenario: config.scenario.name().to_owned(),
        method: serde_name(&config.method),
        curriculum: serde_name(&config.curriculum),
        obs: serde_name(&config.obs),
        success,
        source,
    }))
}

/// A config enum's serde name (`siams`, `soft_module`, `symbol`, `pixels`, …).
fn serde_name(value: &impl Serialize) -> String {
    match serde_json::to_value(value) {
        Ok(Value::String(s)) => s,
        Ok(other) => other.to_string(),
        Err(_) => "?".into(),
    }
}

/// The last `test_success` in a metrics file.
fn latest_test_success(path: &Path) -> Result<Option<f64>> {
    let Ok(file) = fs::File::open(path) else {
        return Ok(None);
    };
    let mut latest = None;
    for line in BufReader::new(file).lines() {
        let line = line?;
        let Ok(v) = serde_json::from_str::<Value>(&line) else {
            continue; // a line cut short by an interrupted run
        };
        if let Some(s) = v["test_success"].as_f64() {
            latest = Some(s);
        }
    }
    Ok(latest)
}

/// Groups runs into rows (method, curriculum, observations) × the scenario columns.
pub fn tabulate(runs: &[RunResult]) -> BTreeMap<(String, String, String), BTreeMap<String, Cell>> {
    let mut groups: BTreeMap<(String, String, String), BTreeMap<String, Vec<f64>>> =
        BTreeMap::new();
    for run in runs {
        groups
            .entry((run.method.clone(), run.curriculum.clone(), run.obs.clone()))
            .or_default()
            .entry(run.scenario.clone())
            .or_default()
            .push(run.success);
    }
    groups
        .into_iter()
        .map(|(row, columns)| {
            let cells = columns
                .into_iter()
                .map(|(column, values)| {
                    let n = values.len() as f64;
                    let mean = values.iter().sum::<f64>() / n;
                    let var = if values.len() > 1 {
                        values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
                    } else {
                        0.0
                    };
                    let cell = Cell {
                        mean,
                        std: var.sqrt(),
                        runs: values.len(),
                    };
                    (column, cell)
                })
                .collect();
            (row, cells)
        })
        .collect()
}

/// The table in the paper's layout, as Markdown: one row per method (and curriculum and
/// observations), the columns navigation scenario 1, scenario 2 and inspection.
pub fn table_markdown(
    table: &BTreeMap<(String, String, String), BTreeMap<String, Cell>>,
) -> String {
    let mut out = String::from(
        "| method | curriculum | obs | navigation 1 | navigation 2 | inspection |\n\
         |---|---|---|---|---|---|\n",
    );
    for ((method, curriculum, obs), cells) in table {
        let cell = |c: &str| {
            cells.get(c).map_or_else(
                || "–".to_owned(),
                |x| format!("{:.2} ± {:.2} (n={})", x.mean, x.std, x.runs),
            )
        };
        out.push_str(&format!(
            "| {method} | {curriculum} | {obs} | {} | {} | {} |\n",
            cell(TABLE_COLUMNS[0]),
            cell(TABLE_COLUMNS[1]),
            cell(TABLE_COLUMNS[2])
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(method: &str, scenario: &str, success: f64) -> RunResult {
        RunResult {
            run: format!("runs/{method}-{scenario}-{success}"),
            scenario: scenario.into(),
            method: method.into(),
            curriculum: "symbol".into(),
            obs: "pixels".into(),
            success,
            source: "test",
        }
    }

    #[test]
    fn resuming_drops_the_metrics_of_updates_after_the_checkpoint() {
        let path = std::env::temp_dir().join(format!("siams-metrics-{}.jsonl", std::process::id()));
        let lines: String = (1..=7).map(|u| format!("{{\"update\":{u}}}\n")).collect();
        fs::write(&path, format!("{lines}{{\"upd")).unwrap();
        drop_metrics_after(&path, 5).unwrap();
        let kept = fs::read_to_string(&path).unwrap();
        assert_eq!(kept.lines().count(), 5);
        assert!(kept.ends_with("{\"update\":5}\n"), "{kept}");
        fs::remove_file(&path).unwrap();
    }

    #[test]
    fn the_table_averages_seeds_per_method_and_scenario() {
        let runs = [
            run("siams", "nav1", 0.9),
            run("siams", "nav1", 1.0),
            run("siams", "arm", 0.8),
            run("naive", "nav1", 0.5),
        ];
        let table = tabulate(&runs);
        let siams = &table[&("siams".into(), "symbol".into(), "pixels".into())];
        assert!((siams["nav1"].mean - 0.95).abs() < 1e-12);
        assert!((siams["nav1"].std - 0.070_710_678).abs() < 1e-6);
        assert_eq!(siams["nav1"].runs, 2);
        assert_eq!(siams["arm"].std, 0.0);
        let md = table_markdown(&table);
        assert!(
            md.contains("| siams | symbol | pixels | 0.95 ± 0.07 (n=2) | – | 0.80 ± 0.00 (n=1) |"),
            "{md}"
        );
        assert!(
            md.contains("| naive | symbol | pixels | 0.50 ± 0.00 (n=1) | – | – |"),
            "{md}"
        );
    }
}
