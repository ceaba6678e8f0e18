//! `siams train` and `siams eval`: training runs in a folder and their evaluation.
//!
//! A run folder holds `config.json` (the [`TrainConfig`]), `metrics.jsonl` (one
//! [`siams_train::UpdateMetrics`] object per update, appended), and `checkpoint.bin` (the latest
//! checkpoint: config, weights, optimizer state, curriculum state and counters). `--resume`
//! continues from the checkpoint and appends to the metrics.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::Value;
use siams_env::{ObsMode, TaskEnv};
use siams_train::{EvalConfig, EvalRegion, EvalReport, TrainConfig, TrainError, Trainer};

use crate::device::DeviceArg;
use crate::files::{check_output_file, write_atomic, write_json_atomic};
use crate::output::{Interrupted, bad_input, write_json_line};
use crate::signals::StopRequests;
use crate::specs::{SpecArgs, read_specs};

/// The checkpoint file of a run folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";
/// The metrics file of a run folder.
pub const METRICS_FILE: &str = "metrics.jsonl";
/// The config file of a run folder.
pub const CONFIG_FILE: &str = "config.json";
/// The evaluation on the training distribution's specs a run folder holds (`siams sweep`
/// writes it; `siams table` reads it).
pub const EVAL_FILE: &str = "eval.json";
/// The evaluation on specs inside the held-out region a run folder holds.
pub const HOLDOUT_EVAL_FILE: &str = "eval-holdout.json";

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
    /// Where the policy trains and acts.
    pub device: DeviceArg,
}

/// Trains until the config's step budget, checkpointing as it goes; prints one JSON line at the
/// end: `{"out", "updates", "env_steps", "level", "test_success", "seconds"}`. Asked to stop
/// (SIGTERM, Ctrl-C: see [`crate::signals`]) it checkpoints at the next fresh-episode point
/// (or, where the config has none, after the current update), says so in a JSON line and ends
/// with [`Interrupted`].
pub fn train(request: &TrainRequest, out: &mut dyn Write) -> Result<()> {
    let checkpoint = request.out.join(CHECKPOINT_FILE);
    // Held until the run ends (the OS releases it if the process dies).
    let _lock = lock_folder(&request.out)?;
    let mut trainer = if request.resume {
        if !checkpoint.exists() {
            return Err(bad_input(format!(
                "--resume: {} has no checkpoint",
                request.out.display()
            )));
        }
        let bytes = fs::read(&checkpoint)
            .map_err(|e| bad_input(format!("--resume: {}: {e}", checkpoint.display())))?;
        let mut trainer = Trainer::from_checkpoint_on(&bytes, request.device.device()?)
            .map_err(|e| bad_input(format!("--resume: {e}")))?;
        // Regression: another run's checkpoint put here was resumed, rewrote config.json and
        // appended its updates to this run's metrics.
        if let Some(folder_config) = read_config(&request.out.join(CONFIG_FILE))? {
            let differences = config_differences(trainer.config(), &folder_config, CONFIG_FILE);
            if !differences.is_empty() {
                return Err(bad_input(format!(
                    "--resume: {} is the checkpoint of another run than its folder's \
                     {CONFIG_FILE} describes ({}): put the run's own checkpoint back, or \
                     resume this one in a folder of its own",
                    checkpoint.display(),
                    differences.join(", ")
                )));
            }
        }
        if let Some(steps) = request.resume_steps {
            // A run that stopped at this budget is done (a sweep killed while evaluating it
            // resumes it so); one that trained past it cannot be made shorter.
            if steps < trainer.env_steps() && !trainer.stopped_at_budget(steps) {
                return Err(bad_input(format!(
                    "--steps {steps} is below the {} steps this run has done (it trained past \
                     that budget)",
                    trainer.env_steps()
                )));
            }
            trainer.set_total_steps(steps);
            // The folder's config says what the run trains to.
            write_json_atomic(&request.out.join(CONFIG_FILE), trainer.config())?;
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
        // Regression: a fresh run used to append to what a run killed before its first
        // checkpoint left behind.
        let leftovers: Vec<&str> = [METRICS_FILE, CONFIG_FILE, EVAL_FILE, HOLDOUT_EVAL_FILE]
            .into_iter()
            .filter(|f| request.out.join(f).exists())
            .collect();
        if !leftovers.is_empty() {
            return Err(bad_input(format!(
                "{} holds {} but no checkpoint (a run stopped before its first one?): remove \
                 them or choose another --out",
                request.out.display(),
                leftovers.join(", ")
            )));
        }
        request
            .config
            .validate()
            .map_err(|e| bad_input(e.to_string()))?;
        let trainer = Trainer::new_on(request.config.clone(), request.device.device()?)
            .map_err(|e| bad_input(e.to_string()))?;
        fs::create_dir_all(&request.out)
            .with_context(|| format!("creating {}", request.out.display()))?;
        write_json_atomic(&request.out.join(CONFIG_FILE), trainer.config())?;
        trainer
    };
    let mut metrics = fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(request.out.join(METRICS_FILE))
        .with_context(|| format!("opening {}", request.out.join(METRICS_FILE).display()))?;
    let total = trainer.config().step_budget();
    let bar = progress_bar(request.progress, total, trainer.env_steps(), "steps");
    let started = web_time::Instant::now();
    let every = request.checkpoint_every.max(1);
    // The CPU backend computes on `threads` threads too (its kernels run on the current rayon
    // pool), so a run asked for one thread uses one core.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(trainer.config().threads)
        .build()?;
    let stops = StopRequests::install();
    let mut told_of_stop = false;
    while !trainer.done() {
        let m = pool.install(|| trainer.step_blocking())?;
        serde_json::to_writer(&mut metrics, &m)?;
        metrics.write_all(b"\n")?;
        // Where episodes start afresh, a checkpoint resumes into the run that never stopped.
        let exact = trainer.config().fresh_episodes_every > 0;
        let at_exact_point = trainer.at_fresh_episode_point();
        let due = if exact {
            at_exact_point
        } else {
            m.update.is_multiple_of(every)
        };
        if due {
            save(&trainer, &checkpoint)?;
        }
        if stops.requested() && !trainer.done() {
            if !exact || at_exact_point {
                metrics.flush()?;
                if !due {
                    save(&trainer, &checkpoint)?;
                }
                bar.abandon();
                return Err(stopped(request, &trainer, exact, out));
            }
            if !told_of_stop {
                told_of_stop = true;
                let every = trainer.config().fresh_episodes_every;
                let next = trainer.updates().div_ceil(every) * every;
                bar.suspend(|| {
                    eprintln!(
                        "siams train: asked to stop: going on to update {next} ({} more), \
                         where a resume is the run that never stopped; Ctrl-C again stops at \
                         once, to resume from the last checkpoint",
                        next - trainer.updates()
                    )
                });
            }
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
    let mut line = where_it_stands(request, &trainer);
    line["test_success"] = serde_json::json!(trainer.curriculum().latest().map(|t| t.mean_success));
    line["seconds"] = serde_json::json!(started.elapsed().as_secs_f64());
    write_json_line(out, &line)
}

/// `{"out", "updates", "env_steps", "level"}` of a run: what its last line says first.
fn where_it_stands(request: &TrainRequest, trainer: &Trainer) -> Value {
    serde_json::json!({
        "out": request.out.display().to_string(),
        "updates": trainer.updates(),
        "env_steps": trainer.env_steps(),
        "level": trainer.level(),
    })
}

/// What a run stopped on request says: one JSON line on `out` (`{"out", "updates",
/// "env_steps", "level", "interrupted": true, "exact"}`) and the [`Interrupted`] error that
/// ends the process with its own status. `exact`: the checkpoint is at a fresh-episode point,
/// so the resumed run is the run that never stopped; else its episodes start afresh there.
fn stopped(
    request: &TrainRequest,
    trainer: &Trainer,
    exact: bool,
    out: &mut dyn Write,
) -> anyhow::Error {
    let mut line = where_it_stands(request, trainer);
    line["interrupted"] = true.into();
    line["exact"] = exact.into();
    if let Err(e) = write_json_line(out, &line) {
        return e;
    }
    let how = if exact {
        "at a fresh-episode point: resumed, it is the run that never stopped"
    } else {
        "after the current update; the config sets no fresh_episodes_every, so a resume starts \
         new episodes here and differs from a run that never stopped"
    };
    anyhow::Error::new(Interrupted(format!(
        "stopped on request at update {} ({} env steps), checkpoint written {how}; `siams \
         train --resume --out {}` goes on",
        trainer.updates(),
        trainer.env_steps(),
        request.out.display()
    )))
}

/// The config in `path`, or `None` when there is no such file.
pub(crate) fn read_config(path: &Path) -> Result<Option<TrainConfig>> {
    match fs::read_to_string(path) {
        Ok(text) => siams_train::json::from_str(&text)
            .map(Some)
            .map_err(|e| bad_input(format!("{}: not a training config: {e}", path.display()))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(bad_input(format!("{}: {e}", path.display()))),
    }
}

/// The fields in which the experiment `started` differs from `wanted`, which `source` gives
/// (`scenario "arm" here, "nav1" in the grid`), budgets aside and defaults resolved; empty
/// when they are the same.
pub(crate) fn config_differences(
    started: &TrainConfig,
    wanted: &TrainConfig,
    source: &str,
) -> Vec<String> {
    let mut started = started.clone();
    started.total_steps = wanted.total_steps;
    let as_json = |c: TrainConfig| serde_json::to_value(c.resolved()).unwrap_or(Value::Null);
    let mut out = Vec::new();
    json_differences(
        "",
        &as_json(started),
        &as_json(wanted.clone()),
        source,
        &mut out,
    );
    out
}

/// Appends `path a here, b in SOURCE` for every leaf where `a` and `b` differ.
fn json_differences(path: &str, a: &Value, b: &Value, source: &str, out: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for key in x.keys().chain(y.keys().filter(|k| !x.contains_key(*k))) {
                let inner = if path.is_empty() {
                    key.clone()
                } else {
                    format!("{path}.{key}")
                };
                let null = Value::Null;
                json_differences(
                    &inner,
                    x.get(key).unwrap_or(&null),
                    y.get(key).unwrap_or(&null),
                    source,
                    out,
                );
            }
        }
        _ if a != b => out.push(format!("{path} {a} here, {b} in {source}")),
        _ => {}
    }
}

/// The lock file of a run folder.
pub const LOCK_FILE: &str = ".lock";

/// Creates `folder` if needed and takes its lock: a second run on the same folder is refused
/// while the first runs.
fn lock_folder(folder: &Path) -> Result<fs::File> {
    match try_lock(folder, LOCK_FILE)? {
        Some(file) => Ok(file),
        None => Err(bad_input(format!(
            "{} is in use by another run (its {LOCK_FILE} is held)",
            folder.display()
        ))),
    }
}

/// Opens `folder/name` (creating both if needed) and takes its exclusive lock, which the OS
/// releases when the file is closed or the process ends; `None` when another process holds it.
pub(crate) fn try_lock(folder: &Path, name: &str) -> Result<Option<fs::File>> {
    let file = open_lock(folder, name)?;
    match file.try_lock() {
        Ok(()) => Ok(Some(file)),
        Err(fs::TryLockError::WouldBlock) => Ok(None),
        Err(fs::TryLockError::Error(e)) => {
            Err(anyhow::Error::new(e).context(format!("locking {}", folder.join(name).display())))
        }
    }
}

fn open_lock(folder: &Path, name: &str) -> Result<fs::File> {
    fs::create_dir_all(folder).with_context(|| format!("creating {}", folder.display()))?;
    fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(folder.join(name))
        .with_context(|| format!("opening {}", folder.join(name).display()))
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
        write_atomic(path, kept)?;
    }
    Ok(())
}

/// Writes the checkpoint atomically: an interrupted or failed write never leaves a broken
/// checkpoint (nor a partial one) behind.
fn save(trainer: &Trainer, path: &Path) -> Result<()> {
    let bytes = trainer
        .checkpoint_blocking()
        .with_context(|| format!("writing {}", path.display()))?;
    write_atomic(path, bytes)
}

/// A bar on stderr counting `what` up to `total` from `position` (hidden unless `show`).
pub(crate) fn progress_bar(show: bool, total: u64, position: u64, what: &str) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} [{{bar:30}}] {{human_pos}}/{{human_len}} {what}  {{msg}}"
        ))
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
    /// Specs to fix.
    pub specs: SpecArgs,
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
    /// Where the policy acts.
    pub device: DeviceArg,
}

/// The `siams eval` flag that sets an [`EvalConfig`] field, for the field's errors.
fn eval_flag(field: &str) -> String {
    match field {
        "eval.episodes" => "--episodes".into(),
        "eval.fixed_specs" => "--spec".into(),
        "eval.region" => "--holdout:".into(),
        other => format!("`{other}`"),
    }
}

/// Evaluates a checkpoint or policy file: prints the [`EvalReport`] as JSON and, with
/// `save_to`, writes it to that file too.
pub fn eval(
    checkpoint: &Path,
    request: &EvalRequest,
    save_to: Option<&Path>,
    out: &mut dyn Write,
) -> Result<()> {
    // Regression: `--out` at the checkpoint overwrote it; at a folder it failed after the
    // whole evaluation had run.
    if let Some(path) = save_to {
        check_output_file(path, &[checkpoint])?;
    }
    let mut trainer = load_policy(checkpoint, request.device)?;
    let report = evaluate(&mut trainer, request)?;
    if let Some(path) = save_to {
        write_json_atomic(path, &report)?;
    }
    write_json_line(out, &report)
}

/// The policy of a checkpoint or policy file at `path`, in a trainer on `device` that can
/// evaluate it.
pub fn load_policy(path: &Path, device: DeviceArg) -> Result<Trainer> {
    let bytes = fs::read(path).map_err(|e| bad_input(format!("{}: {e}", path.display())))?;
    Trainer::from_policy_on(&bytes, device.device()?)
        .map_err(|e| bad_input(format!("{}: {e}", path.display())))
}

/// Runs `request` on `trainer`'s policy; errors name the `siams eval` flag at fault.
pub fn evaluate(trainer: &mut Trainer, request: &EvalRequest) -> Result<EvalReport> {
    let probe = TaskEnv::new(trainer.config().scenario, ObsMode::State)
        .map_err(|e| bad_input(e.to_string()))?;
    let config = EvalConfig {
        tasks: request.tasks.clone(),
        fixed_specs: read_specs(&request.specs, &probe)?,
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
    trainer.evaluate_blocking(&config).map_err(|e| match e {
        // Regression: `--episodes 0` was reported as `eval.episodes`.
        TrainError::Config { field, problem } => {
            bad_input(format!("{} {problem}", eval_flag(field)))
        }
        e => bad_input(e.to_string()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
