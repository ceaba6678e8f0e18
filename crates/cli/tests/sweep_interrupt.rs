//! Issue 27's property: a sweep interrupted at random points and restarted ends with every
//! run's files complete and equal to those of a sweep that was never disturbed.
//!
//! Each trial starts `siams sweep` on a folder of its own, and after a random delay sends
//! SIGKILL or SIGTERM either to the sweep alone (its `siams train` or `siams eval` child runs
//! on, orphaned, as after `kill PID`) or to its whole process group (the child dies with it,
//! as on a terminal's Ctrl-C or a closed session); in some trials a second sweep starts on
//! the same folder meanwhile, which must be refused or wait and disturb nothing. It does that
//! a random number of times, lets a last sweep run to the end, and compares the folder with
//! the undisturbed sweep's. The schedules come from a fixed seed, so a failure names a
//! schedule to replay (the delays are wall-clock times, so a replay lands near, not exactly
//! at, the same points). `SIAMS_INTERRUPT_TRIALS=N` runs N trials, however long they take,
//! instead of at most [`TRIALS`] within [`WITHIN_SECONDS`].

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;
use common::{differences, signal, what_the_logs_say};

/// Two arm runs (the scenario with the fewest evaluation tasks: 9 of 500 steps, where nav1
/// has 64) of five updates of 64 steps: checkpoints at updates 2 and 4 (the fresh-episode
/// points, so a resumed run is the run that never stopped) and at the end, a curriculum test
/// at update 3, between two checkpoints, and both evaluations.
const GRID: &str = r#"
[base]
scenario = "arm"
obs = "state"
total_steps = 320
fresh_episodes_every = 2
ppo = { envs = 2, steps = 32, epochs = 1, minibatch_size = 32 }
test = { episodes_per_task = 1, every_updates = 3 }

[grid]
seed = [1, 2]

[eval]
episodes = 1
"#;

/// Each run's updates.
const UPDATES: u64 = 5;
/// Trials in `cargo test`...
const TRIALS: u64 = 3;
/// ...of which the first always runs, and each other only while two undisturbed sweeps' time
/// (a trial takes about one and a half) fits before the test has run this many seconds:
/// `cargo xtask test` runs it, bounded to a minute however loaded the machine.
const WITHIN_SECONDS: f64 = 55.0;
/// The seed of every trial's schedule.
const SEED: u64 = 27;
/// xorshift64*: the trials' schedules, the same on every machine.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// A number in `0..n`.
    fn below(&mut self, n: u64) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 32) % n.max(1)
    }
}

/// One start of the sweep and how it is stopped.
#[derive(Debug)]
struct Interruption {
    /// `--jobs`.
    jobs: u64,
    /// When the signal goes.
    when: When,
    /// `KILL` or `TERM`.
    signal: &'static str,
    /// To the sweep's whole process group, its child included (else to the sweep alone).
    group: bool,
    /// When a second sweep starts on the same folder, if one does, in thousandths of an
    /// undisturbed sweep's time after the first (or just before the signal, if that is sooner).
    second_at: Option<u64>,
}

/// When an interruption's signal goes.
#[derive(Debug)]
enum When {
    /// This many thousandths of an undisturbed sweep's time after the start.
    At(u64),
    /// This many milliseconds after run `seed-N` (N = `run + 1`) logs update `update`, which
    /// lands in training: between a checkpoint and the next, or in one's writing.
    After { run: usize, update: u64, ms: u64 },
    /// This many milliseconds after run `seed-N` begins its `phase`-th phase of this start
    /// (0: training, 1 and 2: the evaluations), which lands in a child's start.
    Phase { run: usize, phase: usize, ms: u64 },
}

/// One to three interruptions: at random times, a little after a random update, or a little
/// after a random phase's start.
fn schedule(rng: &mut Rng) -> Vec<Interruption> {
    (0..1 + rng.below(3))
        .map(|_| Interruption {
            jobs: 1 + rng.below(2),
            when: match rng.below(3) {
                0 => When::At(rng.below(1000)),
                1 => When::After {
                    run: rng.below(2) as usize,
                    update: 1 + rng.below(UPDATES),
                    ms: rng.below(40),
                },
                _ => When::Phase {
                    run: rng.below(2) as usize,
                    phase: rng.below(3) as usize,
                    ms: rng.below(40),
                },
            },
            signal: if rng.below(2) == 0 { "KILL" } else { "TERM" },
            group: rng.below(2) == 0,
            second_at: (rng.below(3) == 0).then(|| rng.below(1000)),
        })
        .collect()
}

/// The text of `file` in the run folder `seed-{run + 1}` of `out` (empty if there is none).
fn read_run_file(out: &Path, run: usize, file: &str) -> String {
    std::fs::read_to_string(out.join(format!("seed-{}", run + 1)).join(file)).unwrap_or_default()
}

/// The phase starts the run `seed-{run + 1}` in `out` has logged.
fn phase_starts(out: &Path, run: usize) -> usize {
    read_run_file(out, run, "sweep.jsonl")
        .matches("\"start\":true")
        .count()
}

/// The folder `siams-interrupt-PID` in the temporary folder. Dropped, whether the test passed
/// or failed, it kills every process still working in it, then removes it.
struct Scratch(PathBuf);

impl Scratch {
    fn new() -> Scratch {
        let dir = std::env::temp_dir().join(format!("siams-interrupt-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    /// The processes (id, command line) whose arguments name a path inside the folder: the
    /// sweeps, and the `siams train` and `siams eval` children a killed sweep left running.
    /// (A zombie's command line is empty: one that ended is not listed.)
    fn processes(&self) -> Vec<(u32, String)> {
        let inside = format!("{}/", self.0.display());
        let Ok(entries) = std::fs::read_dir("/proc") else {
            return Vec::new();
        };
        entries
            .flatten()
            .filter_map(|entry| {
                let pid: u32 = entry.file_name().to_str()?.parse().ok()?;
                let line = std::fs::read(entry.path().join("cmdline")).ok()?;
                let line = String::from_utf8_lossy(&line).replace('\0', " ");
                (pid != std::process::id() && line.contains(&inside)).then_some((pid, line))
            })
            .collect()
    }

    /// Waits up to `limit` for the processes working in the folder to end; those left.
    fn wait_for_processes(&self, limit: Duration) -> Vec<(u32, String)> {
        let until = Instant::now() + limit;
        loop {
            let left = self.processes();
            if left.is_empty() || Instant::now() > until {
                return left;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        for (pid, _) in self.processes() {
            signal(pid, "KILL", false);
        }
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `siams sweep GRID --out OUT --jobs JOBS --quiet`.
fn sweep_command(grid: &Path, out: &Path, jobs: u64) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_siams"));
    command.arg("sweep").arg(grid).arg("--out").arg(out).args([
        "--jobs",
        &jobs.to_string(),
        "--quiet",
    ]);
    command
}

/// Starts a sweep in a process group of its own (which a signal to the group reaches).
fn start(mut command: Command) -> Child {
    command
        .process_group(0)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the siams binary runs")
}

/// Waits for a sweep and checks it did not panic.
fn reap(child: Child, what: &str) -> Output {
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{what} panicked: {stderr}");
    output
}

/// Runs a sweep to its end and checks that it finished every run.
fn finish(grid: &Path, out: &Path) {
    let output = reap(start(sweep_command(grid, out, 2)), "the last sweep");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "the last sweep failed: {stderr}");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let summary: Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    assert_eq!(
        (&summary["runs"], &summary["failed"]),
        (&2.into(), &0.into()),
        "{stdout}"
    );
}

/// Runs trial `n`'s schedule on a fresh folder, then a last sweep; the folder it ends with
/// and the schedule, as told.
fn trial(scratch: &Scratch, grid: &Path, n: u64, sweep: Duration) -> (PathBuf, String) {
    let plan = schedule(&mut Rng::new(SEED ^ n.wrapping_mul(0xA24B_AED4_963E_E407)));
    let told = format!("trial {n} (a sweep undisturbed: {sweep:?}): {plan:#?}");
    // On a failure the harness shows what the test printed: the schedule to replay.
    println!("{told}");
    let out = scratch.0.join(format!("trial-{n}"));
    let part = |thousandths: u64| sweep * thousandths as u32 / 1000;
    for step in &plan {
        let starts_before = match step.when {
            When::Phase { run, .. } => phase_starts(&out, run),
            _ => 0,
        };
        let started = Instant::now();
        let first = start(sweep_command(grid, &out, step.jobs));
        let mut second = None;
        let start_second = || start(sweep_command(grid, &out, 1));
        let mut fire = match step.when {
            When::At(thousandths) => Some(started + part(thousandths)),
            When::After { .. } | When::Phase { .. } => None,
        };
        loop {
            let now = Instant::now();
            if second.is_none() && step.second_at.is_some_and(|t| now >= started + part(t)) {
                second = Some(start_second());
            }
            let (due, ms) = match step.when {
                When::At(_) => (false, 0),
                When::After { run, update, ms } => {
                    let line = format!("{{\"update\":{update},");
                    (
                        read_run_file(&out, run, "metrics.jsonl").contains(&line),
                        ms,
                    )
                }
                When::Phase { run, phase, ms } => {
                    (phase_starts(&out, run) > starts_before + phase, ms)
                }
            };
            // Bounded: a run may be done already, and a refused sweep logs nothing.
            if fire.is_none() && (due || now >= started + sweep) {
                fire = Some(now + Duration::from_millis(ms));
            }
            if fire.is_some_and(|at| now >= at) {
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        if second.is_none() && step.second_at.is_some() {
            second = Some(start_second());
        }
        signal(first.id(), step.signal, step.group);
        reap(first, "an interrupted sweep");
        if let Some(second) = second {
            // It started while the first held the folder's lock, so it is refused; unless the
            // first was killed before it took the lock, when it ran as the only sweep.
            let output = reap(second, "the second sweep");
            let stderr = String::from_utf8_lossy(&output.stderr);
            assert!(
                output.status.success()
                    || (output.status.code() == Some(2)
                        && stderr.contains("another sweep is running")),
                "the second sweep: {:?}: {stderr}\n{told}",
                output.status
            );
        }
    }
    finish(grid, &out);
    (out, told)
}

#[test]
fn a_sweep_interrupted_and_restarted_ends_with_the_files_of_an_undisturbed_one() {
    let began = Instant::now();
    let scratch = Scratch::new();
    let grid = scratch.0.join("grid.toml");
    std::fs::write(&grid, GRID).unwrap();
    let undisturbed = scratch.0.join("undisturbed");
    finish(&grid, &undisturbed);
    let sweep = began.elapsed();
    // A longer hunt runs every trial it asks for, however long they take.
    let asked: Option<u64> = std::env::var("SIAMS_INTERRUPT_TRIALS")
        .ok()
        .and_then(|n| n.parse().ok());
    let in_time = |ran: u64| {
        let next_ends = began.elapsed() + 2 * sweep;
        asked.is_some() || ran == 0 || next_ends.as_secs_f64() < WITHIN_SECONDS
    };
    let mut ran = 0;
    while ran < asked.unwrap_or(TRIALS) && in_time(ran) {
        let trial_began = Instant::now();
        let (out, told) = trial(&scratch, &grid, ran, sweep);
        // A sweep killed alone leaves its child running; the next sweep waits for a training
        // run (it holds its folder's lock) but not for an evaluation, which ends on its own.
        let left = scratch.wait_for_processes(Duration::from_secs(60));
        assert!(
            left.is_empty(),
            "still running after a minute: {left:?}\n{told}"
        );
        println!(
            "trial {ran}: {:.1} s, ended with {}",
            trial_began.elapsed().as_secs_f64(),
            what_the_logs_say(&out)
        );
        let problems = differences(&undisturbed, &out);
        assert!(problems.is_empty(), "{problems:#?}\n{told}");
        std::fs::remove_dir_all(&out).unwrap();
        ran += 1;
    }
    println!(
        "{ran} trials in {:.1} s (an undisturbed sweep {sweep:?})",
        began.elapsed().as_secs_f64()
    );
}
