//! `siams sweep status DIR`: where each cell of a sweep stands, from its run folders (and from
//! Slurm's `squeue` and `sacct` where a submission is recorded and they answer).
//!
//! Each cell is `done` (with its evaluations' mean success), `training` (its run folder's lock
//! is held, or Slurm runs its task: env steps of its budget, level), `waiting` (not started,
//! or stopped where it resumes from, or pending in Slurm, with the reason), or `failed` (its
//! last phase failed and nothing runs it now: the last lines of its `train.log`). Nothing is
//! written.

use std::fs;
use std::io::Write;
use std::path::Path;
use std::process::Command;

use anyhow::Result;
use serde_json::{Value, json};

use super::slurm::{Submission, find_on_path, latest_submission};
use super::{
    GRID_COPY_FILE, SWEEP_LOG_FILE, TRAIN_LOG_FILE, eval_files, file_tail, last_metrics, plan,
};
use crate::output::{bad_input, write_json_line};
use crate::train::{CHECKPOINT_FILE, EVAL_FILE, HOLDOUT_EVAL_FILE, LOCK_FILE};

/// How many of a failed run's last log lines the status shows.
const LOG_LINES: usize = 5;

/// Prints one line per cell of the sweep in `dir` (a table, or with `json` one JSON object
/// each: `{"cell", "run", "state", "env_steps", "total_steps", "level", "success",
/// "holdout_success", "slurm", "log"}`), then a count of each state.
pub fn sweep_status(dir: &Path, json: bool, out: &mut dyn Write) -> Result<()> {
    let grid_file = dir.join(GRID_COPY_FILE);
    let text = fs::read_to_string(&grid_file).map_err(|e| {
        bad_input(format!(
            "{}: {e} (a sweep or a submission writes it there: is {} a sweep's --out?)",
            grid_file.display(),
            dir.display()
        ))
    })?;
    let grid = plan(&text, false)?;
    let slurm = latest_submission(dir).map(|s| {
        let states = slurm_states(&s);
        (s, states)
    });
    let mut rows = Vec::with_capacity(grid.runs.len());
    for (cell, run) in grid.runs.iter().enumerate() {
        let folder = dir.join(&run.name);
        let scheduler = slurm
            .as_ref()
            .filter(|(s, _)| s.cells.contains(&cell))
            .and_then(|(_, states)| states.iter().find(|t| t.cell == cell));
        rows.push(cell_status(
            cell,
            &run.name,
            &folder,
            &eval_files(&run.config),
            run.config.step_budget(),
            scheduler,
        ));
    }
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    for row in &rows {
        *counts
            .entry(row["state"].as_str().unwrap_or_default().to_owned())
            .or_default() += 1;
    }
    if json {
        for row in &rows {
            write_json_line(out, row)?;
        }
        return write_json_line(out, &json!({"cells": rows.len(), "states": counts}));
    }
    if let Some((submission, _)) = &slurm {
        writeln!(
            out,
            "Slurm job {} ({} cells submitted)",
            submission.job_id,
            submission.cells.len()
        )?;
    }
    let width = rows
        .iter()
        .map(|r| r["run"].as_str().unwrap_or_default().len())
        .max()
        .unwrap_or(3)
        .max(3);
    writeln!(
        out,
        "{:>4}  {:<width$}  {:<8}  detail",
        "cell", "run", "state"
    )?;
    for row in &rows {
        writeln!(
            out,
            "{:>4}  {:<width$}  {:<8}  {}",
            row["cell"].as_u64().unwrap_or_default(),
            row["run"].as_str().unwrap_or_default(),
            row["state"].as_str().unwrap_or_default(),
            detail(row)
        )?;
        if let Some(log) = row["log"].as_array() {
            for line in log.iter().filter_map(Value::as_str) {
                writeln!(out, "{:>4}  {:<width$}  | {line}", "", "")?;
            }
        }
    }
    let summary: Vec<String> = counts.iter().map(|(s, n)| format!("{n} {s}")).collect();
    writeln!(out, "{} cells: {}", rows.len(), summary.join(", "))?;
    Ok(())
}

/// The table's last column for a row.
fn detail(row: &Value) -> String {
    let mut parts = Vec::new();
    match row["state"].as_str() {
        Some("done") => {
            if let Some(s) = row["success"].as_f64() {
                parts.push(format!("success {s:.3}"));
            }
            if let Some(s) = row["holdout_success"].as_f64() {
                parts.push(format!("held-out {s:.3}"));
            }
        }
        _ => {
            if let (Some(done), Some(total)) =
                (row["env_steps"].as_u64(), row["total_steps"].as_u64())
                && done > 0
            {
                parts.push(format!("{done} of {total} steps"));
            }
            if let Some(level) = row["level"].as_u64() {
                parts.push(format!("level {level}"));
            }
            if row["state"] == "waiting"
                && row["env_steps"].as_u64() >= row["total_steps"].as_u64()
                && row["env_steps"].as_u64() > Some(0)
            {
                parts.push("trained, evaluation to do".into());
            }
        }
    }
    if let Some(state) = row["slurm"]["state"].as_str() {
        let reason = row["slurm"]["reason"]
            .as_str()
            .filter(|r| !r.is_empty() && *r != "None")
            .map(|r| format!(" ({r})"))
            .unwrap_or_default();
        parts.push(format!("slurm {state}{reason}"));
    }
    if let Some(error) = row["error"].as_str() {
        parts.push(error.to_owned());
    }
    parts.join(", ")
}

/// What Slurm says of one array task.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskState {
    /// The cell (array task id).
    pub cell: usize,
    /// `PENDING`, `RUNNING`, `COMPLETED`, `FAILED`, …
    pub state: String,
    /// Why it waits, where it does.
    pub reason: String,
}

/// The submission's tasks that Slurm has queued or running (`squeue`'s view; none where it
/// does not answer).
pub fn queued_tasks(submission: &Submission) -> Vec<TaskState> {
    if find_on_path("squeue").is_none() {
        return Vec::new();
    }
    run_quietly(Command::new("squeue").args([
        "-h",
        "-r",
        "-j",
        &submission.job_id,
        "-o",
        "%K|%T|%r",
    ]))
    .map(|text| parse_squeue(&text))
    .unwrap_or_default()
}

/// The states of the submission's tasks: [`queued_tasks`], then `sacct`'s for the others
/// (where accounting is kept); none where neither answers.
fn slurm_states(submission: &Submission) -> Vec<TaskState> {
    let mut states = queued_tasks(submission);
    if find_on_path("sacct").is_some()
        && let Some(text) = run_quietly(Command::new("sacct").args([
            "-n",
            "-X",
            "-P",
            "-j",
            &submission.job_id,
            "-o",
            "JobID,State",
        ]))
    {
        for task in parse_sacct(&text) {
            if !states.iter().any(|s| s.cell == task.cell) {
                states.push(task);
            }
        }
    }
    states
}

/// stdout of `command` when it succeeds.
fn run_quietly(command: &mut Command) -> Option<String> {
    let output = command.stderr(std::process::Stdio::null()).output().ok()?;
    output
        .status
        .success()
        .then(|| String::from_utf8_lossy(&output.stdout).into_owned())
}

/// `squeue -r -o "%K|%T|%r"` lines.
pub fn parse_squeue(text: &str) -> Vec<TaskState> {
    text.lines()
        .filter_map(|line| {
            let mut parts = line.trim().splitn(3, '|');
            let cell = parts.next()?.parse().ok()?;
            Some(TaskState {
                cell,
                state: parts.next()?.to_owned(),
                reason: parts.next().unwrap_or_default().to_owned(),
            })
        })
        .collect()
}

/// `sacct -X -P -o JobID,State` lines (`123_4|COMPLETED`).
pub fn parse_sacct(text: &str) -> Vec<TaskState> {
    text.lines()
        .filter_map(|line| {
            let (id, state) = line.trim().split_once('|')?;
            let cell = id.rsplit_once('_')?.1.parse().ok()?;
            Some(TaskState {
                cell,
                state: state.split_whitespace().next()?.to_owned(),
                reason: String::new(),
            })
        })
        .collect()
}

/// One cell's row.
fn cell_status(
    cell: usize,
    name: &str,
    folder: &Path,
    evaluations: &[&str],
    total_steps: u64,
    scheduler: Option<&TaskState>,
) -> Value {
    let mut row = json!({"cell": cell, "run": name, "total_steps": total_steps});
    if let Some(task) = scheduler {
        row["slurm"] = json!({"state": task.state, "reason": task.reason});
    }
    let (env_steps, level) = last_update(folder);
    row["env_steps"] = json!(env_steps);
    if let Some(level) = level {
        row["level"] = json!(level);
    }
    let evaluated = evaluations.iter().all(|f| folder.join(f).exists());
    let running = is_locked(&folder.join(LOCK_FILE))
        || is_locked(&folder.join(super::CELL_LOCK_FILE))
        || scheduler.is_some_and(|t| t.state == "RUNNING");
    let state = if evaluated && !running {
        row["success"] = mean_success(&folder.join(EVAL_FILE));
        if evaluations.contains(&HOLDOUT_EVAL_FILE) {
            row["holdout_success"] = mean_success(&folder.join(HOLDOUT_EVAL_FILE));
        }
        "done"
    } else if running {
        "training"
    } else if let Some(error) = last_failure(folder) {
        row["error"] = json!(error);
        row["log"] = json!(last_lines(&folder.join(TRAIN_LOG_FILE), LOG_LINES));
        "failed"
    } else {
        if folder.join(CHECKPOINT_FILE).exists() {
            row["resumes_from"] = json!(env_steps);
        }
        "waiting"
    };
    row["state"] = json!(state);
    row
}

/// Whether another process holds the lock `path` (which is not created when missing).
fn is_locked(path: &Path) -> bool {
    let Ok(file) = fs::File::open(path) else {
        return false;
    };
    matches!(file.try_lock_shared(), Err(fs::TryLockError::WouldBlock))
}

/// The env steps and level of the last complete metrics line (0 and none without one).
fn last_update(folder: &Path) -> (u64, Option<u64>) {
    match last_metrics(folder) {
        Some(m) => (m["env_steps"].as_u64().unwrap_or(0), m["level"].as_u64()),
        None => (0, None),
    }
}

/// The mean success of an evaluation file, or null.
fn mean_success(path: &Path) -> Value {
    fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .map_or(Value::Null, |v| v["mean_success"].clone())
}

/// How the run's last phase failed, when its `sweep.jsonl` ends with a failed phase that was
/// not stopped on request.
fn last_failure(folder: &Path) -> Option<String> {
    let line = last_lines(&folder.join(SWEEP_LOG_FILE), 1).pop()?;
    let record: Value = serde_json::from_str(&line).ok()?;
    let failed = record["ok"] == false && record["interrupted"] != true;
    failed.then(|| {
        format!(
            "{} failed after {:.0} s",
            record["phase"].as_str().unwrap_or("a phase"),
            record["seconds"].as_f64().unwrap_or(0.0)
        )
    })
}

/// The last `n` complete lines of the file at `path` (read from its last 64 KiB).
fn last_lines(path: &Path, n: usize) -> Vec<String> {
    let Some(text) = file_tail(path, 65_536) else {
        return Vec::new();
    };
    let complete = text.rsplit_once('\n').map_or("", |(head, _)| head);
    let lines: Vec<&str> = complete.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(n)..]
        .iter()
        .map(|l| crate::output::printable(l))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn squeue_and_sacct_lines_name_their_cells() {
        assert_eq!(
            parse_squeue("3|PENDING|BeginTime\n0|RUNNING|None\nN/A|PENDING|x\n"),
            [
                TaskState {
                    cell: 3,
                    state: "PENDING".into(),
                    reason: "BeginTime".into()
                },
                TaskState {
                    cell: 0,
                    state: "RUNNING".into(),
                    reason: "None".into()
                },
            ]
        );
        assert_eq!(
            parse_sacct("41_2|COMPLETED\n41_5|CANCELLED by 0\n41|FAILED\n"),
            [
                TaskState {
                    cell: 2,
                    state: "COMPLETED".into(),
                    reason: String::new()
                },
                TaskState {
                    cell: 5,
                    state: "CANCELLED".into(),
                    reason: String::new()
                },
            ]
        );
    }
}
