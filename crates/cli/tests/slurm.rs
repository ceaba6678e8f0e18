//! Issue 28: a grid submitted to a real Slurm cluster with `siams sweep --slurm` ends with the
//! run folders of a local `siams sweep --jobs 1`, byte for byte; and so does one whose task is
//! stopped mid-run (`scancel --full --signal=TERM`, as at preemption) and requeues itself.
//!
//! The cluster is Debian's `slurmctld`, `slurmd` and `munge` on this machine, one node, run by
//! the test as its own processes (in a folder of its own, on free ports, with a fresh munge
//! key) and stopped when it ends, passed or failed. `cargo xtask test` installs the packages
//! (`slurmctld slurmd slurm-client munge`); the daemons run as root, as xtask's installs do.

use std::io::Read;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;
use common::differences;

/// Four arm runs of 50 updates of 64 steps, resumable every 10 updates, each a few seconds.
const GRID: &str = r#"
[base]
scenario = "arm"
obs = "state"
total_steps = 3200
fresh_episodes_every = 10
ppo = { envs = 2, steps = 32, epochs = 1, minibatch_size = 32 }
test = { episodes_per_task = 1, every_updates = 7 }

[grid]
seed = [1, 2]
method = ["siams", "naive"]

[eval]
episodes = 1

[slurm]
cpus = 1
time = "00:10:00"
signal_seconds = 30
"#;

/// How long a submitted grid may take before the test gives up.
const PATIENCE: Duration = Duration::from_secs(240);

/// The siams binary under test.
fn siams() -> Command {
    Command::new(env!("CARGO_BIN_EXE_siams"))
}

/// A one-node Slurm cluster in `dir`; dropped, it stops its daemons.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    daemons: Vec<Child>,
}

impl Cluster {
    /// Starts munged, slurmctld and slurmd, and waits until the node takes jobs.
    fn start(dir: &Path) -> Cluster {
        for program in [
            "munged",
            "slurmctld",
            "slurmd",
            "sbatch",
            "squeue",
            "scontrol",
        ] {
            assert!(
                find(program).is_some(),
                "{program} is missing: install Debian's slurmctld, slurmd, slurm-client and \
                 munge (`cargo xtask test` does)"
            );
        }
        assert!(
            Command::new("id")
                .arg("-u")
                .output()
                .is_ok_and(|o| o.stdout == b"0\n"),
            "the one-node cluster runs its daemons as root"
        );
        let started = Instant::now();
        let _ = std::fs::remove_dir_all(dir);
        for sub in ["munge", "state", "spool", "log"] {
            std::fs::create_dir_all(dir.join(sub)).unwrap();
        }
        let mut cluster = Cluster {
            dir: dir.to_path_buf(),
            conf: dir.join("slurm.conf"),
            daemons: Vec::new(),
        };
        let munge = dir.join("munge");
        set_mode(&munge, 0o700);
        let mut key = vec![0u8; 1024];
        std::fs::File::open("/dev/urandom")
            .unwrap()
            .read_exact(&mut key)
            .unwrap();
        std::fs::write(munge.join("munge.key"), key).unwrap();
        set_mode(&munge.join("munge.key"), 0o600);
        let socket = munge.join("socket");
        cluster.spawn(Command::new(find("munged").unwrap()).args([
            "--foreground".into(),
            "--force".into(),
            format!("--socket={}", socket.display()),
            format!("--key-file={}", munge.join("munge.key").display()),
            format!("--log-file={}", munge.join("munged.log").display()),
            format!("--pid-file={}", munge.join("munged.pid").display()),
            format!("--seed-file={}", munge.join("munged.seed").display()),
        ]));
        wait_until(Duration::from_secs(20), "munged's socket", || {
            socket.exists()
        });
        let host = String::from_utf8(Command::new("hostname").arg("-s").output().unwrap().stdout)
            .unwrap()
            .trim()
            .to_owned();
        let (controller, node) = (free_port(), free_port());
        let d = dir.display();
        std::fs::write(
            &cluster.conf,
            format!(
                "ClusterName=siamstest\n\
                 SlurmctldHost={host}(127.0.0.1)\n\
                 SlurmUser=root\nSlurmdUser=root\n\
                 AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket={socket}\n\
                 SlurmctldPort={controller}\nSlurmdPort={node}\n\
                 StateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\n\
                 SlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\n\
                 SlurmctldLogFile={d}/log/slurmctld.log\nSlurmdLogFile={d}/log/slurmd.log\n\
                 ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
                 SelectType=select/cons_tres\nSelectTypeParameters=CR_Core\n\
                 SchedulerType=sched/backfill\nSchedulerParameters=sched_interval=2,bf_interval=1\n\
                 JobCompType=jobcomp/none\nAccountingStorageType=accounting_storage/none\n\
                 JobAcctGatherType=jobacct_gather/none\nMpiDefault=none\nReturnToService=2\n\
                 NodeName={host} NodeAddr=127.0.0.1 CPUs=2 RealMemory=4000 State=UNKNOWN\n\
                 PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n",
                socket = socket.display()
            ),
        )
        .unwrap();
        let conf = cluster.conf.clone();
        cluster.spawn(
            Command::new(find("slurmctld").unwrap())
                .args(["-D", "-i", "-f"])
                .arg(&conf),
        );
        cluster.spawn(
            Command::new(find("slurmd").unwrap())
                .args(["-D", "-N", &host, "-f"])
                .arg(&conf),
        );
        wait_until(Duration::from_secs(60), "the node to be idle", || {
            cluster
                .run("sinfo", &["-h", "-o", "%T"])
                .is_some_and(|s| s.contains("idle"))
        });
        println!(
            "the one-node cluster took {:.1} s to start",
            started.elapsed().as_secs_f64()
        );
        cluster
    }

    /// Starts a daemon in the foreground, its output into the cluster's log folder.
    fn spawn(&mut self, command: &mut Command) {
        let name = Path::new(command.get_program())
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let log = std::fs::File::create(self.dir.join("log").join(format!("{name}.out"))).unwrap();
        let child = command
            .env("SLURM_CONF", &self.conf)
            .stdin(Stdio::null())
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .spawn()
            .unwrap_or_else(|e| panic!("starting {name}: {e}"));
        self.daemons.push(child);
    }

    /// A command that talks to this cluster.
    fn command(&self, program: &str) -> Command {
        let mut command = Command::new(program);
        command.env("SLURM_CONF", &self.conf);
        command
    }

    /// stdout of `program args` when it succeeds.
    fn run(&self, program: &str, args: &[&str]) -> Option<String> {
        let output = self.command(program).args(args).output().ok()?;
        output
            .status
            .success()
            .then(|| String::from_utf8_lossy(&output.stdout).into_owned())
    }

    /// The daemons' logs, for a failure's message.
    fn logs(&self) -> String {
        let mut text = String::new();
        for name in ["slurmctld.log", "slurmd.log"] {
            let log = std::fs::read_to_string(self.dir.join("log").join(name)).unwrap_or_default();
            let tail: Vec<&str> = log.lines().rev().take(15).collect();
            text.push_str(&format!("--- {name}\n"));
            for line in tail.iter().rev() {
                text.push_str(line);
                text.push('\n');
            }
        }
        text
    }

    /// Submits `grid` to `out` with `siams sweep --slurm`; the job id.
    fn submit(&self, grid: &Path, out: &Path) -> String {
        let output = checked(
            self.siams()
                .arg("sweep")
                .arg(grid)
                .arg("--out")
                .arg(out)
                .arg("--slurm"),
            "siams sweep --slurm",
        );
        let line: Value = serde_json::from_slice(&output.stdout).unwrap();
        assert_eq!(line["cells"], serde_json::json!([0, 1, 2, 3]), "{line}");
        line["job_id"].as_str().unwrap().to_owned()
    }

    /// siams with this cluster's commands at hand.
    fn siams(&self) -> Command {
        let mut command = siams();
        command.env("SLURM_CONF", &self.conf);
        command
    }

    /// Waits until the job has no task queued or running.
    fn wait_for(&self, job: &str, out: &Path) {
        wait_until(PATIENCE, &format!("job {job} to end"), || {
            self.run("squeue", &["-h", "-r", "-j", job, "-o", "%K"])
                .is_some_and(|s| s.trim().is_empty())
        });
        let status = self.sweep_status(out);
        assert!(
            status
                .lines()
                .last()
                .unwrap_or_default()
                .contains("\"done\":4"),
            "{status}\n{}",
            self.logs()
        );
    }

    /// `siams sweep status OUT --json`.
    fn sweep_status(&self, out: &Path) -> String {
        let output = checked(
            self.siams().args(["sweep", "status", "--json"]).arg(out),
            "siams sweep status",
        );
        String::from_utf8_lossy(&output.stdout).into_owned()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        for daemon in self.daemons.iter_mut().rev() {
            let _ = daemon.kill();
            let _ = daemon.wait();
        }
    }
}

/// Runs `command`, failing the test with its stderr unless it succeeds.
fn checked(command: &mut Command, what: &str) -> Output {
    let output = command.output().unwrap();
    assert!(
        output.status.success(),
        "{what}: {}: {}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// Where `program` is on PATH or in the sbin folders.
fn find(program: &str) -> Option<PathBuf> {
    let path = std::env::var("PATH").unwrap_or_default();
    path.split(':')
        .chain(["/usr/sbin", "/sbin", "/usr/bin"])
        .map(|dir| Path::new(dir).join(program))
        .find(|p| p.is_file())
}

fn set_mode(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
}

/// A TCP port nothing listens on now.
fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Polls `ready` every 100 ms, failing the test after `limit`.
fn wait_until(limit: Duration, what: &str, mut ready: impl FnMut() -> bool) {
    let until = Instant::now() + limit;
    while !ready() {
        assert!(
            Instant::now() < until,
            "gave up waiting for {what} after {limit:?}"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// The metrics lines a run folder holds now.
fn updates_logged(folder: &Path) -> usize {
    std::fs::read_to_string(folder.join("metrics.jsonl"))
        .map(|t| t.lines().count())
        .unwrap_or(0)
}

#[test]
fn a_grid_on_slurm_ends_with_the_files_of_a_local_sweep_even_when_a_task_is_preempted() {
    let began = Instant::now();
    let dir = std::env::temp_dir().join(format!("siams-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let grid = dir.join("grid.toml");
    std::fs::write(&grid, GRID).unwrap();
    let local = dir.join("local");
    checked(
        siams()
            .arg("sweep")
            .arg(&grid)
            .arg("--out")
            .arg(&local)
            .args(["--jobs", "1", "--quiet"]),
        "the local sweep",
    );
    let local_seconds = began.elapsed().as_secs_f64();
    let cluster = Cluster::start(&dir.join("cluster"));

    // The whole grid, undisturbed.
    let submitted = Instant::now();
    let plain = dir.join("slurm-plain");
    let job = cluster.submit(&grid, &plain);
    // A second submission while the first has tasks queued or running would run each cell
    // twice over: refused.
    let again = cluster
        .siams()
        .arg("sweep")
        .arg(&grid)
        .arg("--out")
        .arg(&plain)
        .arg("--slurm")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(
        again.status.code() == Some(2) && stderr.contains("still has"),
        "{stderr}"
    );
    cluster.wait_for(&job, &plain);
    let plain_seconds = submitted.elapsed().as_secs_f64();
    let problems = differences(&local, &plain);
    assert!(problems.is_empty(), "{problems:#?}\n{}", cluster.logs());

    // Cell 0 stopped mid-run, as at preemption: SIGTERM to its shell and every process of it.
    let submitted = Instant::now();
    let preempted = dir.join("slurm-preempted");
    let job = cluster.submit(&grid, &preempted);
    let cell = preempted.join("seed-1_method-siams");
    wait_until(PATIENCE, "cell 0 to train a few updates", || {
        updates_logged(&cell) >= 3
    });
    let task = format!("{job}_0");
    // scancel signals the task at once, but with the task requeued it goes on retrying ("Job
    // can not be altered now") and signals it again once it runs again: it is stopped as soon
    // as the task is requeued. What counts is that the run stopped and the task was requeued.
    let mut scancel = cluster
        .command("scancel")
        .args(["--full", "--signal=TERM", &task])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_until(PATIENCE, "cell 0 to be requeued", || {
        cluster
            .run("squeue", &["-h", "-j", &task, "-o", "%T|%r"])
            .is_some_and(|s| s.starts_with("PENDING"))
    });
    let _ = scancel.kill();
    let _ = scancel.wait();
    let stopped_at = updates_logged(&cell);
    // Slurm holds a requeued job for two minutes; the test has no need to wait them out. (An
    // update while the requeue is still completing is overwritten by it: again until it runs.)
    wait_until(PATIENCE, "cell 0 to start again", || {
        let _ = cluster
            .command("scontrol")
            .args(["update", &format!("JobId={task}"), "StartTime=now"])
            .output();
        !cluster
            .run("squeue", &["-h", "-j", &task, "-o", "%T"])
            .is_some_and(|s| s.starts_with("PENDING"))
    });
    cluster.wait_for(&job, &preempted);
    let preempted_seconds = submitted.elapsed().as_secs_f64();
    let log = std::fs::read_to_string(cell.join("sweep.jsonl")).unwrap();
    let records: Vec<Value> = log
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect();
    let starts = records
        .iter()
        .filter(|r| r["phase"] == "train" && r["start"] == true)
        .count();
    assert!(
        starts >= 2 && records.iter().any(|r| r["interrupted"] == true),
        "cell 0 was not stopped and resumed (stopped at {stopped_at} updates): {log}"
    );
    // Each start is logged at the checkpoint it resumes from: a fresh-episode point, every
    // 10 updates of 64 steps.
    for record in records.iter().filter(|r| r["start"] == true) {
        let steps = record["env_steps"].as_u64().unwrap();
        assert!(steps.is_multiple_of(640), "a start at {steps} steps: {log}");
    }
    let task_log =
        std::fs::read_to_string(preempted.join("slurm/logs/task-0.log")).unwrap_or_default();
    assert!(task_log.contains("requeued"), "{task_log}");
    let problems = differences(&local, &preempted);
    assert!(problems.is_empty(), "{problems:#?}\n{}", cluster.logs());
    drop(cluster);
    println!(
        "local sweep {local_seconds:.1} s; on Slurm {plain_seconds:.1} s, with a preemption \
         {preempted_seconds:.1} s; in all {:.1} s",
        began.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
