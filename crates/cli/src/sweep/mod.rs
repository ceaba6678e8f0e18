//! `siams sweep GRID.toml --out runs/NAME [--jobs N]`: a grid of training runs, each trained,
//! then evaluated, in a run folder of its own; interrupted grids resume where they stopped.
//!
//! ```toml
//! [base]                      # TrainConfig fields every run starts from
//! obs = "state"
//! total_steps = 2_000_000
//!
//! [grid]                      # every combination of these TrainConfig fields (dotted
//!                             # keys reach inside: "ppo.lr" = [3e-4, 1e-3])
//! scenario = ["nav1", "arm"]
//! method = ["siams", "naive"]
//! seed = [1, 2, 3]
//!
//! [eval]                      # the evaluation of every finished run (Table 1's 50 per task)
//! episodes = 50
//! ```
//!
//! A run's folder is named after its grid values, in the grid's key order
//! (`scenario-nav1_method-siams_seed-1`). It holds `sweep-config.json` (the config it was
//! started with), what `siams train` writes (`config.json`, `metrics.jsonl`, `checkpoint.bin`,
//! `train.log`), `eval.json` (specs from the training distribution), `eval-holdout.json`
//! (specs inside the held-out region, when the run held some out), and `sweep.jsonl`: for each
//! phase a line when it starts (`"start": true`, the env steps of the checkpoint it starts
//! from and the build that runs it: the FNV-1a 64 of the siams binary) and one when it ends
//! (how long it ran, whether it succeeded, whether it stopped on request), so a run killed and
//! resumed later shows both of its starts; and what a start moved aside or removed (the
//! temporaries of writes killed halfway).
//!
//! Each run is a child process of this binary (`siams train`, then `siams eval`), so runs are
//! deterministic whatever runs beside them (burn's initialisation seed is process-global) and
//! one failing run does not stop the others. A run with `eval.json` (and `eval-holdout.json`
//! when due) is finished and skipped; one with a checkpoint resumes; one without starts afresh,
//! after clearing what an earlier start left before its first checkpoint. A raised budget
//! trains on and evaluates again (a budget below what a run has done fails that run: its
//! checkpoint has trained longer; a run that stopped at the budget, up to one rollout past it,
//! goes on to its evaluations); any other change of a started run's config is refused.
//! Each run is single-threaded unless the base config sets `threads`.
//!
//! Asked to stop (SIGTERM, Ctrl-C) a sweep starts no further run and passes the request on to
//! its children, which stop where they resume from; it then ends with status 75.
//! `--cell N` runs only the grid's cell N (what a Slurm array task runs, beside the other
//! cells' tasks: see [`slurm`]); `siams sweep status DIR` says where each cell stands (see
//! [`status`]).

mod slurm;
mod status;

pub use slurm::SlurmSettings;
pub use status::sweep_status;

use std::fs;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow};
use serde::Deserialize;
use serde_json::{Value, json};
use siams_train::{EvalConfig, EvalRegion, TrainConfig};

use crate::device::DeviceArg;
use crate::files::{remove_temporaries, write_atomic, write_json_atomic};
use crate::output::{EXIT_INTERRUPTED, Interrupted, bad_input, write_json_line};
use crate::signals::{StopRequests, send_stop};
use crate::train::{
    CHECKPOINT_FILE, CONFIG_FILE, EVAL_FILE, HOLDOUT_EVAL_FILE, LOCK_FILE, METRICS_FILE,
    config_differences, progress_bar, read_config, try_lock,
};

/// The config a sweep run was started with.
pub const SWEEP_CONFIG_FILE: &str = "sweep-config.json";
/// The per-phase log of a sweep run.
pub const SWEEP_LOG_FILE: &str = "sweep.jsonl";
/// The child's output of a sweep run.
pub const TRAIN_LOG_FILE: &str = "train.log";
/// The copy of the grid a sweep keeps in its `--out` folder.
pub const GRID_COPY_FILE: &str = "grid.toml";
/// The lock a sweep holds on its `--out` folder while it runs.
pub const SWEEP_LOCK_FILE: &str = ".sweep.lock";
/// The lock a sweep (or an array task) holds on a run folder while it trains and evaluates
/// the run, from the first look at its files to the last evaluation.
pub const CELL_LOCK_FILE: &str = ".cell.lock";
/// The folder of a run folder where a fresh start moves what an earlier start left behind
/// before its first checkpoint (`stale-1`, `stale-2`, …): a sweep removes no file it did not
/// write.
pub const STALE_FOLDER_PREFIX: &str = "stale-";
/// The most combinations a grid may have.
pub const MAX_RUNS: usize = 10_000;

/// How a sweep evaluates each finished run.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalSettings {
    /// Episodes per task (50, as Table 1).
    pub episodes: usize,
    /// The seed of the episodes' starts.
    pub seed: u64,
    /// The seed of their specs.
    pub spec_seed: u64,
    /// Act greedily instead of sampling (off, as LTL2Action evaluates).
    pub greedy: bool,
}

impl Default for EvalSettings {
    fn default() -> Self {
        EvalSettings {
            episodes: 50,
            seed: 1,
            spec_seed: 1,
            greedy: false,
        }
    }
}

impl EvalSettings {
    /// The evaluation these settings run on specs from `region` (what `siams eval` builds from
    /// the flags [`run_one`] passes it).
    fn config(&self, region: EvalRegion) -> EvalConfig {
        EvalConfig {
            episodes: self.episodes,
            seed: self.seed,
            spec_seed: self.spec_seed,
            greedy: self.greedy,
            region,
            ..EvalConfig::default()
        }
    }
}

/// One run of the grid: its folder name and config.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedRun {
    /// The folder name under the sweep's `--out`.
    pub name: String,
    /// The config it trains with.
    pub config: TrainConfig,
}

/// A grid file, planned.
#[derive(Clone, Debug)]
pub struct Grid {
    /// Its runs, in cell order (a Slurm array task's index is its run's place here).
    pub runs: Vec<PlannedRun>,
    /// How each finished run is evaluated.
    pub eval: EvalSettings,
    /// How a cluster runs its cells (`[slurm]`; `siams sweep --slurm` reads it).
    pub slurm: SlurmSettings,
}

/// Reads a grid file and plans its runs: every combination of the grid's values over the
/// base, each checked as a TrainConfig (an error names the run and the field). `resumable`:
/// a run whose grid sets no `fresh_episodes_every` gets its curriculum test period
/// (`test.every_updates`), so a run stopped and resumed is the run that never stopped (what
/// `--resumable` and `--slurm` ask for).
pub fn plan(text: &str, resumable: bool) -> Result<Grid> {
    let file: toml::Table =
        toml::from_str(text).map_err(|e| bad_input(format!("the grid: {e}")))?;
    for key in file.keys() {
        if !["base", "grid", "eval", "slurm"].contains(&key.as_str()) {
            return Err(bad_input(format!(
                "the grid: unknown section [{key}] (expected [base], [grid], [eval], [slurm])"
            )));
        }
    }
    let slurm: SlurmSettings = section(&file, "slurm")?;
    let base: serde_json::Map<String, Value> = match file.get("base") {
        Some(b) => serde_json::to_value(b)
            .ok()
            .and_then(|v| v.as_object().cloned())
            .ok_or_else(|| bad_input("the grid: [base] must be a table"))?,
        None => serde_json::Map::new(),
    };
    let eval: EvalSettings = section(&file, "eval")?;
    if eval.episodes == 0 {
        return Err(bad_input("the grid: eval.episodes must be at least 1"));
    }
    let axes = grid_axes(&file)?;
    let sets_fresh_episodes = base.contains_key(FRESH_EPISODES_FIELD)
        || axes.iter().any(|(key, _)| key == FRESH_EPISODES_FIELD);
    let count = axes
        .iter()
        .try_fold(1usize, |n, (_, values)| n.checked_mul(values.len()))
        .filter(|&n| n <= MAX_RUNS)
        .ok_or_else(|| bad_input(format!("the grid has more than {MAX_RUNS} runs")))?;
    let mut runs = Vec::with_capacity(count);
    for index in 0..count {
        let mut config = Value::Object(base.clone());
        if config.get("threads").is_none() {
            config["threads"] = json!(1);
        }
        let mut parts = Vec::with_capacity(axes.len());
        let mut rest = index;
        // The last axis varies fastest, like nested loops in file order.
        let mut picks = vec![0; axes.len()];
        for (a, (_, values)) in axes.iter().enumerate().rev() {
            picks[a] = rest % values.len();
            rest /= values.len();
        }
        for ((key, values), &pick) in axes.iter().zip(&picks) {
            let value = &values[pick];
            set_path(&mut config, key, value.clone())
                .map_err(|e| bad_input(format!("the grid: grid.\"{key}\": {e}")))?;
            parts.push(format!("{key}-{}", name_part(value)));
        }
        let name = if parts.is_empty() {
            "run".to_owned()
        } else {
            parts.join("_")
        };
        let mut config: TrainConfig = siams_train::json::from_value(config)
            .map_err(|e| bad_input(format!("the grid's run {name}: {e}")))?;
        if resumable && !sets_fresh_episodes {
            config.fresh_episodes_every = config.test.every_updates;
        }
        config
            .validate()
            .map_err(|e| bad_input(format!("the grid's run {name}: {e}")))?;
        for region in eval_regions(&config) {
            siams_train::check_eval(&config, &eval.config(region))
                .map_err(|e| bad_input(format!("the grid's run {name}: [eval]: {e}")))?;
        }
        if let Some(earlier) = runs.iter().position(|r: &PlannedRun| r.name == name) {
            return Err(bad_input(format!(
                "the grid: cells {} and {} would share the folder {name} (is a value repeated \
                 in [grid]?): each cell needs a folder of its own",
                earlier + 1,
                index + 1
            )));
        }
        runs.push(PlannedRun { name, config });
    }
    if runs
        .iter()
        .try_fold(0u64, |sum, r| sum.checked_add(r.config.step_budget()))
        .is_none()
    {
        return Err(bad_input(
            "the grid: its runs' step budgets add up to more than 2^64 steps",
        ));
    }
    Ok(Grid { runs, eval, slurm })
}

/// The grid's table `[name]` read as a `T` (its default when the grid has none).
fn section<T: Default + serde::de::DeserializeOwned>(file: &toml::Table, name: &str) -> Result<T> {
    match file.get(name) {
        Some(table) => table
            .clone()
            .try_into()
            .map_err(|e| bad_input(format!("the grid: [{name}]: {e}"))),
        None => Ok(T::default()),
    }
}

/// The config field that makes resumes exact.
const FRESH_EPISODES_FIELD: &str = "fresh_episodes_every";

/// The `[grid]` axes in file order (toml keeps it), each with its values as JSON.
fn grid_axes(file: &toml::Table) -> Result<Vec<(String, Vec<Value>)>> {
    let Some(grid) = file.get("grid") else {
        return Ok(Vec::new());
    };
    let grid = grid
        .as_table()
        .ok_or_else(|| bad_input("the grid: [grid] must be a table"))?;
    grid.iter()
        .map(|(key, values)| {
            let values = values.as_array().ok_or_else(|| {
                bad_input(format!("the grid: grid.{key} must be a list of values"))
            })?;
            if values.is_empty() {
                return Err(bad_input(format!("the grid: grid.{key} has no values")));
            }
            let values = values
                .iter()
                .map(|v| serde_json::to_value(v).map_err(|e| bad_input(format!("grid.{key}: {e}"))))
                .collect::<Result<Vec<_>>>()?;
            Ok((key.clone(), values))
        })
        .collect()
}

/// Sets the field at the dotted `path` (`ppo.entropy_coef`) of the JSON object `config`,
/// creating the tables on the way.
fn set_path(config: &mut Value, path: &str, value: Value) -> Result<(), String> {
    let mut at = config;
    let mut parts = path.split('.').peekable();
    while let Some(part) = parts.next() {
        if part.is_empty() {
            return Err("an empty field name".into());
        }
        let Value::Object(map) = at else {
            return Err(format!("`{part}` is inside a value that is not a table"));
        };
        if parts.peek().is_none() {
            map.insert(part.to_owned(), value);
            return Ok(());
        }
        at = map
            .entry(part.to_owned())
            .or_insert_with(|| Value::Object(serde_json::Map::new()));
    }
    Ok(())
}

/// A grid value as it appears in a folder name: strings bare, anything else as JSON, with
/// characters a path cannot hold replaced.
fn name_part(value: &Value) -> String {
    let text = match value {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._+".contains(c) {
                c
            } else {
                '.'
            }
        })
        .collect()
}

/// Where a run stands, from the files in its folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunStatus {
    /// Nothing usable yet: train from the start.
    Fresh,
    /// A checkpoint: resume it (to its budget), then evaluate.
    Started,
    /// Trained and evaluated: skip.
    Finished,
}

/// The spec regions a finished run is evaluated on: the training distribution, and the
/// held-out region when its config holds specs out.
fn eval_regions(config: &TrainConfig) -> Vec<EvalRegion> {
    if config.holdout.is_some() {
        vec![EvalRegion::Training, EvalRegion::Holdout]
    } else {
        vec![EvalRegion::Training]
    }
}

/// The evaluation files a finished run has, one for each of [`eval_regions`].
fn eval_files(config: &TrainConfig) -> Vec<&'static str> {
    eval_regions(config)
        .into_iter()
        .map(|region| match region {
            EvalRegion::Holdout => HOLDOUT_EVAL_FILE,
            _ => EVAL_FILE,
        })
        .collect()
}

/// The status of the run in `folder`. A folder holding a run of another config than the
/// grid's (its budget aside, which may change) is an error that names both, whatever else is
/// or is not in it: its results would not be the grid's. So is a folder whose files cannot
/// say which run they are (a checkpoint or an evaluation without a config beside it), and a
/// finished run kept without its checkpoint (`docs/results/runs` keeps them so) whose budget
/// the grid changed: it can be neither trained on nor started again without losing it. A run
/// evaluated at the grid's budget is finished even without its checkpoint, so a sweep goes on
/// from a collected copy of its results.
pub fn status(folder: &Path, config: &TrainConfig) -> Result<RunStatus> {
    let has_checkpoint = folder.join(CHECKPOINT_FILE).exists();
    let evaluated = eval_files(config).iter().all(|f| folder.join(f).exists());
    let results: Vec<&str> = [CHECKPOINT_FILE, EVAL_FILE, HOLDOUT_EVAL_FILE]
        .into_iter()
        .filter(|f| folder.join(f).exists())
        .collect();
    let mut budget = None;
    let mut described = false;
    for file in [SWEEP_CONFIG_FILE, CONFIG_FILE] {
        let Some(started) = read_config(&folder.join(file))? else {
            continue;
        };
        described = true;
        if file == CONFIG_FILE {
            budget = started.total_steps;
        }
        let differences = config_differences(&started, config, "the grid");
        if !differences.is_empty() {
            return Err(bad_input(format!(
                "{} holds a run of another config than the grid gives it (its {file}: {}): \
                 restore the grid, or move the folder away to start the run again",
                folder.display(),
                differences.join(", ")
            )));
        }
    }
    if !described && !results.is_empty() {
        return Err(bad_input(format!(
            "{} holds {} but no {CONFIG_FILE} or {SWEEP_CONFIG_FILE}, so which run it is cannot \
             be told: move the folder away, or put its config back",
            folder.display(),
            results.join(", ")
        )));
    }
    let at_budget = budget == Some(config.step_budget());
    Ok(if evaluated && at_budget {
        RunStatus::Finished
    } else if has_checkpoint {
        RunStatus::Started
    } else if evaluated {
        // Regression: such a folder was wiped and trained again from the start.
        return Err(bad_input(format!(
            "{} holds a run evaluated at {} steps and no checkpoint to train it on to the grid's \
             {}: restore the grid's budget, or move the folder away to train it again",
            folder.display(),
            budget.map_or_else(|| "an unknown number of".to_owned(), |b| b.to_string()),
            config.step_budget()
        )));
    } else {
        RunStatus::Fresh
    })
}

/// How `siams sweep` runs.
#[derive(Clone, Debug)]
pub struct SweepRequest {
    /// The grid file.
    pub grid: PathBuf,
    /// The sweep's folder (one run folder per combination).
    pub out: PathBuf,
    /// Runs at a time.
    pub jobs: usize,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Only print the plan (with `slurm`: write the job script, submit nothing).
    pub dry_run: bool,
    /// Give runs that set no `fresh_episodes_every` their test period (see [`plan`]).
    pub resumable: bool,
    /// Run only this cell (its index in the plan: a Slurm array task's), beside whatever runs
    /// the others; no lock on `out` is taken, the run folder's own lock keeps a second task of
    /// the same cell away.
    pub cell: Option<usize>,
    /// With `cell`: the grid's identity when it was submitted ([`grid_hash`]); a grid changed
    /// since is refused.
    pub grid_hash: Option<String>,
    /// Where each run trains and is evaluated.
    pub device: DeviceArg,
    /// Submit the grid to Slurm as a job array instead of running it here.
    pub slurm: Option<SlurmSettings>,
}

/// Plans the grid, then trains and evaluates every unfinished run (or the one `cell`), `jobs`
/// at a time; prints one JSON line per run as it ends (`{"run", "status", "seconds", "error"}`,
/// status `finished`, `failed` or `interrupted`) and a summary (`{"runs", "finished",
/// "skipped", "failed", "interrupted"}`). Fails when any run failed. Asked to stop (SIGTERM,
/// Ctrl-C) it starts no further run, passes the request on to the running ones, which stop
/// where they resume from, and ends with [`Interrupted`] once they have.
pub fn sweep(request: &SweepRequest, out: &mut dyn Write) -> Result<()> {
    let text = fs::read_to_string(&request.grid)
        .map_err(|e| bad_input(format!("{}: {e}", request.grid.display())))?;
    let resumable = request.resumable || request.slurm.is_some();
    let grid = plan(&text, resumable)?;
    if request.jobs == 0 {
        return Err(bad_input("--jobs must be at least 1"));
    }
    if let Some(flags) = &request.slurm {
        return slurm::submit(request, &text, &grid, flags, out);
    }
    let runs = &grid.runs;
    let selected: Vec<usize> = match request.cell {
        Some(cell) => {
            check_cell(request, &text, runs.len(), cell)?;
            vec![cell]
        }
        None => (0..runs.len()).collect(),
    };
    // Held until the sweep ends: a second sweep on the same folder is refused before it reads
    // or touches anything. A dry run only reads; a cell's task shares the folder with the
    // other cells' tasks.
    let _lock = if request.dry_run || request.cell.is_some() {
        None
    } else {
        let lock = try_lock(&request.out, SWEEP_LOCK_FILE)?;
        Some(lock.ok_or_else(|| {
            bad_input(format!(
                "another sweep is running on {} (its {SWEEP_LOCK_FILE} is held): wait for it \
                 to end, or choose another --out",
                request.out.display()
            ))
        })?)
    };
    let statuses: Vec<RunStatus> = selected
        .iter()
        .map(|&i| status(&request.out.join(&runs[i].name), &runs[i].config))
        .collect::<Result<_>>()?;
    if request.dry_run {
        for (&i, status) in selected.iter().zip(&statuses) {
            write_json_line(
                out,
                &json!({"cell": i, "run": runs[i].name,
                        "status": format!("{status:?}").to_lowercase(),
                        "total_steps": runs[i].config.step_budget()}),
            )?;
        }
        return Ok(());
    }
    if request.cell.is_none() {
        // Only a sweep writes the copy, under the lock this one holds.
        remove_temporaries(&request.out, &[GRID_COPY_FILE])?;
        write_atomic(&request.out.join(GRID_COPY_FILE), &text).context("copying the grid")?;
    }
    let todo: Vec<usize> = selected
        .iter()
        .zip(&statuses)
        .filter(|(_, status)| **status != RunStatus::Finished)
        .map(|(&i, _)| i)
        .collect();
    let skipped = selected.len() - todo.len();
    let exe = std::env::current_exe().context("finding the siams binary")?;
    let build = build_id(&exe)?;
    let total: u64 = selected.iter().map(|&i| runs[i].config.step_budget()).sum();
    let bar = progress_bar(request.progress, total, 0, "grid steps");
    let stops = StopRequests::install();
    let children = Children::default();
    let next = AtomicUsize::new(0);
    let lines: Mutex<Vec<Value>> = Mutex::new(Vec::new());
    let (failed, interrupted) = (AtomicUsize::new(0), AtomicUsize::new(0));
    // A cell's task ends with its run's own error (and its exit status).
    let cell_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let stop = AtomicBool::new(false);
    let context = RunContext {
        exe: &exe,
        build: &build,
        eval: &grid.eval,
        device: request.device,
        stops,
        children: &children,
    };
    std::thread::scope(|scope| {
        // One bar for the grid: the steps every run's metrics report, polled; and a stop
        // request passed on to the children (again each time: one that started meanwhile
        // gets it too, and `siams train` takes it any number of times).
        scope.spawn(|| {
            while !stop.load(Ordering::Relaxed) {
                if stops.requested() {
                    children.stop_all();
                }
                let done: u64 = selected
                    .iter()
                    .map(|&i| {
                        let run = &runs[i];
                        latest_env_steps(&request.out.join(&run.name)).min(run.config.step_budget())
                    })
                    .sum();
                bar.set_position(done);
                std::thread::sleep(Duration::from_millis(200));
            }
        });
        let workers: Vec<_> = (0..request.jobs.min(todo.len()))
            .map(|_| {
                scope.spawn(|| {
                    while !stops.requested()
                        && let Some(&i) = todo.get(next.fetch_add(1, Ordering::SeqCst))
                    {
                        let run = &runs[i];
                        bar.set_message(run.name.clone());
                        let started = Instant::now();
                        let folder = request.out.join(&run.name);
                        let result = run_one(&context, &folder, run, request.cell.is_some());
                        let seconds = started.elapsed().as_secs_f64();
                        let line = match result {
                            Ok(()) => json!({"run": run.name, "status": "finished",
                                             "seconds": seconds}),
                            Err(e) if e.is::<Interrupted>() => {
                                interrupted.fetch_add(1, Ordering::SeqCst);
                                json!({"run": run.name, "status": "interrupted",
                                       "seconds": seconds, "error": format!("{e:#}")})
                            }
                            Err(e) => {
                                failed.fetch_add(1, Ordering::SeqCst);
                                let line = json!({"run": run.name, "status": "failed",
                                                  "seconds": seconds, "error": format!("{e:#}")});
                                if let Ok(mut cell_error) = cell_error.lock() {
                                    *cell_error = Some(e);
                                }
                                line
                            }
                        };
                        if let Ok(mut lines) = lines.lock() {
                            lines.push(line);
                        }
                    }
                })
            })
            .collect();
        for worker in workers {
            let _ = worker.join();
        }
        stop.store(true, Ordering::Relaxed);
    });
    bar.finish_and_clear();
    let lines = lines.into_inner().unwrap_or_default();
    for line in &lines {
        write_json_line(out, line)?;
    }
    let (failed, interrupted) = (
        failed.load(Ordering::SeqCst),
        interrupted.load(Ordering::SeqCst),
    );
    let not_started = todo.len() - lines.len();
    write_json_line(
        out,
        &json!({"runs": selected.len(), "finished": lines.len() - failed - interrupted,
                "skipped": skipped, "failed": failed,
                "interrupted": interrupted + not_started}),
    )?;
    if request.cell.is_some()
        && let Some(error) = cell_error.into_inner().ok().flatten()
    {
        return Err(error);
    }
    if failed > 0 {
        return Err(anyhow!(
            "{failed} of {} runs failed: see their train.log",
            todo.len()
        ));
    }
    if interrupted + not_started > 0 {
        return Err(anyhow::Error::new(Interrupted(format!(
            "stopped on request: {} of {} runs left to do; the same command goes on where \
             they stopped",
            interrupted + not_started,
            todo.len()
        ))));
    }
    Ok(())
}

/// The identity of a grid file's text, recorded at a Slurm submission: `fnv1a64:` and the
/// hash in hex.
pub fn grid_hash(text: &str) -> String {
    format!("fnv1a64:{:016x}", siams_train::fnv1a64(text.as_bytes()))
}

/// Refuses a `--cell` that the grid has not, and a grid whose text is not the one submitted.
fn check_cell(request: &SweepRequest, text: &str, cells: usize, cell: usize) -> Result<()> {
    if cell >= cells {
        return Err(bad_input(format!(
            "--cell {cell}: the grid has {cells} cells (0 to {})",
            cells - 1
        )));
    }
    if let Some(wanted) = &request.grid_hash {
        let found = grid_hash(text);
        if &found != wanted {
            return Err(bad_input(format!(
                "{} changed since the grid was submitted (it is {found} now, {wanted} then): \
                 restore it, or submit the changed grid again",
                request.grid.display()
            )));
        }
    }
    Ok(())
}

/// The running children of a sweep (`siams train`, `siams eval`), to pass a stop on to.
#[derive(Debug, Default)]
struct Children(Mutex<Vec<u32>>);

impl Children {
    fn add(&self, pid: u32) {
        if let Ok(mut pids) = self.0.lock() {
            pids.push(pid);
        }
    }

    fn remove(&self, pid: u32) {
        if let Ok(mut pids) = self.0.lock() {
            pids.retain(|&p| p != pid);
        }
    }

    /// Sends each a stop request (SIGTERM).
    fn stop_all(&self) {
        if let Ok(pids) = self.0.lock() {
            for &pid in pids.iter() {
                send_stop(pid);
            }
        }
    }
}

/// What every run of a sweep shares.
struct RunContext<'a> {
    /// The siams binary the children run.
    exe: &'a Path,
    /// Its identity ([`build_id`]).
    build: &'a str,
    /// How finished runs are evaluated.
    eval: &'a EvalSettings,
    /// Where the children train and evaluate.
    device: DeviceArg,
    /// Whether the sweep was asked to stop.
    stops: StopRequests,
    /// The children running now.
    children: &'a Children,
}

/// The identity of the build at `exe`: `fnv1a64:` and the hash of its bytes in hex.
fn build_id(exe: &Path) -> Result<String> {
    let bytes = fs::read(exe).with_context(|| format!("reading {}", exe.display()))?;
    Ok(format!("fnv1a64:{:016x}", siams_train::fnv1a64(&bytes)))
}

/// Trains (or resumes) and evaluates one run in `folder` with child processes of the
/// context's binary. It holds the folder's cell lock throughout, so no other sweep or array
/// task runs the cell meanwhile (a sweep waits for it; a `--cell` task is refused). The run's
/// status is read again under the folder's run lock, which a live `siams train` of an earlier
/// sweep holds: this waits for it to end first. Under the lock it removes the temporaries of
/// writes killed halfway (see [`remove_temporaries`]), saying so in `sweep.jsonl`.
fn run_one(context: &RunContext, folder: &Path, run: &PlannedRun, cell_task: bool) -> Result<()> {
    let _cell = match try_lock(folder, CELL_LOCK_FILE)? {
        Some(lock) => lock,
        None if cell_task => {
            return Err(bad_input(format!(
                "another sweep or array task is running the cell in {} (its {CELL_LOCK_FILE} \
                 is held)",
                folder.display()
            )));
        }
        None => lock_when_free(context, folder, CELL_LOCK_FILE, "another sweep's task")?,
    };
    let lock = match try_lock(folder, LOCK_FILE)? {
        Some(lock) => lock,
        None => lock_when_free(context, folder, LOCK_FILE, "the run")?,
    };
    // The lock keeps out every writer of these files but an evaluation that a killed sweep
    // left running: its write then fails, and this sweep evaluates the run again anyway.
    let removed = remove_temporaries(
        folder,
        &[
            CHECKPOINT_FILE,
            CONFIG_FILE,
            METRICS_FILE,
            SWEEP_CONFIG_FILE,
            EVAL_FILE,
            HOLDOUT_EVAL_FILE,
        ],
    )?;
    if !removed.is_empty() {
        log_record(folder, &json!({ "removed_temporaries": removed }))?;
    }
    let status = status(folder, &run.config)?;
    if status == RunStatus::Finished {
        return Ok(());
    }
    let config_path = folder.join(SWEEP_CONFIG_FILE);
    let mut train: Vec<String> = vec!["train".into(), "--quiet".into()];
    if status == RunStatus::Fresh {
        // What a start killed before its first checkpoint left behind is not a run; it is kept
        // aside, not removed.
        move_aside_leftovers(folder)?;
        write_json_atomic(&config_path, &run.config)?;
        train.extend(["--config".into(), config_path.display().to_string()]);
    } else {
        // To the grid's budget, which may have changed since the run started.
        train.extend([
            "--resume".into(),
            "--steps".into(),
            run.config.step_budget().to_string(),
        ]);
    }
    // `siams train` takes the lock itself; this sweep's own lock on `--out` keeps other
    // sweeps away meanwhile.
    drop(lock);
    train.extend(["--out".into(), folder.display().to_string()]);
    phase(context, folder, "train", &train)?;
    let checkpoint = folder.join(CHECKPOINT_FILE).display().to_string();
    for file in eval_files(&run.config) {
        let mut args: Vec<String> = vec![
            "eval".into(),
            "--checkpoint".into(),
            checkpoint.clone(),
            "--episodes".into(),
            context.eval.episodes.to_string(),
            "--seed".into(),
            context.eval.seed.to_string(),
            "--spec-seed".into(),
            context.eval.spec_seed.to_string(),
            "--out".into(),
            folder.join(file).display().to_string(),
        ];
        if file == HOLDOUT_EVAL_FILE {
            args.push("--holdout".into());
        }
        if context.eval.greedy {
            args.push("--greedy".into());
        }
        phase(context, folder, file, &args)?;
    }
    Ok(())
}

/// Waits until `folder/name`'s lock is free and takes it, saying once on stderr what it
/// waits for (`holder`); a stop request ends the wait with [`Interrupted`].
fn lock_when_free(
    context: &RunContext,
    folder: &Path,
    name: &str,
    holder: &str,
) -> Result<fs::File> {
    eprintln!(
        "siams sweep: waiting for {holder} in {} to end (another process holds its {name})",
        folder.display()
    );
    loop {
        if let Some(lock) = try_lock(folder, name)? {
            return Ok(lock);
        }
        if context.stops.requested() {
            return Err(anyhow::Error::new(Interrupted(format!(
                "stopped on request while waiting for {}'s {name}",
                folder.display()
            ))));
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Moves the files a fresh start replaces (metrics, configs, evaluations) into the run
/// folder's first free `stale-N` folder, and says so in `sweep.jsonl`; does nothing when
/// there are none.
fn move_aside_leftovers(folder: &Path) -> Result<()> {
    let leftovers: Vec<&str> = [
        METRICS_FILE,
        CONFIG_FILE,
        SWEEP_CONFIG_FILE,
        EVAL_FILE,
        HOLDOUT_EVAL_FILE,
    ]
    .into_iter()
    .filter(|f| folder.join(f).exists())
    .collect();
    if leftovers.is_empty() {
        return Ok(());
    }
    let aside = (1..)
        .map(|n| folder.join(format!("{STALE_FOLDER_PREFIX}{n}")))
        .find(|p| !p.exists())
        .context("no free stale folder name")?;
    fs::create_dir(&aside).with_context(|| format!("creating {}", aside.display()))?;
    for file in &leftovers {
        fs::rename(folder.join(file), aside.join(file))
            .with_context(|| format!("moving {} aside", folder.join(file).display()))?;
    }
    log_record(
        folder,
        &json!({"moved_aside": leftovers, "to": aside.file_name().map(|n| n.to_string_lossy())}),
    )
}

/// Appends `record` to the run's `sweep.jsonl` in one write, so a sweep killed while logging
/// leaves no half line for the next record to run on from.
fn log_record(folder: &Path, record: &Value) -> Result<()> {
    let mut log = fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(folder.join(SWEEP_LOG_FILE))
        .context("opening sweep.jsonl")?;
    let mut line = serde_json::to_vec(record)?;
    line.push(b'\n');
    log.write_all(&line).context("writing sweep.jsonl")
}

/// Runs the context's binary with `args` (and `--device` unless it is the CPU) with its
/// output appended to the run's `train.log`, single-threaded, and logs the phase's start and
/// end to `sweep.jsonl`. A child that stopped on request (status 75, or ended by the signal
/// this sweep passed on) is [`Interrupted`], any other failure an error.
fn phase(context: &RunContext, folder: &Path, what: &str, args: &[String]) -> Result<()> {
    if context.stops.requested() {
        return Err(anyhow::Error::new(Interrupted(format!(
            "stopped on request before {what} began"
        ))));
    }
    let log = fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(folder.join(TRAIN_LOG_FILE))
        .context("opening train.log")?;
    log_record(
        folder,
        &json!({"phase": what, "start": true, "env_steps": checkpoint_env_steps(folder),
                "build": context.build}),
    )?;
    let started = Instant::now();
    let mut command = Command::new(context.exe);
    command.args(args);
    if context.device != DeviceArg::Cpu {
        command.args(["--device", context.device.name()]);
    }
    let mut child = command
        .env("RAYON_NUM_THREADS", "1")
        .stdin(Stdio::null())
        .stdout(log.try_clone()?)
        .stderr(log)
        .spawn()
        .with_context(|| format!("starting {}", context.exe.display()))?;
    context.children.add(child.id());
    let status = child.wait();
    context.children.remove(child.id());
    let status = status.with_context(|| format!("waiting for {what}"))?;
    let interrupted = status.code() == Some(i32::from(EXIT_INTERRUPTED))
        || (status.code().is_none() && context.stops.requested());
    let seconds = started.elapsed().as_secs_f64();
    log_record(
        folder,
        &json!({"phase": what, "seconds": seconds, "ok": status.success(),
                "interrupted": interrupted, "env_steps": latest_env_steps(folder)}),
    )?;
    if interrupted {
        return Err(anyhow::Error::new(Interrupted(format!(
            "{what} stopped on request ({status}); the same sweep goes on from there"
        ))));
    }
    if !status.success() {
        return Err(anyhow!("{what} exited with {status}"));
    }
    Ok(())
}

/// The env steps of the run's checkpoint, where a phase starts from (0 without one, or with
/// one that does not read: the phase then says what is wrong with it). Regression: the start
/// was read from the metrics, whose lines after the checkpoint a resumed run drops, so a
/// resume was logged as starting up to a checkpoint period later than it did.
fn checkpoint_env_steps(folder: &Path) -> u64 {
    fs::read(folder.join(CHECKPOINT_FILE))
        .ok()
        .and_then(|bytes| siams_train::checkpoint_progress(&bytes).ok())
        .map_or(0, |(_, env_steps)| env_steps)
}

/// The env steps of the last complete line of a run's metrics (0 without one).
pub fn latest_env_steps(folder: &Path) -> u64 {
    last_metrics(folder)
        .and_then(|m| m["env_steps"].as_u64())
        .unwrap_or(0)
}

/// The last line of a run's metrics that reads as an update's (from the file's last 8 KiB; a
/// line being written is skipped).
fn last_metrics(folder: &Path) -> Option<Value> {
    let tail = file_tail(&folder.join(METRICS_FILE), 8192)?;
    tail.lines()
        .rev()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .find(|m| m["env_steps"].is_u64())
}

/// The last `bytes` bytes of the file at `path`, as text (invalid UTF-8 replaced: the cut may
/// fall inside a character); `None` when it does not read.
fn file_tail(path: &Path, bytes: u64) -> Option<String> {
    let mut file = fs::File::open(path).ok()?;
    let len = file.metadata().map_or(0, |m| m.len());
    file.seek(SeekFrom::Start(len.saturating_sub(bytes))).ok()?;
    let mut tail = Vec::new();
    file.read_to_end(&mut tail).ok()?;
    Some(String::from_utf8_lossy(&tail).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GRID: &str = r#"
[base]
obs = "state"
total_steps = 128
ppo = { envs = 2, steps = 32, epochs = 1, minibatch_size = 32 }

[grid]
method = ["siams", "naive"]
seed = [1, 2]

[eval]
episodes = 2
"#;

    #[test]
    fn a_grid_plans_every_combination_in_file_order() {
        let Grid { runs, eval, .. } = plan(GRID, false).unwrap();
        let names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "method-siams_seed-1",
                "method-siams_seed-2",
                "method-naive_seed-1",
                "method-naive_seed-2"
            ]
        );
        assert_eq!(eval.episodes, 2);
        assert_eq!(runs[3].config.seed, 2);
        assert_eq!(runs[3].config.method, siams_policy::Method::Naive);
        assert_eq!(runs[0].config.threads, 1, "single-threaded by default");
        assert_eq!(runs[0].config.ppo.envs, 2);
        // Dotted keys reach into the tables, keeping the base's other fields.
        let nested =
            format!("{GRID}\n").replace("seed = [1, 2]", "seed = [1, 2]\n\"ppo.lr\" = [0.001]");
        let runs = plan(&nested, false).unwrap().runs;
        assert_eq!(runs[0].name, "method-siams_seed-1_ppo.lr-0.001");
        assert_eq!((runs[0].config.ppo.lr, runs[0].config.ppo.envs), (0.001, 2));
        assert!(plan(&GRID.replace("seed = [1, 2]", "\"obs.x\" = [1]"), false).is_err());
    }

    #[test]
    fn a_resumable_plan_gives_runs_their_test_period_unless_the_grid_sets_one() {
        let period = |text: &str, resumable| {
            plan(text, resumable).unwrap().runs[0]
                .config
                .fresh_episodes_every
        };
        assert_eq!(period(GRID, false), 0);
        assert_eq!(period(GRID, true), 25, "test.every_updates' default");
        let tested = GRID.replace("[grid]", "test = { every_updates = 7 }\n[grid]");
        assert_eq!(period(&tested, true), 7);
        // Told otherwise, in [base] or as an axis, even to 0.
        let set = GRID.replace("[grid]", "fresh_episodes_every = 0\n[grid]");
        assert_eq!(period(&set, true), 0);
        let axis = GRID.replace("seed = [1, 2]", "seed = [1, 2]\nfresh_episodes_every = [3]");
        assert_eq!(period(&axis, true), 3);
        // [slurm] is read, and checked like the other tables.
        let slurm = format!("{GRID}\n[slurm]\ncpus = 2\ntime = \"1:00:00\"\n");
        assert_eq!(plan(&slurm, false).unwrap().slurm.cpus, Some(2));
        let typo = format!("{GRID}\n[slurm]\ncpu = 2\n");
        assert!(
            plan(&typo, false)
                .unwrap_err()
                .to_string()
                .contains("unknown field `cpu`")
        );
    }

    #[test]
    fn bad_grids_say_what_is_wrong() {
        let err = |text: &str| plan(text, false).unwrap_err().to_string();
        assert!(err("[grid]\nmethod = [\"siams\", \"banana\"]").contains("banana"));
        assert!(err("[grid]\nseed = []").contains("no values"));
        assert!(err("[grid]\nseed = 3").contains("list"));
        assert!(err("[gird]\nseed = [1]").contains("unknown section"));
        assert!(err("[base]\nobs = \"features\"").contains("was removed"));
        assert!(err("[eval]\nepisodes = 0").contains("eval.episodes"));
        // A misspelt field is named by its path in the run's config, from [base] or [grid].
        let base = err("[base]\n[base.ppo]\nepoch = 2");
        assert!(
            base.contains("the grid's run run: at ppo.epoch: unknown field"),
            "{base}"
        );
        let axis = err("[grid]\n\"test.every_update\" = [1]");
        assert!(
            axis.contains("at test.every_update: unknown field"),
            "{axis}"
        );
        let eval = err("[eval]\nepisode = 2");
        assert!(
            eval.contains("[eval]") && eval.contains("unknown field `episode`"),
            "{eval}"
        );
        // Regressions: both passed planning (the first failed each run after training, the
        // second panicked adding up the grid's steps).
        assert!(err("[eval]\nepisodes = 1000000").contains("eval.episodes"));
        assert!(
            err("[base]\ntotal_steps = 9_000_000_000_000_000_000\n[grid]\nseed = [1, 2, 3]")
                .contains("2^64")
        );
        let shared = err("[grid]\nseed = [1, 2, 1]");
        assert!(
            shared.contains("cells 1 and 3 would share the folder seed-1"),
            "{shared}"
        );
        assert!(err("[grid]\na = [1,2,3,4,5,6,7,8,9,10]\nb = [1,2,3,4,5,6,7,8,9,10]\nc = [1,2,3,4,5,6,7,8,9,10]\nd = [1,2,3,4,5,6,7,8,9,10]\ne = [1, 2]").contains("more than"));
    }
}
