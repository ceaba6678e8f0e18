//! What the sweep tests share: the files of a sweep's folder, and how two folders may differ.
//! (A module of each test binary that declares `mod common;`; not every one uses all of it.)
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use serde_json::Value;

/// The metrics fields that are wall-clock timings, which no two runs share.
pub const TIMINGS: [&str; 4] = ["sps", "rollout_seconds", "update_seconds", "test_seconds"];
/// What a fresh start may move into a run's `stale-N` folder.
pub const MOVED_ASIDE: [&str; 5] = [
    "metrics.jsonl",
    "config.json",
    "sweep-config.json",
    "eval.json",
    "eval-holdout.json",
];

/// Sends `SIG<name>` to `pid`, or to its process group.
pub fn signal(pid: u32, name: &str, group: bool) {
    let target = if group {
        format!("-{pid}")
    } else {
        pid.to_string()
    };
    // A process that has ended (a zombie until it is waited for) takes the signal silently.
    let _ = Command::new("kill")
        .args([format!("-{name}").as_str(), "--", &target])
        .stderr(Stdio::null())
        .status();
}

/// Every file under `dir`: its path relative to `dir` → its bytes.
pub fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut found = BTreeMap::new();
    let mut folders = vec![dir.to_path_buf()];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                folders.push(path);
            } else {
                let bytes = std::fs::read(&path).unwrap();
                found.insert(path.strip_prefix(dir).unwrap().to_path_buf(), bytes);
            }
        }
    }
    found
}

/// A metrics file's lines as JSON, timings removed.
pub fn metrics(bytes: &[u8]) -> Vec<Value> {
    String::from_utf8_lossy(bytes)
        .lines()
        .map(|line| {
            let mut m: Value = serde_json::from_str(line).unwrap_or_else(|_| line.into());
            if let Some(fields) = m.as_object_mut() {
                for timing in TIMINGS {
                    fields.remove(timing);
                }
            }
            m
        })
        .collect()
}

/// What is wrong with the `sweep.jsonl` of a run: every line must be JSON, every phase start
/// must name the build, and every folder a fresh start moved files into must hold them.
pub fn sweep_log_problems(run: &Path, bytes: &[u8]) -> Vec<String> {
    let mut problems = Vec::new();
    let mut train_starts = 0;
    for line in String::from_utf8_lossy(bytes).lines() {
        let Ok(record) = serde_json::from_str::<Value>(line) else {
            problems.push(format!(
                "{}/sweep.jsonl: a broken line {line:?}",
                run.display()
            ));
            continue;
        };
        if record["start"] == true {
            train_starts += usize::from(record["phase"] == "train");
            if !record["build"]
                .as_str()
                .is_some_and(|b| b.starts_with("fnv1a64:"))
            {
                problems.push(format!("{}/sweep.jsonl: no build in {line}", run.display()));
            }
        }
        if let Some(moved) = record["moved_aside"].as_array() {
            let to = run.join(record["to"].as_str().unwrap_or("?"));
            for file in moved.iter().filter_map(Value::as_str) {
                if !to.join(file).exists() {
                    problems.push(format!("{line}: {} is not there", to.join(file).display()));
                }
            }
        }
    }
    if train_starts == 0 {
        problems.push(format!("{}/sweep.jsonl records no start", run.display()));
    }
    problems
}

/// What the runs' `sweep.jsonl` in `out` record, counted: phase starts, folders moved aside,
/// removals of temporaries (what a trial exercised).
pub fn what_the_logs_say(out: &Path) -> String {
    let mut counts = BTreeMap::<String, usize>::new();
    for (path, bytes) in files(out) {
        if !path.ends_with("sweep.jsonl") {
            continue;
        }
        for line in String::from_utf8_lossy(&bytes).lines() {
            let record: Value = serde_json::from_str(line).unwrap_or_default();
            let key = match &record["phase"] {
                Value::String(phase) if record["start"] == true => format!("{phase} starts"),
                Value::String(_) => continue,
                _ => record
                    .as_object()
                    .and_then(|r| r.keys().next().cloned())
                    .unwrap_or_default(),
            };
            *counts.entry(key).or_default() += 1;
        }
    }
    format!("{counts:?}")
}

/// How the interrupted sweep's folder `b` differs from the undisturbed one's `a`, apart from
/// what may differ:
///
/// - `stale-N/` folders: a start killed before its run's first checkpoint leaves metrics and
///   configs but no checkpoint; the next start moves them there instead of removing them (a
///   sweep removes no file it did not write), so only files of that list may be in them;
/// - the sweep's own records, `sweep.jsonl` (each phase's start and end, with wall times: an
///   interrupted sweep has more starts, some without an end) and `train.log` (the children's
///   output: timings, and every start's lines), checked by [`sweep_log_problems`] instead;
/// - `metrics.jsonl`'s timing fields ([`TIMINGS`]): compared line by line without them;
/// - the `slurm/` folder of a submission (its script, logs and job ids), in `b` only.
///
/// Everything else is compared byte for byte: `checkpoint.bin` too, which holds the config,
/// the counters, the curriculum's tests (no wall times), the RNG position, and the weights
/// and Adam's moments keyed by parameter ids the trainer numbers 0, 1, … (not burn's random
/// ones), so a run resumed at a fresh-episode point writes the very bytes of one that never
/// stopped.
pub fn differences(a: &Path, b: &Path) -> Vec<String> {
    let (before, after) = (files(a), files(b));
    let mut problems = Vec::new();
    for (path, bytes) in &after {
        if path.starts_with("slurm") {
            continue;
        }
        let name = path.file_name().unwrap().to_string_lossy();
        let in_stale = path
            .components()
            .any(|c| c.as_os_str().to_string_lossy().starts_with("stale-"));
        if in_stale {
            if !MOVED_ASIDE.contains(&name.as_ref()) {
                problems.push(format!(
                    "{}: not a file a fresh start moves",
                    path.display()
                ));
            }
            continue;
        }
        if name == "sweep.jsonl" {
            problems.extend(sweep_log_problems(&b.join(path.parent().unwrap()), bytes));
        }
        let Some(wanted) = before.get(path) else {
            problems.push(format!("{}: not in the undisturbed sweep", path.display()));
            continue;
        };
        let same = match name.as_ref() {
            "sweep.jsonl" | "train.log" => true,
            "metrics.jsonl" => metrics(bytes) == metrics(wanted),
            _ => bytes == wanted,
        };
        if !same {
            problems.push(format!("{}: differs", path.display()));
        }
    }
    for path in before.keys().filter(|p| !after.contains_key(*p)) {
        problems.push(format!("{}: missing", path.display()));
    }
    problems
}
