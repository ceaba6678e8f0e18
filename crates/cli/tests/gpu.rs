//! The GPU path, built only with `--features gpu` (`cargo xtask test-gpu`; CI does not run it).
//!
//! A few PPO updates on a GPU device — Mesa's software Vulkan (`lavapipe`, `apt-get install
//! mesa-vulkan-drivers`) unless `SIAMS_GPU_DEVICE` names another (`wgpu`, `vulkan`) — give
//! finite losses, and the checkpoint they leave resumes and evaluates on the CPU. Where the
//! device does not run, the test says why on stderr and passes without checking anything.
#![cfg(feature = "gpu")]

use std::path::Path;
use std::process::{Command, Output};

fn siams(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_siams"))
        .args(args)
        .output()
        .expect("the siams binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Every metrics line's value loss, which must be finite.
fn value_losses(run: &Path) -> Vec<f64> {
    let metrics = std::fs::read_to_string(run.join("metrics.jsonl")).expect("metrics.jsonl");
    metrics
        .lines()
        .map(|line| {
            let v: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
            v["value_loss"].as_f64().expect("a value loss")
        })
        .collect()
}

#[test]
fn a_gpu_trains_and_the_cpu_resumes_and_evaluates_its_checkpoint() {
    let device = std::env::var("SIAMS_GPU_DEVICE").unwrap_or_else(|_| "lavapipe".into());
    let root = std::env::temp_dir().join(format!("siams-gpu-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    for obs in ["state", "pixels"] {
        let config = root.join(format!("{obs}.json"));
        std::fs::write(
            &config,
            format!(
                r#"{{"scenario": "nav1", "obs": "{obs}", "ppo": {{"envs": 2, "steps": 8,
                "minibatch_size": 8, "epochs": 2}}, "test": {{"every_updates": 0}}}}"#
            ),
        )
        .unwrap();
        let run = root.join(obs);
        let run_s = run.to_str().unwrap();
        let config_s = config.to_str().unwrap();
        let trained = siams(&[
            "train", "--config", config_s, "--steps", "32", "--out", run_s, "--quiet", "--device",
            &device,
        ]);
        let stderr = text(&trained.stderr);
        // A device that does not run — no adapter, or a driver that crashes (lavapipe does,
        // Mesa 22.3 and 25.0 alike, in vkCreateComputePipelines on the SPIR-V of the
        // `gpu-spirv` feature) — is an error from `--device`'s probe, run in a child process.
        if trained.status.code() == Some(2) && stderr.contains("does not run") {
            eprintln!("skipped: {}", stderr.trim());
            return;
        }
        assert!(trained.status.success(), "{obs} on {device}: {stderr}");
        let losses = value_losses(&run);
        assert_eq!(losses.len(), 2, "{obs}: two updates of 16 steps");
        assert!(losses.iter().all(|l| l.is_finite()), "{obs}: {losses:?}");

        // The checkpoint moves to the CPU: it resumes there and evaluates there.
        let resumed = siams(&[
            "train", "--resume", "--steps", "48", "--out", run_s, "--quiet", "--device", "cpu",
        ]);
        assert!(resumed.status.success(), "{obs}: {}", text(&resumed.stderr));
        assert_eq!(
            value_losses(&run).len(),
            3,
            "{obs}: one more update on the CPU"
        );
        let checkpoint = run.join("checkpoint.bin");
        let evaluated = siams(&[
            "eval",
            "--checkpoint",
            checkpoint.to_str().unwrap(),
            "--tasks",
            "F reach_redbox",
            "--episodes",
            "2",
            "--device",
            "cpu",
        ]);
        assert!(
            evaluated.status.success(),
            "{obs}: {}",
            text(&evaluated.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&evaluated.stdout).unwrap();
        assert!(report["mean_success"].as_f64().is_some(), "{report}");
    }
    let _ = std::fs::remove_dir_all(&root);
}
