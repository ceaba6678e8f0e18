//! End to end over the experiment harness: a tiny sweep (2 methods × 2 seeds) trains and
//! evaluates every run, skips finished ones, resumes interrupted ones, and `siams table`,
//! `siams plot` and `siams embed` read what it wrote.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn siams(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_siams"))
        .args(args)
        .output()
        .expect("the siams binary runs")
}

/// Runs `args`, expects success, and parses every stdout line as JSON.
fn lines(args: &[&str]) -> Vec<Value> {
    let output = siams(args);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{args:?} failed: {stderr}");
    String::from_utf8_lossy(&output.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("each line is JSON"))
        .collect()
}

const GRID: &str = r#"
[base]
obs = "state"
total_steps = 128
ppo = { envs = 2, steps = 32, epochs = 1, minibatch_size = 32 }
test = { episodes_per_task = 1, every_updates = 1 }

[grid]
method = ["siams", "naive"]
seed = [1, 2]

[eval]
episodes = 2
"#;

struct TempDir(PathBuf);

impl TempDir {
    /// An empty folder `siams-NAME-PID` in the system's temporary folder, removed on drop.
    fn fresh(name: &str) -> TempDir {
        let dir =
            TempDir(std::env::temp_dir().join(format!("siams-{name}-{}", std::process::id())));
        let _ = std::fs::remove_dir_all(&dir.0);
        std::fs::create_dir_all(&dir.0).unwrap();
        dir
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_tiny_sweep_trains_evaluates_skips_resumes_and_reports() {
    let dir = TempDir::fresh("sweep");
    let grid = dir.0.join("grid.toml");
    std::fs::write(&grid, GRID).unwrap();
    let out = dir.0.join("runs");
    let sweep = || {
        lines(&[
            "sweep",
            path(&grid),
            "--out",
            path(&out),
            "--jobs",
            "2",
            "--quiet",
        ])
    };

    let first = sweep();
    let summary = first.last().unwrap();
    assert_eq!(
        (&summary["runs"], &summary["finished"], &summary["failed"]),
        (&4.into(), &4.into(), &0.into())
    );
    let names = [
        "method-siams_seed-1",
        "method-siams_seed-2",
        "method-naive_seed-1",
        "method-naive_seed-2",
    ];
    for name in names {
        let run = out.join(name);
        for file in [
            "config.json",
            "checkpoint.bin",
            "metrics.jsonl",
            "eval.json",
            "eval-holdout.json",
            "sweep.jsonl",
        ] {
            assert!(run.join(file).exists(), "{name}/{file}");
        }
        let held: Value =
            serde_json::from_str(&std::fs::read_to_string(run.join("eval-holdout.json")).unwrap())
                .unwrap();
        assert_eq!(held["region"], "holdout");
    }
    // sweep.jsonl: each phase's start (with the build that ran it) and end.
    let phases = |name: &str| -> Vec<Value> {
        std::fs::read_to_string(out.join(name).join("sweep.jsonl"))
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect()
    };
    let train_starts = |name: &str| -> Vec<u64> {
        phases(name)
            .iter()
            .filter(|p| p["phase"] == "train" && p["start"] == true)
            .map(|p| p["env_steps"].as_u64().unwrap())
            .collect()
    };
    let first = phases(names[0]);
    let what: Vec<(&str, bool)> = first
        .iter()
        .map(|p| (p["phase"].as_str().unwrap(), p["start"] == true))
        .collect();
    assert_eq!(
        what,
        [
            ("train", true),
            ("train", false),
            ("eval.json", true),
            ("eval.json", false),
            ("eval-holdout.json", true),
            ("eval-holdout.json", false),
        ]
    );
    let build = first[0]["build"].as_str().unwrap();
    assert!(
        build.starts_with("fnv1a64:") && build.len() == "fnv1a64:".len() + 16,
        "{build}"
    );
    assert_eq!(train_starts(names[0]), [0]);
    let before = std::fs::read(out.join(names[0]).join("checkpoint.bin")).unwrap();

    // Everything is finished: nothing runs again.
    let again = sweep();
    assert_eq!(again.last().unwrap()["skipped"], 4);
    assert_eq!(again.len(), 1, "no run line: {again:?}");

    // A collected copy of a run's results (no checkpoint) is finished too.
    let kept = out.join(names[3]).join("checkpoint.bin");
    let aside = dir.0.join("checkpoint-aside.bin");
    std::fs::rename(&kept, &aside).unwrap();
    assert_eq!(sweep().last().unwrap()["skipped"], 4);
    std::fs::rename(&aside, &kept).unwrap();

    // A run interrupted before its evaluation resumes (training is done) and is evaluated; a
    // start killed before its first checkpoint starts afresh, without its stale metrics.
    std::fs::remove_file(out.join(names[1]).join("eval-holdout.json")).unwrap();
    let fresh = out.join(names[2]);
    for file in ["checkpoint.bin", "eval.json", "eval-holdout.json"] {
        std::fs::remove_file(fresh.join(file)).unwrap();
    }
    std::fs::write(fresh.join("metrics.jsonl"), "{\"update\": 99}\n").unwrap();
    let resumed = sweep();
    assert_eq!(resumed.last().unwrap()["finished"], 2, "{resumed:?}");
    assert!(out.join(names[1]).join("eval-holdout.json").exists());
    // The resumed run's log shows both starts: the first from 0, the second where it stood.
    let starts = train_starts(names[1]);
    assert_eq!(starts.len(), 2, "{starts:?}");
    assert_eq!(starts[0], 0);
    assert!(starts[1] > 0, "{starts:?}");
    let metrics = std::fs::read_to_string(fresh.join("metrics.jsonl")).unwrap();
    assert_eq!(
        metrics.lines().count(),
        2,
        "two updates, no stale line: {metrics}"
    );
    // The same seed gives the same run.
    assert_eq!(
        std::fs::read(out.join(names[0]).join("checkpoint.bin")).unwrap(),
        before
    );

    // A grid that changed a started run's config is refused; a changed budget is not.
    std::fs::write(
        &grid,
        GRID.replace("episodes_per_task = 1", "episodes_per_task = 2"),
    )
    .unwrap();
    let output = siams(&["sweep", path(&grid), "--out", path(&out), "--quiet"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("another config"));
    std::fs::write(&grid, GRID).unwrap();

    // The table: two rows (the methods), two seeds a cell, both spec regions. Regression: a
    // copy of a run folder counted as another seed; it is the same run, skipped with a word.
    let copy = out.join(format!("{}.bak", names[0]));
    std::fs::create_dir_all(&copy).unwrap();
    for entry in std::fs::read_dir(out.join(names[0])).unwrap().flatten() {
        if entry.path().is_file() {
            std::fs::copy(entry.path(), copy.join(entry.file_name())).unwrap();
        }
    }
    let output = siams(&["table", "--runs", path(&out), "--json"]);
    assert!(
        String::from_utf8_lossy(&output.stderr).contains("the same run as"),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    std::fs::remove_dir_all(&copy).unwrap();
    let table = lines(&["table", "--runs", path(&out), "--json"]);
    let table = &table[0];
    assert_eq!(table["row_keys"], serde_json::json!(["method"]));
    assert_eq!(table["rows"].as_array().unwrap().len(), 2);
    assert_eq!(table["rows"][0]["keys"]["method"], "siams");
    assert_eq!(table["rows"][1]["cells"]["nav1"]["holdout"]["n"], 2);
    let with_copy: Value =
        serde_json::from_str(String::from_utf8_lossy(&output.stdout).trim()).unwrap();
    assert_eq!(with_copy["rows"], table["rows"], "the copy changed nothing");
    let markdown = siams(&["table", "--runs", path(&out)]);
    let markdown = String::from_utf8_lossy(&markdown.stdout);
    assert!(
        markdown.starts_with("| method | nav1 | nav1 held-out specs |"),
        "{markdown}"
    );

    // The figures.
    let figures_dir = dir.0.join("figures");
    let figures = lines(&["plot", "--runs", path(&out), "--out", path(&figures_dir)]);
    let kinds: Vec<&str> = figures
        .iter()
        .filter_map(|f| f["figure"].as_str())
        .collect();
    assert_eq!(kinds, ["curves", "heatmap", "heatmap"], "{figures:?}");
    for f in &figures {
        let file = PathBuf::from(f["png"].as_str().unwrap());
        assert!(std::fs::metadata(&file).unwrap().len() > 100, "{file:?}");
        assert!(f["svg"].is_null(), "no SVG unless asked: {f}");
        assert!(!file.with_extension("svg").exists());
    }
    // SVG on request, beside the same PNGs.
    let with_svg = lines(&[
        "plot",
        "--runs",
        path(&out),
        "--out",
        path(&figures_dir),
        "--svg",
    ]);
    assert_eq!(with_svg.len(), figures.len());
    for (f, again) in figures.iter().zip(&with_svg) {
        assert_eq!(f["png"], again["png"]);
        let file = PathBuf::from(again["svg"].as_str().unwrap());
        assert!(std::fs::metadata(&file).unwrap().len() > 100, "{file:?}");
    }

    // Fig. 6 from one checkpoint.
    let embed_dir = dir.0.join("embed");
    let checkpoint = out.join(names[0]).join("checkpoint.bin");
    let embedded = lines(&[
        "embed",
        "--checkpoint",
        path(&checkpoint),
        "--episodes",
        "3",
        "--out",
        path(&embed_dir),
    ]);
    let points = embedded[0]["points"].as_u64().unwrap();
    assert!(points >= 3, "{embedded:?}");
    let csv = std::fs::read_to_string(embed_dir.join("embed.csv")).unwrap();
    assert_eq!(csv.lines().count() as u64, points + 1);
    assert!(csv.starts_with("episode,step,next_symbol,"));
    for figure in ["fig6a.png", "fig6a.svg", "embed.json"] {
        assert!(embed_dir.join(figure).exists(), "{figure}");
    }

    // A raised budget trains every run on and evaluates it again.
    std::fs::write(
        &grid,
        GRID.replace("total_steps = 128", "total_steps = 192"),
    )
    .unwrap();
    let longer = sweep();
    assert_eq!(longer.last().unwrap()["finished"], 4, "{longer:?}");
    let config: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join(names[0]).join("config.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(config["total_steps"], 192);
    assert_eq!(sweep().last().unwrap()["skipped"], 4);
}

/// Regression: a run stops up to one rollout past its budget (100 steps at 64 a rollout: 128),
/// and a sweep killed while evaluating it resumed it with `--steps 100`, which `siams train`
/// refused as "below the 128 steps this run has done": the run failed and was never evaluated.
#[test]
fn a_run_killed_while_evaluating_is_evaluated_when_the_sweep_resumes() {
    let dir = TempDir::fresh("evalkill");
    let grid = dir.0.join("grid.toml");
    let text = GRID
        .replace("total_steps = 128", "total_steps = 100")
        .replace(r#"method = ["siams", "naive"]"#, r#"method = ["siams"]"#)
        .replace("seed = [1, 2]", "seed = [1]");
    std::fs::write(&grid, text).unwrap();
    let out = dir.0.join("runs");
    let sweep = || lines(&["sweep", path(&grid), "--out", path(&out), "--quiet"]);
    assert_eq!(sweep().last().unwrap()["finished"], 1);
    let run = out.join("method-siams_seed-1");
    let trained = std::fs::read_to_string(run.join("metrics.jsonl")).unwrap();
    assert_eq!(
        trained.lines().count(),
        2,
        "two updates of 64 steps reach 100"
    );

    // Killed during the evaluation: the checkpoint is there, the evaluations are not.
    for file in ["eval.json", "eval-holdout.json"] {
        std::fs::remove_file(run.join(file)).unwrap();
    }
    let again = sweep();
    assert_eq!(again.last().unwrap()["finished"], 1, "{again:?}");
    assert_eq!(again.last().unwrap()["failed"], 0, "{again:?}");
    assert!(run.join("eval.json").exists() && run.join("eval-holdout.json").exists());
    // Nothing trained again: the same two updates.
    assert_eq!(
        std::fs::read_to_string(run.join("metrics.jsonl")).unwrap(),
        trained
    );

    // A budget the run trained past is still refused (64: its second update began at 64).
    let output = siams(&[
        "train",
        "--resume",
        "--steps",
        "64",
        "--out",
        path(&run),
        "--quiet",
    ]);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&output.stderr).contains("trained past that budget"),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// `siams train` checkpoints at `fresh_episodes_every`'s updates, so a run stopped there and
/// resumed writes the metrics of the run that never stopped (timings aside).
#[test]
fn a_run_stopped_and_resumed_at_fresh_episodes_writes_the_same_metrics() {
    let dir = TempDir::fresh("fresh");
    let config = dir.0.join("config.json");
    std::fs::write(
        &config,
        r#"{"obs":"state","seed":3,"fresh_episodes_every":2,
            "ppo":{"envs":2,"steps":16,"epochs":1,"minibatch_size":16},
            "test":{"episodes_per_task":1,"every_updates":3}}"#,
    )
    .unwrap();
    let train = |out: &Path, more: &[&str]| {
        let mut args = vec!["train", "--out", path(out), "--quiet"];
        args.extend_from_slice(more);
        lines(&args)
    };
    let (straight, stopped) = (dir.0.join("straight"), dir.0.join("stopped"));
    train(&straight, &["--config", path(&config), "--steps", "128"]);
    // Stopped after update 2 (a fresh-episode point), then resumed to the same budget.
    train(&stopped, &["--config", path(&config), "--steps", "64"]);
    train(&stopped, &["--resume", "--steps", "128"]);
    let metrics = |run: &Path| -> Vec<Value> {
        std::fs::read_to_string(run.join("metrics.jsonl"))
            .unwrap()
            .lines()
            .map(|l| {
                let mut m: Value = serde_json::from_str(l).unwrap();
                for timing in ["sps", "rollout_seconds", "update_seconds", "test_seconds"] {
                    m.as_object_mut().unwrap().remove(timing);
                }
                m
            })
            .collect()
    };
    let (a, b) = (metrics(&straight), metrics(&stopped));
    assert_eq!(a.len(), 4);
    assert_eq!(a, b);
}

#[test]
fn bad_grids_and_folders_are_refused() {
    let dir = TempDir::fresh("badgrid");
    let grid = dir.0.join("grid.toml");
    std::fs::write(&grid, "[grid]\nmethod = [\"siams\", \"banana\"]\n").unwrap();
    let output = siams(&["sweep", path(&grid), "--out", path(&dir.0.join("runs"))]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("banana"));
    let output = siams(&["table", "--runs", path(&dir.0.join("nowhere"))]);
    assert_eq!(output.status.code(), Some(2));
    let output = siams(&["embed", "--checkpoint", path(&grid), "--out", path(&dir.0)]);
    assert_eq!(output.status.code(), Some(2));
}

/// A one-run grid of `GRID`'s tiny runs (SIAMS, seed 1) in `dir`, and its sweep folder.
fn one_run_grid(dir: &TempDir) -> (PathBuf, PathBuf) {
    let grid = dir.0.join("grid.toml");
    let text = GRID
        .replace(r#"method = ["siams", "naive"]"#, r#"method = ["siams"]"#)
        .replace("seed = [1, 2]", "seed = [1]");
    std::fs::write(&grid, text).unwrap();
    (grid, dir.0.join("runs"))
}

/// Rewrites the grid file at `grid` with `from` replaced by `to`.
fn edit_grid(grid: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(grid).unwrap();
    assert!(text.contains(from), "the grid has no `{from}`");
    std::fs::write(grid, text.replace(from, to)).unwrap();
}

/// Every file under `dir` (relative path → bytes), lock files aside.
fn snapshot(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut files = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(at) = stack.pop() {
        for entry in std::fs::read_dir(&at).unwrap().flatten() {
            let p = entry.path();
            if p.is_dir() {
                stack.push(p);
            } else if !p.file_name().unwrap().to_string_lossy().ends_with(".lock") {
                files.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    files
}

/// Runs `args`, expects exit status 2, and returns its stderr.
fn refused(args: &[&str]) -> String {
    let output = siams(args);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    stderr
}

/// Regression: `seed = [1, 1]` planned two runs into one folder, and the second's fresh start
/// removed the finished first run's files.
#[test]
fn a_grid_whose_cells_would_share_a_folder_is_refused_before_anything_runs() {
    let dir = TempDir::fresh("sharedcell");
    let (grid, out) = one_run_grid(&dir);
    assert_eq!(
        lines(&["sweep", path(&grid), "--out", path(&out), "--quiet"])
            .last()
            .unwrap()["finished"],
        1
    );
    let before = snapshot(&out);
    edit_grid(&grid, "seed = [1]", "seed = [1, 1]");
    for dry in [true, false] {
        let mut args = vec!["sweep", path(&grid), "--out", path(&out), "--quiet"];
        if dry {
            args.push("--dry-run");
        }
        let message = refused(&args);
        assert!(
            message.contains("share the folder method-siams_seed-1"),
            "{message}"
        );
    }
    assert_eq!(snapshot(&out), before);
}

/// Regression: an evaluation size only `siams eval` checked passed `--dry-run` and failed
/// every run after its training.
#[test]
fn a_grid_whose_evaluations_would_fail_is_refused_when_planned() {
    let dir = TempDir::fresh("badeval");
    let (grid, out) = one_run_grid(&dir);
    edit_grid(&grid, "episodes = 2", "episodes = 1000000");
    let message = refused(&["sweep", path(&grid), "--out", path(&out), "--dry-run"]);
    assert!(message.contains("eval.episodes"), "{message}");
    assert!(!out.exists(), "nothing was written");
}

/// Regression: two sweeps on one `--out` each deleted the other's files before one lost the
/// folder lock. A sweep now takes the folder's `.sweep.lock` before it reads anything.
#[test]
fn a_second_sweep_on_the_same_folder_is_refused_and_touches_nothing() {
    let dir = TempDir::fresh("twosweeps");
    let (grid, out) = one_run_grid(&dir);
    lines(&["sweep", path(&grid), "--out", path(&out), "--quiet"]);
    // A start killed before its first checkpoint, which a sweep's fresh start would move aside.
    let run = out.join("method-siams_seed-1");
    std::fs::remove_file(run.join("checkpoint.bin")).unwrap();
    std::fs::remove_file(run.join("eval.json")).unwrap();
    let before = snapshot(&out);
    // The first sweep, still running (its lock held).
    let lock = std::fs::File::create(out.join(".sweep.lock")).unwrap();
    lock.try_lock().unwrap();
    let message = refused(&["sweep", path(&grid), "--out", path(&out), "--quiet"]);
    assert!(message.contains("another sweep is running"), "{message}");
    assert_eq!(snapshot(&out), before);
    drop(lock);
    // Alone, it starts the run again, keeping what the killed start left in stale-1.
    lines(&["sweep", path(&grid), "--out", path(&out), "--quiet"]);
    for file in [
        "metrics.jsonl",
        "config.json",
        "sweep-config.json",
        "eval-holdout.json",
    ] {
        assert_eq!(
            std::fs::read(run.join("stale-1").join(file)).unwrap(),
            before[&PathBuf::from("method-siams_seed-1").join(file)],
            "{file}"
        );
    }
    assert!(run.join("checkpoint.bin").exists() && run.join("eval.json").exists());
}

/// Regression: after `kill -TERM` of a sweep its `siams train` child ran on, and a sweep
/// restarted at once deleted that live run's files before failing on its lock. The sweep now
/// waits for the run folder's lock before it reads the run's status or touches a file.
#[test]
fn a_restarted_sweep_waits_for_a_run_still_in_progress() {
    let dir = TempDir::fresh("liverun");
    let (grid, out) = one_run_grid(&dir);
    lines(&["sweep", path(&grid), "--out", path(&out), "--quiet"]);
    let run = out.join("method-siams_seed-1");
    std::fs::remove_file(run.join("checkpoint.bin")).unwrap();
    std::fs::remove_file(run.join("eval.json")).unwrap();
    let before = snapshot(&out);
    // The live run of the stopped sweep holds its folder's lock.
    let live = std::fs::File::create(run.join(".lock")).unwrap();
    live.try_lock().unwrap();
    let mut sweep = Command::new(env!("CARGO_BIN_EXE_siams"))
        .args(["sweep", path(&grid), "--out", path(&out), "--quiet"])
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Its stderr, line by line, until it says it waits (however slowly the machine starts it).
    let (said, heard) = std::sync::mpsc::channel();
    let stderr = std::io::BufReader::new(sweep.stderr.take().unwrap());
    let reader = std::thread::spawn(move || {
        use std::io::BufRead;
        let mut all = String::new();
        for line in stderr.lines().map_while(Result::ok) {
            let waits = line.contains("waiting for the run in");
            all.push_str(&line);
            all.push('\n');
            if waits {
                let _ = said.send(());
            }
        }
        all
    });
    let waited = heard.recv_timeout(std::time::Duration::from_secs(120));
    let during = snapshot(&out);
    let grid_copy = PathBuf::from("grid.toml");
    let unchanged = |snap: &std::collections::BTreeMap<PathBuf, Vec<u8>>| {
        snap.iter()
            .filter(|(p, _)| **p != grid_copy)
            .map(|(p, b)| (p.clone(), b.clone()))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        unchanged(&during),
        unchanged(&before),
        "files moved while the run was live"
    );
    drop(live);
    let status = sweep.wait().unwrap();
    let stderr = reader.join().unwrap();
    assert!(waited.is_ok(), "the sweep never said it waits: {stderr}");
    assert!(status.success(), "{stderr}");
    assert!(run.join("checkpoint.bin").exists() && run.join("eval.json").exists());
}

/// Regression: a finished run kept without its checkpoint (as `docs/results/runs` keeps them)
/// was wiped and trained again when the grid's budget was lowered.
#[test]
fn a_finished_run_without_its_checkpoint_is_kept_when_the_budget_changes() {
    let dir = TempDir::fresh("nockp");
    let (grid, out) = one_run_grid(&dir);
    lines(&["sweep", path(&grid), "--out", path(&out), "--quiet"]);
    let run = out.join("method-siams_seed-1");
    std::fs::remove_file(run.join("checkpoint.bin")).unwrap();
    let before = snapshot(&out);
    edit_grid(&grid, "total_steps = 128", "total_steps = 64");
    let message = refused(&["sweep", path(&grid), "--out", path(&out), "--quiet"]);
    assert!(
        message.contains("evaluated at 128 steps and no checkpoint"),
        "{message}"
    );
    assert_eq!(snapshot(&out), before);
}

/// Regression: an arm run placed where a nav1 grid expects its run was resumed, evaluated and
/// reported as the nav1 run; and `train --resume` with the arm's checkpoint in a nav1 folder
/// rewrote its config.json and appended arm updates to its metrics.
#[test]
fn a_run_of_another_config_in_a_runs_folder_is_refused_naming_both() {
    let dir = TempDir::fresh("adopt");
    let (grid, out) = one_run_grid(&dir);
    let arm_grid = dir.0.join("arm.toml");
    std::fs::write(
        &arm_grid,
        std::fs::read_to_string(&grid)
            .unwrap()
            .replace("[base]", "[base]\nscenario = \"arm\""),
    )
    .unwrap();
    let arm_out = dir.0.join("arm-runs");
    lines(&["sweep", path(&arm_grid), "--out", path(&arm_out), "--quiet"]);
    lines(&["sweep", path(&grid), "--out", path(&out), "--quiet"]);
    let (arm_run, run) = (
        arm_out.join("method-siams_seed-1"),
        out.join("method-siams_seed-1"),
    );

    // The arm's checkpoint in the nav1 run's folder.
    let before = snapshot(&out);
    let nav_checkpoint = std::fs::read(run.join("checkpoint.bin")).unwrap();
    std::fs::copy(arm_run.join("checkpoint.bin"), run.join("checkpoint.bin")).unwrap();
    let message = refused(&[
        "train",
        "--resume",
        "--steps",
        "256",
        "--out",
        path(&run),
        "--quiet",
    ]);
    assert!(
        message.contains("another run") && message.contains("scenario \"arm\" here, \"nav1\""),
        "{message}"
    );
    std::fs::write(run.join("checkpoint.bin"), &nav_checkpoint).unwrap();
    assert_eq!(snapshot(&out), before);

    // The arm's whole folder, without its sweep-config.json, where the nav1 run goes.
    std::fs::remove_dir_all(&run).unwrap();
    std::fs::create_dir_all(&run).unwrap();
    for file in [
        "config.json",
        "checkpoint.bin",
        "metrics.jsonl",
        "eval.json",
        "eval-holdout.json",
    ] {
        std::fs::copy(arm_run.join(file), run.join(file)).unwrap();
    }
    let before = snapshot(&out);
    let message = refused(&["sweep", path(&grid), "--out", path(&out), "--quiet"]);
    assert!(
        message.contains("another config")
            && message.contains("scenario \"arm\" here, \"nav1\" in the grid"),
        "{message}"
    );
    assert_eq!(snapshot(&out), before);

    // Files that cannot say which run they are: refused too.
    std::fs::remove_file(run.join("config.json")).unwrap();
    let message = refused(&["sweep", path(&grid), "--out", path(&out), "--quiet"]);
    assert!(message.contains("cannot"), "{message}");
}
