//! Runs that stop when asked (issue 28): `siams train` on SIGTERM checkpoints at the next
//! fresh-episode point and exits 75, and the resumed run ends with the bytes of one that never
//! stopped; a second Ctrl-C stops at once. And what `siams sweep --cell` and `--slurm` refuse:
//! a cell out of range, a grid changed since submission, a second task of a running cell,
//! resources sbatch would refuse, a missing sbatch.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;
use common::{metrics, signal};

/// An arm run of 40 updates of 64 steps, resumable every 8 updates.
const CONFIG: &str = r#"{"scenario": "arm", "obs": "state", "total_steps": 2560,
  "fresh_episodes_every": 8, "threads": 1,
  "ppo": {"envs": 2, "steps": 32, "epochs": 1, "minibatch_size": 32},
  "test": {"episodes_per_task": 1, "every_updates": 5}}"#;

/// A grid of two such runs.
const GRID: &str = r#"
[base]
scenario = "arm"
obs = "state"
total_steps = 2560
fresh_episodes_every = 8
ppo = { envs = 2, steps = 32, epochs = 1, minibatch_size = 32 }
test = { episodes_per_task = 1, every_updates = 5 }

[grid]
seed = [1, 2]

[eval]
episodes = 1
"#;

/// A folder of its own under the temporary folder, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("siams-stop-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn siams() -> Command {
    Command::new(env!("CARGO_BIN_EXE_siams"))
}

fn spawn(command: &mut Command) -> Child {
    command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `siams train --config CONFIG --out OUT --quiet`.
fn train(config: &Path, out: &Path) -> Command {
    let mut command = siams();
    command
        .args(["train", "--quiet", "--config"])
        .arg(config)
        .arg("--out")
        .arg(out);
    command
}

/// Waits until the run in `folder` has logged `n` updates.
fn wait_for_updates(folder: &Path, n: usize) {
    let until = Instant::now() + Duration::from_secs(120);
    loop {
        let lines = std::fs::read_to_string(folder.join("metrics.jsonl"))
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if lines >= n {
            return;
        }
        assert!(Instant::now() < until, "the run never logged {n} updates");
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn a_run_stopped_by_sigterm_resumes_into_the_run_that_never_stopped() {
    let scratch = Scratch::new("train");
    let config = scratch.0.join("config.json");
    std::fs::write(&config, CONFIG).unwrap();
    let whole = scratch.0.join("whole");
    let output = train(&config, &whole).output().unwrap();
    assert!(output.status.success(), "{}", text(&output.stderr));

    let stopped = scratch.0.join("stopped");
    let child = spawn(&mut train(&config, &stopped));
    wait_for_updates(&stopped, 2);
    signal(child.id(), "TERM", false);
    let output: Output = child.wait_with_output().unwrap();
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(75), "{stderr}");
    assert!(stderr.contains("stopped on request at update"), "{stderr}");
    let line: Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(
        (&line["interrupted"], &line["exact"]),
        (&true.into(), &true.into())
    );
    let updates = line["updates"].as_u64().unwrap();
    assert!(
        updates.is_multiple_of(8) && updates < 40,
        "stopped at update {updates}"
    );
    let logged = std::fs::read_to_string(stopped.join("metrics.jsonl")).unwrap();
    assert_eq!(
        logged.lines().count() as u64,
        updates,
        "the checkpoint holds every update"
    );

    let output = siams()
        .args(["train", "--quiet", "--resume", "--out"])
        .arg(&stopped)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", text(&output.stderr));
    for file in ["checkpoint.bin", "config.json"] {
        assert!(
            std::fs::read(whole.join(file)).unwrap() == std::fs::read(stopped.join(file)).unwrap(),
            "{file} differs from the run that never stopped"
        );
    }
    let read = |dir: &Path| metrics(&std::fs::read(dir.join("metrics.jsonl")).unwrap());
    assert_eq!(read(&whole), read(&stopped));
}

#[test]
fn a_second_ctrl_c_stops_at_once_and_the_run_resumes_from_its_last_checkpoint() {
    let scratch = Scratch::new("ctrl-c");
    // Never at a fresh-episode point within the test: 1,000 updates apart.
    let config = scratch.0.join("config.json");
    std::fs::write(
        &config,
        CONFIG.replace(
            "\"fresh_episodes_every\": 8",
            "\"fresh_episodes_every\": 1000",
        ),
    )
    .unwrap();
    let out = scratch.0.join("run");
    let child = spawn(&mut train(&config, &out));
    wait_for_updates(&out, 2);
    signal(child.id(), "INT", false);
    // The first asks for the next fresh-episode point, and says so.
    std::thread::sleep(Duration::from_millis(300));
    signal(child.id(), "INT", false);
    let output = child.wait_with_output().unwrap();
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("Ctrl-C again stops at once"), "{stderr}");
    assert!(
        !out.join("checkpoint.bin").exists(),
        "no checkpoint before update 1000"
    );
}

/// `siams sweep GRID --out OUT ARGS…`.
fn sweep(grid: &Path, out: &Path, args: &[&str]) -> Command {
    let mut command = siams();
    command
        .arg("sweep")
        .arg(grid)
        .arg("--out")
        .arg(out)
        .args(args)
        .arg("--quiet");
    command
}

/// Runs `command` and returns its exit status and stderr.
fn refused(command: &mut Command) -> (Option<i32>, String) {
    let output = command.output().unwrap();
    (output.status.code(), text(&output.stderr))
}

#[test]
fn a_cell_task_refuses_a_cell_out_of_range_a_changed_grid_and_a_cell_already_running() {
    let scratch = Scratch::new("cell");
    let grid = scratch.0.join("grid.toml");
    std::fs::write(&grid, GRID).unwrap();
    let out = scratch.0.join("out");
    let (code, stderr) = refused(&mut sweep(&grid, &out, &["--cell", "2"]));
    assert_eq!(code, Some(2));
    assert!(
        stderr.contains("--cell 2: the grid has 2 cells (0 to 1)"),
        "{stderr}"
    );
    let (code, stderr) = refused(&mut sweep(
        &grid,
        &out,
        &["--cell", "0", "--grid-hash", "fnv1a64:0000000000000000"],
    ));
    assert_eq!(code, Some(2));
    assert!(
        stderr.contains("changed since the grid was submitted"),
        "{stderr}"
    );
    assert!(
        !out.join("seed-1").exists(),
        "nothing written for a refused task"
    );

    let first = spawn(&mut sweep(&grid, &out, &["--cell", "0"]));
    wait_for_updates(&out.join("seed-1"), 1);
    let (code, stderr) = refused(&mut sweep(&grid, &out, &["--cell", "0"]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("another sweep or array task is running the cell"),
        "{stderr}"
    );
    let output = first.wait_with_output().unwrap();
    assert!(output.status.success(), "{}", text(&output.stderr));
    let summary: Value =
        serde_json::from_str(text(&output.stdout).lines().last().unwrap()).unwrap();
    assert_eq!(
        (&summary["runs"], &summary["finished"]),
        (&1.into(), &1.into())
    );
    assert!(out.join("seed-1/eval.json").exists() && !out.join("seed-2").exists());

    let status = siams()
        .args(["sweep", "status"])
        .arg(&out)
        .output()
        .unwrap();
    // The copy of the grid is a whole sweep's (or a submission's) to write.
    assert_eq!(status.status.code(), Some(2), "{}", text(&status.stderr));
    let output = sweep(&grid, &out, &[]).output().unwrap();
    assert!(output.status.success(), "{}", text(&output.stderr));
    let status = siams()
        .args(["sweep", "status", "--json"])
        .arg(&out)
        .output()
        .unwrap();
    let rows: Vec<Value> = text(&status.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows[0]["state"], "done", "{rows:?}");
    assert!(rows[0]["success"].is_number(), "{rows:?}");
    assert_eq!(rows[2]["states"]["done"], 2, "{rows:?}");
}

#[test]
fn a_submission_refuses_what_sbatch_would_and_writes_a_script_on_a_dry_run() {
    let scratch = Scratch::new("submit");
    let grid = scratch.0.join("grid.toml");
    std::fs::write(&grid, GRID).unwrap();
    let out = scratch.0.join("out");
    for (flags, says) in [
        (&["--slurm-time", "4 hours"][..], "slurm time = \"4 hours\""),
        (&["--slurm-gpus", "2"][..], "0 or 1 GPU"),
        (&["--slurm-mem", "lots"][..], "slurm mem"),
        (
            &["--slurm-time", "2", "--slurm-signal-seconds", "600"][..],
            "not shorter than the time limit",
        ),
    ] {
        let mut args = vec!["--slurm"];
        args.extend(flags);
        let (code, stderr) = refused(&mut sweep(&grid, &out, &args));
        assert_eq!(code, Some(2), "{flags:?}: {stderr}");
        assert!(stderr.contains(says), "{flags:?}: {stderr}");
    }
    // No sbatch on PATH: the message names the package.
    let (code, stderr) = refused(sweep(&grid, &out, &["--slurm"]).env("PATH", "/nonexistent"));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("slurm-client"), "{stderr}");

    let output = sweep(
        &grid,
        &out,
        &["--slurm", "--dry-run", "--slurm-concurrency", "1"],
    )
    .output()
    .unwrap();
    assert!(output.status.success(), "{}", text(&output.stderr));
    let line: Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(line["cells"], serde_json::json!([0, 1]));
    let script = std::fs::read_to_string(out.join("slurm/array.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=0-1%1\n"), "{script}");
    assert!(script.contains("--cell \"$SLURM_ARRAY_TASK_ID\" --grid-hash fnv1a64:"));
    // The script passes bash's own check.
    let check = Command::new("bash")
        .arg("-n")
        .arg(out.join("slurm/array.sbatch"))
        .output()
        .unwrap();
    assert!(check.status.success(), "{}", text(&check.stderr));
    assert!(
        !out.join("slurm/submissions.jsonl").exists(),
        "a dry run submits nothing"
    );
}
