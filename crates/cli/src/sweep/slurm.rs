//! `siams sweep GRID --out DIR --slurm`: a grid submitted to a Slurm cluster as one job array,
//! one task per unfinished cell.
//!
//! It writes `DIR/slurm/array.sbatch` and submits it with `sbatch`. Each array task runs
//! `siams sweep GRID --out DIR --cell $SLURM_ARRAY_TASK_ID`, which trains, evaluates and writes
//! that cell's run folder exactly as a local sweep does, and resumes from it when the task
//! starts again: the run folders are the only state. The script passes SIGTERM (Slurm's
//! signal at preemption, and `--signal=B:TERM@S` before the time limit) on to the task, which
//! stops where its resume is exact and ends with status 75; the script then requeues the task
//! (`scontrol requeue`). A grid submitted so gets `fresh_episodes_every` where it sets none (see
//! [`super::plan`]), so a run preempted any number of times ends with the bytes of one that
//! never was. Every submission is appended to `DIR/slurm/submissions.jsonl` (its job id, the
//! grid's path and hash, the cells, the build); `siams sweep status DIR` reads the latest, and a
//! new submission is refused while the latest has tasks queued or running.
//!
//! Resources come from the grid's `[slurm]` table and the `--slurm-*` flags (a flag wins):
//!
//! ```toml
//! [slurm]
//! cpus = 1              # per task (default: the runs' `threads`)
//! gpus = 0              # 0 or 1 (a run trains on one device); 1 trains with --device wgpu
//! mem = "4G"            # per task, as sbatch takes it (a number and K, M, G or T)
//! time = "1-00:00:00"   # the task's limit, in any of sbatch's forms
//! partition = "gpu"
//! account = "my-lab"
//! concurrency = 8       # tasks at a time (`--array=…%8`)
//! signal_seconds = 300  # SIGTERM this long before the time limit
//! ```

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, anyhow};
use serde::{Deserialize, Serialize};
use serde_json::json;

use super::{
    GRID_COPY_FILE, Grid, RunStatus, SWEEP_LOCK_FILE, SweepRequest, build_id, grid_hash, status,
};
use crate::files::write_atomic;
use crate::output::{bad_input, write_json_line};
use crate::train::try_lock;

/// The folder of `--out` that a submission writes.
pub const SLURM_FOLDER: &str = "slurm";
/// The job script, in [`SLURM_FOLDER`].
pub const SCRIPT_FILE: &str = "array.sbatch";
/// The submissions so far, one JSON line each, in [`SLURM_FOLDER`].
pub const SUBMISSIONS_FILE: &str = "submissions.jsonl";
/// The tasks' output files' folder, in [`SLURM_FOLDER`] (`task-N.log`, appended across
/// requeues).
pub const LOGS_FOLDER: &str = "logs";
/// How long before its time limit a task is asked to stop, unless told.
pub const DEFAULT_SIGNAL_SECONDS: u32 = 300;

/// The resources of each array task: the grid's `[slurm]` table, or the `--slurm-*` flags.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, clap::Args)]
#[serde(deny_unknown_fields)]
pub struct SlurmSettings {
    /// CPUs per task (default: the runs' `threads`, 1 unless the grid sets it).
    #[arg(long = "slurm-cpus")]
    pub cpus: Option<u32>,
    /// GPUs per task: 0, or 1 to train with `--device wgpu` (a build with the `gpu` feature).
    #[arg(long = "slurm-gpus")]
    pub gpus: Option<u32>,
    /// Memory per task, as sbatch takes it (`4G`, `16000M`).
    #[arg(long = "slurm-mem")]
    pub mem: Option<String>,
    /// Each task's time limit, in any of sbatch's forms (`90`, `12:00:00`, `2-00:00:00`).
    #[arg(long = "slurm-time")]
    pub time: Option<String>,
    /// The partition to submit to.
    #[arg(long = "slurm-partition")]
    pub partition: Option<String>,
    /// The account to charge.
    #[arg(long = "slurm-account")]
    pub account: Option<String>,
    /// Tasks running at a time (`--array=…%K`; default: as many as Slurm allows).
    #[arg(long = "slurm-concurrency")]
    pub concurrency: Option<usize>,
    /// Ask a task to stop this many seconds before its time limit (default 300).
    #[arg(long = "slurm-signal-seconds")]
    pub signal_seconds: Option<u32>,
}

impl SlurmSettings {
    /// These settings where set, `grid`'s elsewhere.
    fn over(&self, grid: &SlurmSettings) -> SlurmSettings {
        SlurmSettings {
            cpus: self.cpus.or(grid.cpus),
            gpus: self.gpus.or(grid.gpus),
            mem: self.mem.clone().or_else(|| grid.mem.clone()),
            time: self.time.clone().or_else(|| grid.time.clone()),
            partition: self.partition.clone().or_else(|| grid.partition.clone()),
            account: self.account.clone().or_else(|| grid.account.clone()),
            concurrency: self.concurrency.or(grid.concurrency),
            signal_seconds: self.signal_seconds.or(grid.signal_seconds),
        }
    }
}

/// One submission, as `submissions.jsonl` keeps it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Submission {
    /// Slurm's id of the job array.
    pub job_id: String,
    /// The grid file the tasks read.
    pub grid: PathBuf,
    /// Its identity then ([`grid_hash`]).
    pub grid_hash: String,
    /// The cells submitted (the array's task ids).
    pub cells: Vec<usize>,
    /// The siams binary the tasks run, and its identity.
    pub exe: PathBuf,
    /// [`build_id`] of `exe`.
    pub build: String,
}

/// The latest submission recorded in `out`, if any.
pub fn latest_submission(out: &Path) -> Option<Submission> {
    let text = fs::read_to_string(out.join(SLURM_FOLDER).join(SUBMISSIONS_FILE)).ok()?;
    text.lines()
        .rev()
        .find_map(|line| serde_json::from_str(line).ok())
}

/// Checks the resources, writes the job script for every unfinished cell and submits it
/// (with `dry_run`, only writes it); prints `{"job_id", "cells", "script"}`.
pub(super) fn submit(
    request: &SweepRequest,
    text: &str,
    grid: &Grid,
    flags: &SlurmSettings,
    out: &mut dyn Write,
) -> Result<()> {
    if request.cell.is_some() {
        return Err(bad_input(
            "--slurm submits the whole grid: it takes no --cell",
        ));
    }
    if let Some(earlier) = latest_submission(&request.out) {
        let queued = super::status::queued_tasks(&earlier);
        if !queued.is_empty() {
            return Err(bad_input(format!(
                "job {} of the last submission to {} still has {} task(s) queued or running: \
                 wait for it (`siams sweep status {}`), or `scancel {}` first",
                earlier.job_id,
                request.out.display(),
                queued.len(),
                request.out.display(),
                earlier.job_id
            )));
        }
    }
    let settings = flags.over(&grid.slurm);
    let threads = grid
        .runs
        .iter()
        .map(|r| r.config.threads)
        .max()
        .unwrap_or(1);
    let resources = Resources::check(&settings, threads)?;
    // A folder of another grid's run is refused here, before anything is submitted.
    let mut cells = Vec::new();
    for (i, run) in grid.runs.iter().enumerate() {
        if status(&request.out.join(&run.name), &run.config)? != RunStatus::Finished {
            cells.push(i);
        }
    }
    if cells.is_empty() {
        return Err(bad_input(format!(
            "every one of the grid's {} cells is finished in {}: nothing to submit",
            grid.runs.len(),
            request.out.display()
        )));
    }
    let absolute = |path: &Path, what: &str| {
        fs::canonicalize(path).with_context(|| format!("finding {what} {}", path.display()))
    };
    fs::create_dir_all(&request.out)
        .with_context(|| format!("creating {}", request.out.display()))?;
    let grid_path = absolute(&request.grid, "the grid")?;
    let out_dir = absolute(&request.out, "the folder")?;
    let exe = std::env::current_exe().context("finding the siams binary")?;
    let folder = out_dir.join(SLURM_FOLDER);
    fs::create_dir_all(folder.join(LOGS_FOLDER))
        .with_context(|| format!("creating {}", folder.join(LOGS_FOLDER).display()))?;
    let hash = grid_hash(text);
    let script = Script {
        exe: &exe,
        grid: &grid_path,
        out: &out_dir,
        grid_hash: &hash,
        cells: &cells,
        resources: &resources,
    }
    .text();
    {
        // A local sweep on the folder would run the cells beside the tasks.
        let _lock = try_lock(&request.out, SWEEP_LOCK_FILE)?.ok_or_else(|| {
            bad_input(format!(
                "a sweep is running on {} (its {SWEEP_LOCK_FILE} is held): wait for it to \
                 end before submitting the grid there",
                request.out.display()
            ))
        })?;
        write_atomic(&out_dir.join(GRID_COPY_FILE), text).context("copying the grid")?;
        write_atomic(&folder.join(SCRIPT_FILE), &script).context("writing the job script")?;
    }
    let script_path = folder.join(SCRIPT_FILE);
    if request.dry_run {
        return write_json_line(
            out,
            &json!({"script": script_path.display().to_string(), "cells": cells,
                    "submit": format!("sbatch {}", script_path.display())}),
        );
    }
    let sbatch = find_on_path("sbatch").ok_or_else(|| {
        bad_input(
            "sbatch is not on PATH: submit from a machine with Slurm's client commands (Debian \
             and Ubuntu: the slurm-client package), or pass --dry-run to write the script only",
        )
    })?;
    let result = Command::new(&sbatch)
        .arg("--parsable")
        .arg(&script_path)
        .output()
        .with_context(|| format!("running {}", sbatch.display()))?;
    if !result.status.success() {
        return Err(anyhow!(
            "sbatch refused the job ({}): {}",
            result.status,
            String::from_utf8_lossy(&result.stderr).trim()
        ));
    }
    // `--parsable` prints `ID` or `ID;CLUSTER`.
    let job_id = String::from_utf8_lossy(&result.stdout)
        .trim()
        .split(';')
        .next()
        .unwrap_or_default()
        .to_owned();
    if job_id.is_empty() {
        return Err(anyhow!("sbatch printed no job id"));
    }
    let submission = Submission {
        job_id: job_id.clone(),
        grid: grid_path,
        grid_hash: hash,
        cells: cells.clone(),
        build: build_id(&exe)?,
        exe,
    };
    let mut log = fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(folder.join(SUBMISSIONS_FILE))
        .context("opening submissions.jsonl")?;
    let mut line = serde_json::to_vec(&submission)?;
    line.push(b'\n');
    log.write_all(&line).context("writing submissions.jsonl")?;
    write_json_line(
        out,
        &json!({"job_id": job_id, "cells": cells, "script": script_path.display().to_string()}),
    )
}

/// The resources of a task, checked.
#[derive(Clone, Debug, PartialEq)]
struct Resources {
    cpus: u32,
    gpus: u32,
    mem: Option<String>,
    time: Option<String>,
    partition: Option<String>,
    account: Option<String>,
    concurrency: Option<usize>,
    signal_seconds: u32,
}

impl Resources {
    /// Refuses what sbatch would refuse or a run could not use, with what to write instead.
    fn check(settings: &SlurmSettings, threads: usize) -> Result<Resources> {
        let cpus = settings
            .cpus
            .unwrap_or(threads.try_into().unwrap_or(u32::MAX));
        if cpus == 0 || (cpus as usize) < threads {
            return Err(bad_input(format!(
                "slurm cpus = {cpus}: each run trains on {threads} thread(s), so a task needs at \
                 least {threads} CPU(s)"
            )));
        }
        let gpus = settings.gpus.unwrap_or(0);
        if gpus > 1 {
            return Err(bad_input(format!(
                "slurm gpus = {gpus}: a run trains on one device, so a task takes 0 or 1 GPU"
            )));
        }
        if gpus == 1 && !cfg!(feature = "gpu") {
            return Err(bad_input(
                "slurm gpus = 1 trains with --device wgpu, and this siams was built without the \
                 gpu feature: build it with `cargo build --release -p siams-cli --features gpu`",
            ));
        }
        if let Some(mem) = &settings.mem {
            let digits = mem.trim_end_matches(['K', 'M', 'G', 'T']);
            if digits.is_empty()
                || !digits.bytes().all(|b| b.is_ascii_digit())
                || mem.len() > digits.len() + 1
            {
                return Err(bad_input(format!(
                    "slurm mem = {mem:?}: expected a number with an optional K, M, G or T \
                     (`4G`, `16000M`)"
                )));
            }
        }
        let limit = settings
            .time
            .as_deref()
            .map(time_limit_seconds)
            .transpose()?;
        let signal_seconds = settings.signal_seconds.unwrap_or(DEFAULT_SIGNAL_SECONDS);
        if let (Some(Some(limit)), Some(time)) = (limit, &settings.time)
            && u64::from(signal_seconds) >= limit
        {
            return Err(bad_input(format!(
                "slurm signal_seconds = {signal_seconds} is not shorter than the time limit \
                 {time:?} ({limit} s): a task would be asked to stop as it starts"
            )));
        }
        for (what, value) in [
            ("partition", &settings.partition),
            ("account", &settings.account),
        ] {
            if let Some(value) = value
                && (value.is_empty()
                    || !value
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || "_.,-".contains(c)))
            {
                return Err(bad_input(format!(
                    "slurm {what} = {value:?}: expected letters, digits and `_.,-` only"
                )));
            }
        }
        if settings.concurrency == Some(0) {
            return Err(bad_input("slurm concurrency must be at least 1"));
        }
        Ok(Resources {
            cpus,
            gpus,
            mem: settings.mem.clone(),
            time: settings.time.clone(),
            partition: settings.partition.clone(),
            account: settings.account.clone(),
            concurrency: settings.concurrency,
            signal_seconds,
        })
    }
}

/// A time limit in sbatch's forms, in seconds (`None`: no limit): `minutes`,
/// `minutes:seconds`, `hours:minutes:seconds`, `days-hours`, `days-hours:minutes`,
/// `days-hours:minutes:seconds`, or `infinite`/`unlimited`.
pub fn time_limit_seconds(text: &str) -> Result<Option<u64>> {
    let bad = || {
        bad_input(format!(
            "slurm time = {text:?}: expected one of sbatch's forms: minutes (`90`), \
             minutes:seconds, hours:minutes:seconds (`12:00:00`), days-hours, \
             days-hours:minutes, days-hours:minutes:seconds (`2-00:00:00`)"
        ))
    };
    if ["infinite", "unlimited"].contains(&text.to_ascii_lowercase().as_str()) {
        return Ok(None);
    }
    let number = |part: &str| -> Result<u64> {
        if part.is_empty() || part.len() > 9 || !part.bytes().all(|b| b.is_ascii_digit()) {
            return Err(bad());
        }
        part.parse().map_err(|_| bad())
    };
    let (days, rest) = match text.split_once('-') {
        Some((days, rest)) => (Some(number(days)?), rest),
        None => (None, text),
    };
    let parts: Vec<u64> = rest.split(':').map(number).collect::<Result<_>>()?;
    let seconds = match (days, parts.as_slice()) {
        (None, [m]) => m * 60,
        (None, [m, s]) => m * 60 + s,
        (None, [h, m, s]) => h * 3600 + m * 60 + s,
        (Some(d), [h]) => d * 86_400 + h * 3600,
        (Some(d), [h, m]) => d * 86_400 + h * 3600 + m * 60,
        (Some(d), [h, m, s]) => d * 86_400 + h * 3600 + m * 60 + s,
        _ => return Err(bad()),
    };
    if seconds == 0 {
        return Err(bad());
    }
    Ok(Some(seconds))
}

/// The job script's parts.
struct Script<'a> {
    exe: &'a Path,
    grid: &'a Path,
    out: &'a Path,
    grid_hash: &'a str,
    cells: &'a [usize],
    resources: &'a Resources,
}

impl Script<'_> {
    /// The sbatch script: the directives, then one cell's sweep with SIGTERM passed on to it
    /// and a requeue when it stopped where it resumes from.
    fn text(&self) -> String {
        let r = self.resources;
        let mut array = array_ranges(self.cells);
        if let Some(k) = r.concurrency {
            array.push_str(&format!("%{k}"));
        }
        let name = self
            .out
            .file_name()
            .map_or_else(|| "grid".into(), |n| n.to_string_lossy().into_owned());
        let name: String = name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || "_.-".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let logs = self.out.join(SLURM_FOLDER).join(LOGS_FOLDER);
        let mut directives = vec![
            format!("--job-name=siams-{name}"),
            format!("--array={array}"),
            "--nodes=1".into(),
            "--ntasks=1".into(),
            format!("--cpus-per-task={}", r.cpus),
        ];
        if r.gpus > 0 {
            directives.push(format!("--gres=gpu:{}", r.gpus));
        }
        for (flag, value) in [
            ("mem", &r.mem),
            ("time", &r.time),
            ("partition", &r.partition),
            ("account", &r.account),
        ] {
            if let Some(value) = value {
                directives.push(format!("--{flag}={value}"));
            }
        }
        directives.extend([
            "--requeue".into(),
            "--open-mode=append".into(),
            format!("--signal=B:TERM@{}", r.signal_seconds),
            // sbatch reads `#SBATCH` lines literally: this path is not quoted.
            format!("--output={}/task-%a.log", logs.display()),
        ]);
        let mut command = vec![
            quote(&self.exe.display().to_string()),
            "sweep".into(),
            quote(&self.grid.display().to_string()),
            "--out".into(),
            quote(&self.out.display().to_string()),
            "--cell".into(),
            "\"$SLURM_ARRAY_TASK_ID\"".into(),
            "--grid-hash".into(),
            self.grid_hash.into(),
            "--resumable".into(),
            "--quiet".into(),
        ];
        if r.gpus > 0 {
            command.extend(["--device".into(), "wgpu".into()]);
        }
        let mut text = String::from(
            "#!/bin/bash\n# Written by `siams sweep --slurm`: one array task per unfinished cell \
             of the grid.\n",
        );
        for directive in directives {
            text.push_str(&format!("#SBATCH {directive}\n"));
        }
        text.push_str(&format!(
            r#"set -u
echo "siams: cell $SLURM_ARRAY_TASK_ID, job $SLURM_JOB_ID, start ${{SLURM_RESTART_COUNT:-0}}, on $(hostname), $(date -u +%FT%TZ)"
{} &
child=$!
# Slurm signals this shell (B:TERM before the time limit, TERM at preemption): the cell's run
# stops where it resumes from, exactly, and ends with status 75.
# A trap ends `wait` early: wait again until the run has ended (127: it had already).
signalled=0
trap 'signalled=1; kill -TERM "$child" 2>/dev/null' TERM
wait "$child"
status=$?
while [ "$signalled" -eq 1 ]; do
  signalled=0
  wait "$child"
  again=$?
  if [ "$again" -ne 127 ]; then status=$again; fi
done
if [ "$status" -eq 75 ]; then
  echo "siams: cell $SLURM_ARRAY_TASK_ID stopped where it resumes from: requeued"
  scontrol requeue "$SLURM_JOB_ID"
fi
exit "$status"
"#,
            command.join(" ")
        ));
        text
    }
}

/// `cells` as sbatch's `--array` list: runs of consecutive ids as ranges (`0-3,5,7-8`).
fn array_ranges(cells: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < cells.len() {
        let mut j = i;
        while j + 1 < cells.len() && cells[j + 1] == cells[j] + 1 {
            j += 1;
        }
        parts.push(if i == j {
            cells[i].to_string()
        } else {
            format!("{}-{}", cells[i], cells[j])
        });
        i = j + 1;
    }
    parts.join(",")
}

/// `text` as one word for bash, single-quoted.
fn quote(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// Where `program` is on `PATH`, if it is.
pub fn find_on_path(program: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join(program))
        .find(|candidate| candidate.is_file())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limits_read_as_sbatch_reads_them() {
        let t = |s: &str| time_limit_seconds(s).unwrap();
        assert_eq!(t("90"), Some(5400));
        assert_eq!(t("5:30"), Some(330));
        assert_eq!(t("12:00:00"), Some(43_200));
        assert_eq!(t("2-0"), Some(172_800));
        assert_eq!(t("1-02:03"), Some(93_780));
        assert_eq!(t("1-00:00:01"), Some(86_401));
        assert_eq!(t("UNLIMITED"), None);
        for bad in [
            "",
            "1h",
            "1:2:3:4",
            "-5",
            "1-",
            "0",
            "1-1:2:3:4",
            "99999999999",
        ] {
            let err = time_limit_seconds(bad).unwrap_err().to_string();
            assert!(err.contains("sbatch's forms"), "{bad:?}: {err}");
        }
    }

    #[test]
    fn resources_that_sbatch_or_a_run_would_refuse_are_refused() {
        let check = |s: SlurmSettings, threads| Resources::check(&s, threads);
        let err = |s: SlurmSettings| check(s, 1).unwrap_err().to_string();
        assert_eq!(check(SlurmSettings::default(), 2).unwrap().cpus, 2);
        assert!(
            err(SlurmSettings {
                gpus: Some(2),
                ..Default::default()
            })
            .contains("0 or 1")
        );
        assert!(
            err(SlurmSettings {
                mem: Some("4GB".into()),
                ..Default::default()
            })
            .contains("slurm mem")
        );
        assert!(
            err(SlurmSettings {
                time: Some("4 hours".into()),
                ..Default::default()
            })
            .contains("slurm time")
        );
        let late = SlurmSettings {
            time: Some("5".into()),
            signal_seconds: Some(300),
            ..Default::default()
        };
        assert!(err(late).contains("not shorter than the time limit"));
        let shell = SlurmSettings {
            partition: Some("gpu; rm -rf /".into()),
            ..Default::default()
        };
        assert!(err(shell).contains("slurm partition"));
        let few = check(
            SlurmSettings {
                cpus: Some(1),
                ..Default::default()
            },
            4,
        );
        assert!(few.unwrap_err().to_string().contains("at least 4 CPU"));
        assert!(
            err(SlurmSettings {
                concurrency: Some(0),
                ..Default::default()
            })
            .contains("concurrency")
        );
        if !cfg!(feature = "gpu") {
            let gpu = err(SlurmSettings {
                gpus: Some(1),
                ..Default::default()
            });
            assert!(gpu.contains("--features gpu"), "{gpu}");
        }
    }

    #[test]
    fn flags_win_over_the_grid() {
        let grid = SlurmSettings {
            cpus: Some(2),
            mem: Some("4G".into()),
            ..Default::default()
        };
        let flags = SlurmSettings {
            mem: Some("8G".into()),
            ..Default::default()
        };
        let merged = flags.over(&grid);
        assert_eq!((merged.cpus, merged.mem.as_deref()), (Some(2), Some("8G")));
    }

    #[test]
    fn the_script_runs_one_cell_and_requeues_it_when_it_stopped_to_resume() {
        let resources = Resources::check(
            &SlurmSettings {
                time: Some("01:00:00".into()),
                concurrency: Some(2),
                partition: Some("short".into()),
                ..Default::default()
            },
            1,
        )
        .unwrap();
        let text = Script {
            exe: Path::new("/opt/siams it's/siams"),
            grid: Path::new("/g/grid.toml"),
            out: Path::new("/runs/table 1"),
            grid_hash: "fnv1a64:0123456789abcdef",
            cells: &[0, 1, 2, 5, 7, 8],
            resources: &resources,
        }
        .text();
        for line in [
            "#SBATCH --array=0-2,5,7-8%2\n",
            "#SBATCH --cpus-per-task=1\n",
            "#SBATCH --time=01:00:00\n",
            "#SBATCH --partition=short\n",
            "#SBATCH --requeue\n",
            "#SBATCH --signal=B:TERM@300\n",
            "#SBATCH --output=/runs/table 1/slurm/logs/task-%a.log\n",
            "'/opt/siams it'\\''s/siams' sweep '/g/grid.toml' --out '/runs/table 1' --cell \
             \"$SLURM_ARRAY_TASK_ID\" --grid-hash fnv1a64:0123456789abcdef --resumable --quiet &\n",
            "if [ \"$status\" -eq 75 ]; then\n",
            "scontrol requeue \"$SLURM_JOB_ID\"\n",
        ] {
            assert!(text.contains(line), "no {line:?} in\n{text}");
        }
        assert!(!text.contains("--gres"), "{text}");
        assert!(text.starts_with("#!/bin/bash\n"));
    }
}
