//! `siams table --runs DIR`: the paper's Tables 1 and 2 over run folders.
//!
//! Rows group runs by every config field that differs between runs of one scenario, seeds
//! aside (so a FiLM-layer ablation or a curriculum is a row of its own); columns are the
//! scenarios, each with the success on specs from the training distribution (`eval.json`)
//! and on held-out specs (`eval-holdout.json`). A cell is the mean ± sample std over seeds
//! with n, compared with the same cell of its SIAMS row by two tests, since the paper's
//! "t-test" does not say which (its stars do not follow from a test over its 3 seeds):
//!
//! - stars (`*` p < .05, `**` p < .005): Welch's t-test over the seeds' success rates
//!   ([`welch_t_test`]);
//! - double daggers (`‡` p < .05, `‡‡` p < .005): Welch's t-test over the pooled episodes, each
//!   evaluation episode of every seed and task a 0/1 success ([`pooled_episode_test`]).
//!
//! The SIAMS row of a row is the one with the same values except method `siams`, curriculum
//! `symbol` and the scenario's default FiLM layers.
//!
//! A cell never mixes evaluated and unevaluated runs: it is refused, naming the runs without
//! the file. A cell with no evaluated run shows the latest curriculum test instead, marked †.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::Serialize;
use serde_json::{Value, json};
use siams_env::{ObsMode, Scenario};
use siams_policy::{FilmLayers, MlpConfig};
use siams_report::{SuccessCounts, Summary, pooled_episode_test, stars, welch_t_test};
use siams_train::{EvalRegion, EvalReport, TrainConfig};

use crate::output::{bad_input, warn};
use crate::train::{CHECKPOINT_FILE, CONFIG_FILE, EVAL_FILE, HOLDOUT_EVAL_FILE, METRICS_FILE};

/// Config fields that never make a row: the seed (cells are over seeds), the scenario (the
/// columns) and how many threads stepped the environments (results do not depend on it).
const NOT_ROW_KEYS: [&str; 3] = ["seed", "scenario", "threads"];

/// One run folder, as the tables and figures read it.
#[derive(Clone, Debug)]
pub struct RunFolder {
    /// The folder.
    pub path: PathBuf,
    /// Its training config, as `siams train` wrote it.
    pub config: TrainConfig,
    /// The config flattened to `field.path → value`, FiLM layers resolved to the scenario's
    /// default where unset.
    pub fields: BTreeMap<String, Value>,
    /// The evaluation on training-distribution specs, if done.
    pub eval: Option<EvalReport>,
    /// The evaluation on held-out specs, if done.
    pub holdout: Option<EvalReport>,
    /// Every curriculum test the metrics hold, oldest first.
    pub tests: Vec<TestPoint>,
}

impl RunFolder {
    /// The latest curriculum test's mean success, if any ran.
    pub fn latest_test(&self) -> Option<f64> {
        self.tests.last().map(|t| t.mean_success)
    }
}

/// One curriculum test of a run, as its metrics log it.
#[derive(Clone, Debug, PartialEq)]
pub struct TestPoint {
    /// Environment steps done when it ran.
    pub env_steps: u64,
    /// The mean success over the tested tasks.
    pub mean_success: f64,
    /// Each tested task: its formula, level and success.
    pub tasks: Vec<(String, usize, f64)>,
}

/// Reads every run folder under `dir` (a folder with `config.json`, at any depth); folders
/// whose files do not read are named on stderr and skipped.
pub fn read_runs(dir: &Path) -> Result<Vec<RunFolder>> {
    if !dir.is_dir() {
        return Err(bad_input(format!("{} is not a folder", dir.display())));
    }
    let mut folders = Vec::new();
    find_run_folders(dir, &mut folders, 0);
    folders.sort();
    let mut runs: Vec<RunFolder> = Vec::new();
    let mut curricula = BTreeMap::new();
    for folder in folders {
        match read_run(&folder, &mut curricula) {
            // Regression: a copy of a run folder (`method-siams.bak`) counted as a second seed.
            // A run is its resolved config, whatever its folder is called.
            Ok(run) => match runs.iter().find(|r| r.config == run.config) {
                Some(first) => warn(&format!(
                    "skipping {}: the same run as {} (the same resolved config)",
                    folder.display(),
                    first.path.display()
                )),
                None => runs.push(run),
            },
            Err(e) => warn(&format!("skipping {}: {e:#}", folder.display())),
        }
    }
    if runs.is_empty() {
        return Err(bad_input(format!(
            "{} holds no run that reads (a run folder has {CONFIG_FILE}, at most 4 folders \
             down)",
            dir.display()
        )));
    }
    Ok(runs)
}

fn find_run_folders(dir: &Path, out: &mut Vec<PathBuf>, depth: usize) {
    if dir.join(CONFIG_FILE).exists() {
        out.push(dir.to_path_buf());
        return;
    }
    // Regression: a run's files without its config were skipped without a word.
    let orphans: Vec<&str> = [EVAL_FILE, HOLDOUT_EVAL_FILE, METRICS_FILE, CHECKPOINT_FILE]
        .into_iter()
        .filter(|f| dir.join(f).exists())
        .collect();
    if !orphans.is_empty() {
        warn(&format!(
            "skipping {}: it holds {} but no {CONFIG_FILE}",
            dir.display(),
            orphans.join(", ")
        ));
    }
    if depth >= 4 {
        return;
    }
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        if entry.file_type().is_ok_and(|t| t.is_dir()) {
            find_run_folders(&entry.path(), out, depth + 1);
        }
    }
}

/// The run in `folder`, its config resolved; `curricula` caches each scenario's curriculum
/// tasks, which its evaluations must be over.
fn read_run(
    folder: &Path,
    curricula: &mut BTreeMap<Scenario, BTreeSet<String>>,
) -> Result<RunFolder> {
    let config: TrainConfig =
        siams_train::json::from_str(&fs::read_to_string(folder.join(CONFIG_FILE))?)
            .context("config.json is not a training config")?;
    let config = config.resolved();
    let tasks = match curricula.entry(config.scenario) {
        std::collections::btree_map::Entry::Occupied(e) => e.into_mut(),
        std::collections::btree_map::Entry::Vacant(e) => {
            e.insert(curriculum_task_names(config.scenario)?)
        }
    };
    let read_eval = |file: &str, region: EvalRegion| -> Result<Option<EvalReport>> {
        match fs::read_to_string(folder.join(file)) {
            Ok(text) => {
                let report: EvalReport =
                    siams_train::json::from_str(&text).with_context(|| file.to_owned())?;
                check_rates(&report).with_context(|| file.to_owned())?;
                check_eval_is_the_runs(&report, &config, region, tasks)
                    .with_context(|| file.to_owned())?;
                Ok(Some(report))
            }
            Err(_) => Ok(None),
        }
    };
    let fields = row_fields(&config)?;
    let tests = read_tests(&folder.join(METRICS_FILE))?;
    Ok(RunFolder {
        path: folder.to_path_buf(),
        eval: read_eval(EVAL_FILE, EvalRegion::Training)?,
        holdout: read_eval(HOLDOUT_EVAL_FILE, EvalRegion::Holdout)?,
        tests,
        fields,
        config,
    })
}

/// Every curriculum task of `scenario`, as evaluations name them.
fn curriculum_task_names(scenario: Scenario) -> Result<BTreeSet<String>> {
    let mut store = siams_ltl::Store::new();
    let curriculum = scenario
        .curriculum(&mut store)
        .map_err(|e| anyhow::anyhow!("the {scenario} curriculum: {e}"))?;
    Ok((1..=curriculum.max_level())
        .flat_map(|level| curriculum.tasks(level))
        .map(|task| store.display(task.formula).to_string())
        .collect())
}

/// Regression: an `eval.json` holding a held-out evaluation, another scenario's, or a
/// hand-made `{"tasks": [], "mean_success": 0.97}` went into the table. An evaluation counts
/// for its run when its specs came from `region` and it ran every curriculum task of the
/// run's scenario (`tasks`), each once.
fn check_eval_is_the_runs(
    report: &EvalReport,
    config: &TrainConfig,
    region: EvalRegion,
    tasks: &BTreeSet<String>,
) -> Result<()> {
    if report.region != region {
        return Err(anyhow::anyhow!(
            "it holds an evaluation on {:?} specs, where this file holds the {:?} one",
            report.region,
            region
        ));
    }
    let named: BTreeSet<&str> = report.tasks.iter().map(|t| t.task.as_str()).collect();
    let foreign = named.iter().find(|t| !tasks.contains(**t));
    if let Some(task) = foreign {
        return Err(anyhow::anyhow!(
            "its task `{task}` is not one of the {} curriculum's, so it is not this run's \
             evaluation",
            config.scenario
        ));
    }
    if named.len() != report.tasks.len() || named.len() != tasks.len() {
        return Err(anyhow::anyhow!(
            "it evaluates {} tasks ({} distinct), not each of the {} curriculum's {} once",
            report.tasks.len(),
            named.len(),
            config.scenario,
            tasks.len()
        ));
    }
    Ok(())
}

/// The `film_layers` row value of runs on their scenario's default FiLM layers.
const DEFAULT_FILM: &str = "default";

/// The `film_layers` field as rows read it: [`DEFAULT_FILM`] where the run modulates its
/// scenario's default layers (set or unset), else the layers it names. The defaults differ by
/// scenario (nav: last, arm: all), so the resolved names would split one method's row across
/// scenarios and put the arm's last-layer ablation beside the navigation's default.
fn film_layers_field(config: &TrainConfig) -> Value {
    let default = FilmLayers::last(config.scenario.film_last_layers());
    match config.film_layers {
        Some(layers) if layers != default => serde_json::to_value(layers).unwrap_or(Value::Null),
        _ => json!(DEFAULT_FILM),
    }
}

/// The `state_encoder` field as rows read it: a `state` run's hidden widths, the default
/// (`[64, 64]`) written out, so that a row says what its encoder was; null for pixels (the
/// paper's CNN).
fn state_encoder_field(config: &TrainConfig) -> Value {
    match config.obs {
        ObsMode::State => json!(
            config
                .state_encoder
                .clone()
                .unwrap_or_else(|| MlpConfig::default().hidden)
        ),
        ObsMode::Pixels => Value::Null,
    }
}

/// A run's config as `a.b.c → leaf` fields, with `film_layers` and `state_encoder` as rows
/// read them.
fn row_fields(config: &TrainConfig) -> Result<BTreeMap<String, Value>> {
    let mut value = serde_json::to_value(config)?;
    value["film_layers"] = film_layers_field(config);
    value["state_encoder"] = state_encoder_field(config);
    let mut fields = BTreeMap::new();
    flatten("", &value, &mut fields);
    Ok(fields)
}

/// An evaluation's success rates are rates (in [0, 1]), and its mean is their mean.
/// Regression: a `mean_success` of 5.0 made a table.
fn check_rates(report: &EvalReport) -> Result<()> {
    let rate = |what: &str, value: f32| {
        if (0.0..=1.0).contains(&value) {
            Ok(())
        } else {
            Err(anyhow::anyhow!(
                "{what} {value} is not a success rate in [0, 1]"
            ))
        }
    };
    rate("mean_success", report.mean_success)?;
    for task in &report.tasks {
        rate(
            &format!("the success_rate of `{}`", task.task),
            task.success_rate,
        )?;
        // The pooled-episode test counts successes: a rate must be k / episodes.
        let successes = f64::from(task.success_rate) * task.episodes as f64;
        if (successes - successes.round()).abs() > 0.01 {
            return Err(anyhow::anyhow!(
                "the success_rate {} of `{}` is not a whole number of successes out of {} \
                 episodes",
                task.success_rate,
                task.task,
                task.episodes
            ));
        }
    }
    if !report.tasks.is_empty() {
        let mean = report
            .tasks
            .iter()
            .map(|t| f64::from(t.success_rate))
            .sum::<f64>()
            / report.tasks.len() as f64;
        if (mean - f64::from(report.mean_success)).abs() > 1e-3 {
            return Err(anyhow::anyhow!(
                "mean_success {} is not the mean of its tasks' success rates ({mean:.6})",
                report.mean_success
            ));
        }
    }
    Ok(())
}

/// `value` as `a.b.c → leaf` entries.
fn flatten(prefix: &str, value: &Value, out: &mut BTreeMap<String, Value>) {
    match value {
        Value::Object(map) if !map.is_empty() => {
            for (k, v) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        }
        leaf => {
            out.insert(prefix.to_owned(), leaf.clone());
        }
    }
}

/// The curriculum tests of a metrics file: the lines with `tests`.
fn read_tests(path: &Path) -> Result<Vec<TestPoint>> {
    let Ok(file) = fs::File::open(path) else {
        return Ok(Vec::new());
    };
    let mut tests = Vec::new();
    for line in BufReader::new(file).lines() {
        let Ok(v) = serde_json::from_str::<Value>(&line?) else {
            continue; // a line cut short by an interrupted run
        };
        let (Some(tasks), Some(env_steps)) = (v["tests"].as_array(), v["env_steps"].as_u64())
        else {
            continue;
        };
        let tasks: Vec<(String, usize, f64)> = tasks
            .iter()
            .filter_map(|t| {
                Some((
                    t["task"].as_str()?.to_owned(),
                    usize::try_from(t["level"].as_u64()?).ok()?,
                    t["success"].as_f64()?,
                ))
            })
            .collect();
        let mean_success = if tasks.is_empty() {
            0.0
        } else {
            tasks.iter().map(|t| t.2).sum::<f64>() / tasks.len() as f64
        };
        tests.push(TestPoint {
            env_steps,
            mean_success,
            tasks,
        });
    }
    Ok(tests)
}

/// The fields that tell rows apart: those that differ between runs of one scenario.
pub fn row_keys(runs: &[RunFolder]) -> Vec<String> {
    let mut keys = BTreeSet::new();
    let mut by_scenario: BTreeMap<Scenario, Vec<&RunFolder>> = BTreeMap::new();
    for run in runs {
        by_scenario
            .entry(run.config.scenario)
            .or_default()
            .push(run);
    }
    for group in by_scenario.values() {
        let all: BTreeSet<&String> = group.iter().flat_map(|r| r.fields.keys()).collect();
        for key in all {
            if NOT_ROW_KEYS.contains(&key.as_str()) {
                continue;
            }
            let values: BTreeSet<String> = group
                .iter()
                .map(|r| r.fields.get(key).map_or("null".into(), Value::to_string))
                .collect();
            if values.len() > 1 {
                keys.insert(key.clone());
            }
        }
    }
    // The paper's order first, then the rest.
    let mut ordered: Vec<String> = ["method", "curriculum", "film_layers", "obs"]
        .into_iter()
        .filter(|k| keys.remove(*k))
        .map(str::to_owned)
        .collect();
    ordered.extend(keys);
    if ordered.is_empty() {
        ordered.push("method".into());
    }
    ordered
}

/// A row's label: its key values joined by ` · ` (strings bare).
pub fn row_label(keys: &[String], fields: &BTreeMap<String, Value>) -> String {
    keys.iter()
        .map(|k| key_text(fields.get(k)))
        .collect::<Vec<_>>()
        .join(" · ")
}

/// A row key's value as text: strings bare, anything else as JSON, `–` when absent.
fn key_text(value: Option<&Value>) -> String {
    match value {
        Some(Value::String(s)) => s.clone(),
        Some(v) => v.to_string(),
        None => "–".into(),
    }
}

/// Which evaluation a column reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Specs {
    /// Specs from the training distribution (`eval.json`).
    Training,
    /// Specs inside the held-out region (`eval-holdout.json`).
    Holdout,
}

/// One cell: the runs' success, summarised over seeds.
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    /// Mean success over the runs.
    pub mean: f64,
    /// Sample standard deviation (0 for one run).
    pub std: f64,
    /// Number of runs.
    pub n: usize,
    /// `eval` (from the evaluation files) or `test` (the latest curriculum test: no run of
    /// the cell is evaluated yet).
    pub source: &'static str,
    /// Welch's two-sided p over the seeds' success rates against the row's SIAMS row, when
    /// both have two runs or more.
    pub p_welch_seeds: Option<f64>,
    /// Stars for `p_welch_seeds` (`*` p < .05, `**` p < .005).
    pub stars: &'static str,
    /// The cell's evaluation episodes and successes, pooled over its runs and tasks (`null`
    /// for a curriculum-test cell, or when the evaluations list no task).
    pub pooled_episodes: Option<SuccessCounts>,
    /// The two-sided p of Welch's t-test over the pooled 0/1 episode outcomes against the
    /// row's SIAMS row, when both have two episodes or more.
    pub p_pooled_episodes: Option<f64>,
    /// Double daggers for `p_pooled_episodes` (`‡` p < .05, `‡‡` p < .005).
    pub pooled_marks: &'static str,
    /// The run folders.
    pub runs: Vec<String>,
    /// Each run's success, in `runs` order.
    pub values: Vec<f64>,
}

/// How fast a row's runs finished the curriculum: the environment steps at the first test
/// that covered every level and passed (the symbol curriculum's last level, the anti
/// curriculum's level 1, any passing test without a curriculum).
#[derive(Clone, Debug, Serialize)]
pub struct Completion {
    /// Runs that finished.
    pub finished: usize,
    /// Runs in the cell.
    pub runs: usize,
    /// Mean steps over the runs that finished (`null` when none did).
    pub mean_steps: Option<f64>,
    /// Their sample std.
    pub std_steps: Option<f64>,
}

/// One row: its key values and its cells by scenario and specs.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// The values of the row keys.
    pub keys: BTreeMap<String, Value>,
    /// The cells.
    pub cells: BTreeMap<String, BTreeMap<Specs, Cell>>,
    /// Per scenario: how fast the runs finished the curriculum.
    pub completion: BTreeMap<String, Completion>,
}

/// The environment steps at which `run` finished its curriculum, if it did.
pub fn completed_at(run: &RunFolder) -> Option<u64> {
    let max_level = run.config.scenario.max_level();
    let threshold = f64::from(run.config.test.threshold);
    run.tests
        .iter()
        .find(|t| {
            (1..=max_level).all(|level| t.tasks.iter().any(|task| task.1 == level))
                && t.mean_success > threshold
        })
        .map(|t| t.env_steps)
}

fn completion_of(runs: &[&RunFolder]) -> Completion {
    let steps: Vec<f64> = runs
        .iter()
        .filter_map(|r| completed_at(r))
        .map(|s| s as f64)
        .collect();
    let summary = Summary::of(&steps).ok();
    Completion {
        finished: steps.len(),
        runs: runs.len(),
        mean_steps: summary.map(|s| s.mean),
        std_steps: summary.map(|s| s.std),
    }
}

/// The table: its row keys and rows, in order.
#[derive(Clone, Debug, Serialize)]
pub struct Table {
    /// The fields that tell rows apart.
    pub row_keys: Vec<String>,
    /// The scenarios present, in the paper's order.
    pub scenarios: Vec<Scenario>,
    /// The rows.
    pub rows: Vec<Row>,
}

/// Builds the table; a cell mixing evaluated and unevaluated runs is an error naming them.
pub fn tabulate(runs: &[RunFolder]) -> Result<Table> {
    let keys = row_keys(runs);
    let key_of = |run: &RunFolder| -> Vec<String> {
        keys.iter()
            .map(|k| run.fields.get(k).map_or("null".into(), Value::to_string))
            .collect()
    };
    let scenarios: Vec<Scenario> = Scenario::ALL
        .into_iter()
        .filter(|s| runs.iter().any(|r| r.config.scenario == *s))
        .collect();
    let mut groups: BTreeMap<Vec<String>, Vec<&RunFolder>> = BTreeMap::new();
    for run in runs {
        groups.entry(key_of(run)).or_default().push(run);
    }
    let mut rows = Vec::new();
    for members in groups.values() {
        let mut cells = BTreeMap::new();
        let mut completion = BTreeMap::new();
        for scenario in &scenarios {
            let runs: Vec<&RunFolder> = members
                .iter()
                .copied()
                .filter(|r| r.config.scenario == *scenario)
                .collect();
            if runs.is_empty() {
                continue;
            }
            let mut by_specs = BTreeMap::new();
            for specs in [Specs::Training, Specs::Holdout] {
                if let Some(cell) = cell_of(&runs, specs)? {
                    by_specs.insert(specs, cell);
                }
            }
            cells.insert(scenario.name().to_owned(), by_specs);
            completion.insert(scenario.name().to_owned(), completion_of(&runs));
        }
        let first = members[0];
        rows.push(Row {
            keys: keys
                .iter()
                .map(|k| {
                    (
                        k.clone(),
                        first.fields.get(k).cloned().unwrap_or(Value::Null),
                    )
                })
                .collect(),
            cells,
            completion,
        });
    }
    add_significance(&mut rows);
    rows.sort_by_key(row_order);
    Ok(Table {
        row_keys: keys,
        scenarios,
        rows,
    })
}

/// The paper's row order: SIAMS, CARE, Naive, Soft-Module; the symbol curriculum first; then
/// by state encoder (the default first) and FiLM placement (default, last, last two, all).
fn row_order(row: &Row) -> (usize, usize, Vec<u64>, usize, String) {
    let method = ["siams", "care", "naive", "soft_module"];
    let curriculum = ["symbol", "anti", "none"];
    let film = [DEFAULT_FILM, "last", "last_two", "all"];
    let rank = |key: &str, order: &[&str]| {
        row.keys
            .get(key)
            .and_then(Value::as_str)
            .and_then(|v| order.iter().position(|o| *o == v))
            .unwrap_or(order.len())
    };
    // An encoder's rows together, the default (fewer layers) first.
    let encoder = row
        .keys
        .get("state_encoder")
        .and_then(Value::as_array)
        .map(|widths| {
            let mut key = vec![widths.len() as u64];
            key.extend(widths.iter().filter_map(Value::as_u64));
            key
        })
        .unwrap_or_default();
    (
        rank("method", &method),
        rank("curriculum", &curriculum),
        encoder,
        rank("film_layers", &film),
        serde_json::to_string(&row.keys).unwrap_or_default(),
    )
}

/// The cell of `runs` (one row, one scenario) for `specs`; `None` when no run has anything
/// to show there.
fn cell_of(runs: &[&RunFolder], specs: Specs) -> Result<Option<Cell>> {
    fn report(r: &RunFolder, specs: Specs) -> Option<&EvalReport> {
        match specs {
            Specs::Training => r.eval.as_ref(),
            Specs::Holdout => r.holdout.as_ref(),
        }
    }
    let evaluated: Vec<&&RunFolder> = runs.iter().filter(|r| report(r, specs).is_some()).collect();
    let (values, source, names): (Vec<f64>, &'static str, Vec<String>) = if evaluated.len()
        == runs.len()
    {
        (
            runs.iter()
                .filter_map(|r| report(r, specs).map(|e| f64::from(e.mean_success)))
                .collect(),
            "eval",
            runs.iter().map(|r| r.path.display().to_string()).collect(),
        )
    } else if evaluated.is_empty() {
        if specs == Specs::Holdout {
            return Ok(None);
        }
        let tested: Vec<&&RunFolder> = runs.iter().filter(|r| r.latest_test().is_some()).collect();
        if tested.is_empty() {
            return Ok(None);
        }
        (
            tested.iter().filter_map(|r| r.latest_test()).collect(),
            "test",
            tested
                .iter()
                .map(|r| r.path.display().to_string())
                .collect(),
        )
    } else {
        let file = match specs {
            Specs::Training => EVAL_FILE,
            Specs::Holdout => HOLDOUT_EVAL_FILE,
        };
        let missing: Vec<String> = runs
            .iter()
            .filter(|r| report(r, specs).is_none())
            .map(|r| r.path.display().to_string())
            .collect();
        return Err(bad_input(format!(
            "a cell would mix runs with and without {file}; missing in: {}",
            missing.join(", ")
        )));
    };
    let summary = Summary::of(&values).map_err(|e| anyhow::anyhow!("{e}"))?;
    let pooled_episodes = if source == "eval" {
        pooled_counts(runs.iter().filter_map(|r| report(r, specs)))
    } else {
        None
    };
    Ok(Some(Cell {
        mean: summary.mean,
        std: summary.std,
        n: summary.n,
        source,
        p_welch_seeds: None,
        stars: "",
        pooled_episodes,
        p_pooled_episodes: None,
        pooled_marks: "",
        runs: names,
        values,
    }))
}

/// The episodes and successes of `reports`, summed over their tasks (successes
/// `round(success_rate · episodes)`, whole by [`check_rates`]); `None` when they ran none.
fn pooled_counts<'a>(reports: impl Iterator<Item = &'a EvalReport>) -> Option<SuccessCounts> {
    let mut counts = SuccessCounts::default();
    for task in reports.flat_map(|r| &r.tasks) {
        let episodes = task.episodes as u64;
        counts.episodes += episodes;
        counts.successes += (f64::from(task.success_rate) * episodes as f64).round() as u64;
    }
    (counts.episodes > 0).then_some(counts)
}

/// Marks for the pooled-episode test's p, distinct from the seeds' stars: `"‡‡"` for
/// p < 0.005, `"‡"` for p < 0.05, `""` otherwise.
fn pooled_marks(p: f64) -> &'static str {
    match stars(p) {
        "**" => "‡‡",
        "*" => "‡",
        _ => "",
    }
}

/// Compares every cell with the same cell of its row's SIAMS row (method siams, curriculum
/// symbol, the scenario's default FiLM layers, the rest as the row's): stars by Welch's t-test
/// over the seeds' success rates, double daggers by Welch's t-test over the pooled episodes.
fn add_significance(rows: &mut [Row]) {
    let snapshot: Vec<Row> = rows.to_vec();
    for row in rows.iter_mut() {
        let mut wanted = row.keys.clone();
        for (key, value) in [
            ("method", json!("siams")),
            ("curriculum", json!("symbol")),
            ("film_layers", json!(DEFAULT_FILM)),
        ] {
            if wanted.contains_key(key) {
                wanted.insert(key.into(), value);
            }
        }
        if wanted == row.keys {
            continue; // the SIAMS row itself
        }
        let Some(reference) = snapshot.iter().find(|r| r.keys == wanted) else {
            continue;
        };
        for (scenario, cells) in row.cells.iter_mut() {
            for (specs, cell) in cells.iter_mut() {
                let Some(other) = reference.cells.get(scenario).and_then(|c| c.get(specs)) else {
                    continue;
                };
                if let Ok(test) = welch_t_test(&cell.values, &other.values) {
                    cell.p_welch_seeds = Some(test.p_two_sided);
                    cell.stars = stars(test.p_two_sided);
                }
                if let (Some(mine), Some(theirs)) = (cell.pooled_episodes, other.pooled_episodes)
                    && let Ok(test) = pooled_episode_test(mine, theirs)
                {
                    cell.p_pooled_episodes = Some(test.p_two_sided);
                    cell.pooled_marks = pooled_marks(test.p_two_sided);
                }
            }
        }
    }
}

/// A Markdown table's header row and its rule.
fn markdown_header(header: &[String]) -> String {
    format!(
        "| {} |\n|{}\n",
        header.join(" | "),
        "---|".repeat(header.len())
    )
}

/// The cells of `row`'s keys (method, and whatever else tells the rows apart).
fn key_cells(table: &Table, row: &Row) -> Vec<String> {
    table
        .row_keys
        .iter()
        .map(|k| key_text(row.keys.get(k)))
        .collect()
}

/// The table as Markdown: one column per key, then per scenario its training-specs and
/// held-out-specs cells.
pub fn markdown(table: &Table) -> String {
    let mut header: Vec<String> = table.row_keys.clone();
    let mut columns: Vec<(String, Specs)> = Vec::new();
    for scenario in &table.scenarios {
        let name = scenario.name();
        for specs in [Specs::Training, Specs::Holdout] {
            if table
                .rows
                .iter()
                .any(|r| r.cells.get(name).is_some_and(|c| c.contains_key(&specs)))
            {
                header.push(match specs {
                    Specs::Training => name.to_owned(),
                    Specs::Holdout => format!("{name} held-out specs"),
                });
                columns.push((name.to_owned(), specs));
            }
        }
    }
    let mut out = markdown_header(&header);
    for row in &table.rows {
        let mut cells = key_cells(table, row);
        for (scenario, specs) in &columns {
            cells.push(
                row.cells
                    .get(scenario)
                    .and_then(|c| c.get(specs))
                    .map_or_else(
                        || "–".to_owned(),
                        |c| {
                            format!(
                                "{:.2} ± {:.2}{}{} (n={}){}",
                                c.mean,
                                c.std,
                                c.stars,
                                c.pooled_marks,
                                c.n,
                                if c.source == "test" { " †" } else { "" }
                            )
                        },
                    ),
            );
        }
        out.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    if table
        .rows
        .iter()
        .flat_map(|r| r.cells.values().flat_map(|c| c.values()))
        .any(|c| c.p_welch_seeds.is_some() || c.p_pooled_episodes.is_some())
    {
        out.push_str(
            "\nAgainst the SIAMS row: `*` p < .05, `**` p < .005 by Welch's t-test over the \
             seeds' success rates; `‡` p < .05, `‡‡` p < .005 by Welch's t-test over the pooled \
             episodes (every evaluation episode of every seed and task a 0/1 success). The \
             paper does not say which test its stars come from.\n",
        );
    }
    if table
        .rows
        .iter()
        .flat_map(|r| r.cells.values().flat_map(|c| c.values()))
        .any(|c| c.source == "test")
    {
        out.push_str("\n† not evaluated yet: the latest curriculum test's mean success.\n");
    }
    if table.row_keys.iter().any(|k| k == "film_layers") {
        let defaults: Vec<String> = table
            .scenarios
            .iter()
            .map(|s| {
                let layers = serde_json::to_value(FilmLayers::last(s.film_last_layers()));
                format!("{s}: {}", key_text(layers.as_ref().ok()))
            })
            .collect();
        out.push_str(&format!(
            "\nfilm_layers `{DEFAULT_FILM}`: the scenario's own ({}).\n",
            defaults.join(", ")
        ));
    }
    // How fast: steps until the curriculum's last test passed.
    let mut header: Vec<String> = table.row_keys.clone();
    header.extend(
        table
            .scenarios
            .iter()
            .map(|s| format!("{s}: steps to finish the curriculum")),
    );
    out.push('\n');
    out.push_str(&markdown_header(&header));
    for row in &table.rows {
        let mut cells = key_cells(table, row);
        for scenario in &table.scenarios {
            cells.push(row.completion.get(scenario.name()).map_or_else(
                || "–".to_owned(),
                |c| match (c.mean_steps, c.std_steps) {
                    (Some(mean), Some(std)) => format!(
                        "{:.2} M ± {:.2} M ({}/{} finished)",
                        mean / 1e6,
                        std / 1e6,
                        c.finished,
                        c.runs
                    ),
                    _ => format!("– (0/{} finished)", c.runs),
                },
            ));
        }
        out.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(method: &str, scenario: Scenario, seed: u64, train: f32, held: f32) -> RunFolder {
        run_with_film(method, scenario, None, seed, train, held)
    }

    fn run_with_film(
        method: &str,
        scenario: Scenario,
        film_layers: Option<FilmLayers>,
        seed: u64,
        train: f32,
        held: f32,
    ) -> RunFolder {
        let config = TrainConfig {
            method: method.parse().unwrap(),
            scenario,
            film_layers,
            seed,
            ..TrainConfig::default()
        };
        run_of(config, train, held)
    }

    fn run_of(config: TrainConfig, train: f32, held: f32) -> RunFolder {
        let method = serde_json::to_value(config.method).unwrap();
        let (method, scenario, seed) = (method.as_str().unwrap(), config.scenario, config.seed);
        let fields = row_fields(&config).unwrap();
        let report = |mean_success| EvalReport {
            tasks: Vec::new(),
            mean_success,
            region: Default::default(),
            seeds: [1, 1],
        };
        RunFolder {
            path: format!("runs/{method}-{scenario}-{seed}").into(),
            config,
            fields,
            eval: Some(report(train)),
            holdout: Some(report(held)),
            tests: Vec::new(),
        }
    }

    #[test]
    fn rows_are_methods_cells_are_seeds_and_stars_compare_with_siams() {
        let mut runs = Vec::new();
        for (seed, (s, n)) in [(0.95, 0.60), (0.93, 0.62), (0.97, 0.58)]
            .iter()
            .enumerate()
        {
            runs.push(run("siams", Scenario::Nav1, seed as u64, *s, s - 0.1));
            runs.push(run("naive", Scenario::Nav1, seed as u64, *n, n - 0.1));
        }
        runs.push(run("siams", Scenario::Arm, 0, 0.8, 0.7));
        let table = tabulate(&runs).unwrap();
        assert_eq!(table.row_keys, ["method"]);
        assert_eq!(table.rows.len(), 2);
        let siams = &table.rows[0].cells["nav1"][&Specs::Training];
        assert!((siams.mean - 0.95).abs() < 1e-6 && siams.n == 3);
        assert!((siams.std - 0.02).abs() < 1e-6);
        let naive = &table.rows[1].cells["nav1"][&Specs::Training];
        assert_eq!(naive.stars, "**", "{naive:?}");
        assert!(!table.rows[1].cells.contains_key("arm"));
        let md = markdown(&table);
        assert!(
            md.starts_with("| method | nav1 | nav1 held-out specs | arm |"),
            "{md}"
        );
        assert!(
            md.contains("| siams | 0.95 ± 0.02 (n=3) | 0.85 ± 0.02 (n=3) | 0.80 ± 0.00 (n=1) |"),
            "{md}"
        );
        assert!(md.contains("| naive | 0.60 ± 0.02** (n=3)"), "{md}");
    }

    fn eval_of(tasks: &[&str], region: EvalRegion) -> EvalReport {
        EvalReport {
            tasks: tasks
                .iter()
                .map(|task| siams_train::TaskEval {
                    task: (*task).to_owned(),
                    episodes: 2,
                    success_rate: 0.5,
                    mean_return: 0.0,
                    mean_length: 0.0,
                })
                .collect(),
            mean_success: 0.5,
            region,
            seeds: [1, 1],
        }
    }

    #[test]
    fn an_evaluation_counts_only_for_its_own_runs_kind_and_scenario() {
        let nav1 = TrainConfig::default();
        let tasks = curriculum_task_names(Scenario::Nav1).unwrap();
        let all: Vec<&str> = tasks.iter().map(String::as_str).collect();
        let check = |report: &EvalReport, region| {
            check_eval_is_the_runs(report, &nav1, region, &tasks).map_err(|e| e.to_string())
        };
        assert!(check(&eval_of(&all, EvalRegion::Training), EvalRegion::Training).is_ok());
        assert!(check(&eval_of(&all, EvalRegion::Holdout), EvalRegion::Holdout).is_ok());
        // The held-out evaluation in eval.json.
        let err = check(&eval_of(&all, EvalRegion::Holdout), EvalRegion::Training).unwrap_err();
        assert!(err.contains("Holdout"), "{err}");
        // Another scenario's.
        let arm = curriculum_task_names(Scenario::Arm).unwrap();
        let arm: Vec<&str> = arm.iter().map(String::as_str).collect();
        let err = check(&eval_of(&arm, EvalRegion::Training), EvalRegion::Training).unwrap_err();
        assert!(err.contains("not one of the nav1 curriculum's"), "{err}");
        // A hand-made one with no task, one with a task missing, one with a task twice.
        for tasks in [&all[..0], &all[1..], &[all.as_slice(), &all[..1]].concat()] {
            let err = check(&eval_of(tasks, EvalRegion::Training), EvalRegion::Training);
            assert!(
                err.unwrap_err().contains("not each of the nav1"),
                "{tasks:?}"
            );
        }
    }

    /// A nav1 run whose evaluations ran 50 episodes of each of two tasks, with these success
    /// rates.
    fn run_with_tasks(method: &str, seed: u64, rates: [f32; 2]) -> RunFolder {
        let mut r = run(method, Scenario::Nav1, seed, 0.0, 0.0);
        let report = EvalReport {
            tasks: rates
                .iter()
                .enumerate()
                .map(|(i, &success_rate)| siams_train::TaskEval {
                    task: format!("F task{i}"),
                    episodes: 50,
                    success_rate,
                    mean_return: 0.0,
                    mean_length: 0.0,
                })
                .collect(),
            mean_success: (rates[0] + rates[1]) / 2.0,
            region: Default::default(),
            seeds: [1, 1],
        };
        check_rates(&report).unwrap();
        r.eval = Some(report.clone());
        r.holdout = Some(report);
        r
    }

    /// The seeds' stars and the pooled episodes' double daggers are separate marks: over 3
    /// seeds a difference can be unstarred while its 300 episodes a side are far apart.
    #[test]
    fn pooled_episode_marks_stand_beside_the_seeds_stars() {
        // Seeds' rates: SIAMS 0.96, 0.90, 1.00 (successes 49+47, 46+44, 50+50 = 286 of 300),
        // CARE 0.88, 0.70, 0.95 (45+43, 37+33, 48+47 = 253 of 300).
        let runs = vec![
            run_with_tasks("siams", 1, [0.98, 0.94]),
            run_with_tasks("siams", 2, [0.92, 0.88]),
            run_with_tasks("siams", 3, [1.0, 1.0]),
            run_with_tasks("care", 1, [0.90, 0.86]),
            run_with_tasks("care", 2, [0.74, 0.66]),
            run_with_tasks("care", 3, [0.96, 0.94]),
        ];
        let table = tabulate(&runs).unwrap();
        let siams = &table.rows[0].cells["nav1"][&Specs::Training];
        assert_eq!(
            (
                siams.p_welch_seeds,
                siams.p_pooled_episodes,
                siams.pooled_marks
            ),
            (None, None, "")
        );
        assert_eq!(
            siams.pooled_episodes,
            Some(SuccessCounts {
                episodes: 300,
                successes: 286
            })
        );
        let care = &table.rows[1].cells["nav1"][&Specs::Training];
        assert_eq!(
            care.pooled_episodes,
            Some(SuccessCounts {
                episodes: 300,
                successes: 253
            })
        );
        // Welch over the seeds, by hand in siams-report's stats tests (the same rates):
        // t 1.3762, dof 2.5954, p 0.27546 — no star.
        let p_seeds = care.p_welch_seeds.unwrap();
        assert!((p_seeds - 0.275463828704744).abs() < 1e-5, "{care:?}");
        assert_eq!(care.stars, "");
        // Pooled: 253/300 against 286/300; variances 253·47/(300·299) = 0.132564 and
        // 286·14/(300·299) = 0.044638; se² = (0.132564 + 0.044638)/300, t = −0.11/se =
        // −4.52605, dof 479.856; p = I_{dof/(dof+t²)}(dof/2, 1/2) = 7.5874570570e-6 (mpmath
        // betainc; scipy 1.17.1 ttest_ind on the 0/1 arrays: 7.587457057039316e-06) — ‡‡.
        let p_pooled = care.p_pooled_episodes.unwrap();
        assert!(
            (p_pooled / 7.587457057039312e-6 - 1.0).abs() < 1e-6,
            "{care:?}"
        );
        assert_eq!(care.pooled_marks, "‡‡");
        let md = markdown(&table);
        assert!(
            md.contains("| care | 0.84 ± 0.13‡‡ (n=3) | 0.84 ± 0.13‡‡ (n=3) |"),
            "{md}"
        );
        assert!(md.contains("| siams | 0.95 ± 0.05 (n=3) |"), "{md}");
        assert!(
            md.contains("`*` p < .05, `**` p < .005 by Welch's t-test over the seeds'")
                && md.contains("`‡` p < .05, `‡‡` p < .005 by Welch's t-test over the pooled"),
            "{md}"
        );
        let json = serde_json::to_value(&table).unwrap();
        let cell = &json["rows"][1]["cells"]["nav1"]["training"];
        assert!(cell["p_welch_seeds"].is_f64() && cell["p_pooled_episodes"].is_f64());
        assert_eq!(
            cell["pooled_episodes"],
            json!({"episodes": 300, "successes": 253})
        );
        assert_eq!(cell["pooled_marks"], "‡‡");
    }

    #[test]
    fn a_rate_that_is_no_whole_count_of_episodes_is_refused() {
        let mut report = run_with_tasks("siams", 1, [0.98, 0.94]).eval.unwrap();
        report.tasks[0].success_rate = 0.985; // 49.25 of 50
        report.mean_success = (0.985 + 0.94) / 2.0;
        let err = check_rates(&report).unwrap_err().to_string();
        assert!(err.contains("whole number of successes"), "{err}");
    }

    #[test]
    fn a_run_finishes_its_curriculum_at_the_first_passing_test_of_every_level() {
        let mut r = run("siams", Scenario::Nav1, 0, 0.9, 0.9);
        let test = |env_steps, levels: &[usize], mean_success| TestPoint {
            env_steps,
            mean_success,
            tasks: levels
                .iter()
                .map(|&l| (format!("t{l}"), l, mean_success))
                .collect(),
        };
        r.tests = vec![
            test(100, &[1], 0.95),
            test(200, &[1, 2, 3, 4], 0.85),
            test(300, &[1, 2, 3, 4], 0.95),
            test(400, &[1, 2, 3, 4], 0.99),
        ];
        assert_eq!(completed_at(&r), Some(300));
        r.tests.truncate(2);
        assert_eq!(completed_at(&r), None);
        let table = tabulate(&[r]).unwrap();
        let c = &table.rows[0].completion["nav1"];
        assert_eq!((c.finished, c.runs, c.mean_steps), (0, 1, None));
        assert!(markdown(&table).contains("| – (0/1 finished) |"));
    }

    #[test]
    fn an_ablation_is_its_own_row_and_mixed_cells_are_refused() {
        let mut runs = vec![
            run("siams", Scenario::Nav2, 0, 0.9, 0.8),
            run("siams", Scenario::Nav2, 1, 0.9, 0.8),
        ];
        let mut all = run("siams", Scenario::Nav2, 0, 0.8, 0.7);
        all.fields.insert("film_layers".into(), json!("all"));
        runs.push(all);
        let table = tabulate(&runs).unwrap();
        assert_eq!(table.row_keys, ["film_layers"]);
        assert_eq!(table.rows.len(), 2);
        runs[1].eval = None;
        let err = tabulate(&runs).unwrap_err().to_string();
        assert!(
            err.contains("eval.json") && err.contains("siams-nav2-1"),
            "{err}"
        );
    }

    /// Regression: the FiLM default differs by scenario (nav last, arm all), so the resolved
    /// names split SIAMS's row by scenario and put the arm's last-layer ablation in the row
    /// of the navigation's default.
    #[test]
    fn film_layers_rows_compare_with_each_scenario_default() {
        let mut runs = Vec::new();
        for seed in 0..3u64 {
            let wobble = seed as f32 * 0.01;
            runs.push(run("siams", Scenario::Nav1, seed, 0.95 + wobble, 0.9));
            runs.push(run("siams", Scenario::Arm, seed, 0.97 + wobble, 0.9));
            // Set explicitly to the default: the same row as unset.
            runs.push(run_with_film(
                "siams",
                Scenario::Arm,
                Some(FilmLayers::All),
                seed + 10,
                0.96 + wobble,
                0.9,
            ));
            runs.push(run_with_film(
                "siams",
                Scenario::Arm,
                Some(FilmLayers::Last),
                seed,
                0.30 + wobble,
                0.3,
            ));
        }
        let table = tabulate(&runs).unwrap();
        assert_eq!(table.row_keys, ["film_layers"]);
        let labels: Vec<&Value> = table.rows.iter().map(|r| &r.keys["film_layers"]).collect();
        assert_eq!(labels, [&json!("default"), &json!("last")]);
        let default = &table.rows[0];
        assert_eq!(default.cells["nav1"][&Specs::Training].n, 3);
        assert_eq!(default.cells["arm"][&Specs::Training].n, 6);
        let last = &table.rows[1];
        assert!(!last.cells.contains_key("nav1"));
        assert_eq!(last.cells["arm"][&Specs::Training].stars, "**");
        let md = markdown(&table);
        assert!(
            md.contains("film_layers `default`: the scenario's own (nav1: last, arm: all)."),
            "{md}"
        );
    }

    /// A 3-layer `state` encoder's rows say so, and compare with the 3-layer SIAMS default,
    /// not the 2-layer one (Table 2 with three placements).
    #[test]
    fn state_encoder_rows_write_the_layout_and_compare_within_it() {
        let state = |seed, film, encoder: Option<Vec<usize>>, train| {
            run_of(
                TrainConfig {
                    scenario: Scenario::Arm,
                    obs: ObsMode::State,
                    seed,
                    film_layers: film,
                    state_encoder: encoder,
                    ..TrainConfig::default()
                },
                train,
                train,
            )
        };
        let three = || Some(vec![64, 64, 64]);
        let mut runs = Vec::new();
        for seed in 0..3u64 {
            let wobble = seed as f32 * 0.01;
            runs.push(state(seed, None, None, 0.97 + wobble));
            runs.push(state(seed, None, three(), 0.50 + wobble));
            runs.push(state(seed, Some(FilmLayers::Last), three(), 0.51 + wobble));
        }
        let table = tabulate(&runs).unwrap();
        assert_eq!(table.row_keys, ["film_layers", "state_encoder"]);
        let labels: Vec<(&Value, &Value)> = table
            .rows
            .iter()
            .map(|r| (&r.keys["film_layers"], &r.keys["state_encoder"]))
            .collect();
        assert_eq!(
            labels,
            // An encoder's rows together, the default first.
            [
                (&json!("default"), &json!([64, 64])),
                (&json!("default"), &json!([64, 64, 64])),
                (&json!("last"), &json!([64, 64, 64])),
            ]
        );
        // Against the 2-layer default (0.97) 0.51 would be starred; against its own, not.
        assert_eq!(table.rows[2].cells["arm"][&Specs::Training].stars, "");
        assert!(markdown(&table).contains("| last | [64,64,64] |"));
    }
}
