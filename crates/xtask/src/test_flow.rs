//! `cargo xtask test`: install what is missing, then run every check in order, stopping at the
//! first failure.

use std::time::Instant;

use anyhow::{Context, Result, bail};

use crate::install::{self, BROWSER_TESTS};
use crate::page;
use crate::shell::Shell;
use crate::static_server::StaticServer;

/// One check: a name for messages and what it runs.
struct Step {
    /// What the step checks, printed before it runs and in its failure message.
    name: &'static str,
    /// What the step runs.
    action: Action,
}

/// What a [`Step`] runs.
enum Action {
    /// `cargo` with these space-separated arguments, in the workspace root.
    Cargo(&'static str),
    /// `cargo` with these arguments and these environment variables set.
    CargoWithEnv(&'static str, &'static [(&'static str, &'static str)]),
    /// `cargo` with these arguments and clippy's configuration read from [`CLIPPY_WASM`]
    /// (`CLIPPY_CONF_DIR`).
    CargoWithWasmClippyConfig(&'static str),
    /// The type check of the page's JS with each of [`TSC_CONFIGS`] (see [`page_types`]).
    PageTypes,
    /// The release page build into `dist/` (see [`page::build_release`]).
    PageBuild,
    /// The Playwright tests against `dist/` (see [`browser_tests`]).
    BrowserTests,
}

/// The folder (from the workspace root) of the wasm32 clippy step's `clippy.toml`: what panics
/// in wasm32 is disallowed there, and only there (see the file).
const CLIPPY_WASM: &str = "crates/xtask/clippy-wasm";

/// The configs of the page's JS type check (from the workspace root): web/*.js in a window's
/// global scope, and the workers (web/train-worker.js, web/shard-worker.js) in a worker's.
const TSC_CONFIGS: &[&str] = &["tsconfig.json", "tsconfig.workers.json"];

/// Where `npm` puts TypeScript's `tsc` inside [`BROWSER_TESTS`].
const TSC: &str = "node_modules/.bin/tsc";

/// The checks, in the order they run.
const STEPS: &[Step] = &[
    Step {
        name: "format check",
        action: Action::Cargo("fmt --all -- --check"),
    },
    Step {
        name: "clippy (native, all targets)",
        action: Action::Cargo("clippy --workspace --all-targets -- -D warnings"),
    },
    Step {
        name: "clippy (wasm32, the page's crates; no std clock or threads)",
        action: Action::CargoWithWasmClippyConfig(concat!(
            "clippy -p siams-ltl -p siams-spec -p siams-render -p siams-env -p siams-kernels",
            " -p siams-policy -p siams-train -p siams-web --features siams-web/webgpu",
            " --target wasm32-unknown-unknown",
            " -- -D warnings"
        )),
    },
    Step {
        name: "docs (cargo doc, warnings denied)",
        action: Action::CargoWithEnv(
            "doc --workspace --no-deps",
            &[("RUSTDOCFLAGS", "-D warnings")],
        ),
    },
    Step {
        name: "cargo test",
        action: Action::Cargo("test --workspace"),
    },
    Step {
        name: "kernel tests in wasm (siams-kernels, Node through wasm-bindgen-test-runner)",
        action: Action::CargoWithEnv(
            "test -p siams-kernels --target wasm32-unknown-unknown",
            &[(
                "CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER",
                "wasm-bindgen-test-runner",
            )],
        ),
    },
    Step {
        name: "page JS types (tsc --checkJs, web/*.js)",
        action: Action::PageTypes,
    },
    Step {
        name: "page build (trunk build --release)",
        action: Action::PageBuild,
    },
    Step {
        name: "browser tests (node --test)",
        action: Action::BrowserTests,
    },
];

impl Action {
    /// Runs the action.
    fn run(&self, shell: &Shell) -> Result<()> {
        match self {
            Action::Cargo(args) => Action::CargoWithEnv(args, &[]).run(shell),
            Action::CargoWithEnv(args, env) => {
                let mut cmd = cargo(shell, args);
                cmd.envs(env.iter().copied());
                shell.run(&mut cmd)
            }
            Action::CargoWithWasmClippyConfig(args) => {
                let mut cmd = cargo(shell, args);
                cmd.env("CLIPPY_CONF_DIR", shell.root().join(CLIPPY_WASM));
                shell.run(&mut cmd)
            }
            Action::PageTypes => page_types(shell),
            Action::PageBuild => page::build_release(shell).map(drop),
            Action::BrowserTests => browser_tests(shell),
        }
    }
}

/// `cargo` with `args` (space-separated), in the workspace root.
fn cargo(shell: &Shell, args: &str) -> std::process::Command {
    let args: Vec<&str> = args.split_whitespace().collect();
    shell.cmd("cargo", &args)
}

/// Installs what is missing and runs [`STEPS`] in order, printing how long each took (a clean
/// CI run has 90 minutes in all: the summary says where they went).
pub fn run(shell: &Shell) -> Result<()> {
    let started = Instant::now();
    install::test_tools(shell).context("installing the test tools")?;
    let mut times = vec![("installs", started.elapsed())];
    let total = STEPS.len();
    for (index, step) in STEPS.iter().enumerate() {
        let number = index + 1;
        println!("\n==> [{number}/{total}] {}", step.name);
        let step_started = Instant::now();
        step.action
            .run(shell)
            .with_context(|| format!("step {number}/{total} `{}` failed", step.name))?;
        let took = step_started.elapsed();
        println!(
            "==> [{number}/{total}] passed in {:.0} s",
            took.as_secs_f64()
        );
        times.push((step.name, took));
    }
    println!(
        "\n==> all {total} steps passed in {:.0} s:",
        started.elapsed().as_secs_f64()
    );
    for (name, took) in times {
        println!("    {:>6.0} s  {name}", took.as_secs_f64());
    }
    Ok(())
}

/// `cargo xtask test-gpu`: clippy over siams-cli with its `gpu` feature (the code CI's clippy
/// does not see), then its GPU test, with its output shown (it says when it skipped because
/// the device does not run).
pub fn run_gpu(shell: &Shell) -> Result<()> {
    let clippy = [
        "clippy",
        "-p",
        "siams-cli",
        "--features",
        "gpu",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ];
    shell
        .run(&mut shell.cmd("cargo", &clippy))
        .context("clippy with the gpu feature failed")?;
    let test = [
        "test",
        "-p",
        "siams-cli",
        "--features",
        "gpu",
        "--test",
        "gpu",
        "--",
        "--nocapture",
    ];
    shell
        .run(&mut shell.cmd("cargo", &test))
        .context("the GPU test failed")
}

/// Type-checks the page's JS as each of [`TSC_CONFIGS`] says (`checkJs`, nothing emitted), with
/// the `tsc` that [`install::test_tools`] puts in [`BROWSER_TESTS`] ([`TSC`]), run in the
/// workspace root: any type error fails the step.
fn page_types(shell: &Shell) -> Result<()> {
    let tsc = shell.root().join(BROWSER_TESTS).join(TSC);
    let tsc = tsc.to_str().context("the path of tsc is not valid UTF-8")?;
    for config in TSC_CONFIGS {
        shell.run(&mut shell.cmd(tsc, &["-p", config]))?;
    }
    Ok(())
}

/// Serves `dist/` on a free port and runs the browser tests against it with
/// `node --test tests/browser/*.test.mjs` (the files listed explicitly, which every Node
/// version since 20 reads the same way; a directory argument is not).
fn browser_tests(shell: &Shell) -> Result<()> {
    let tests = browser_test_files(shell)?;
    let dist = shell.root().join(page::DIST);
    let server = StaticServer::start(&dist, "127.0.0.1:0").context("starting the static server")?;
    let url = server.url();
    println!("serving {} at {url} (SIAMS_URL)", dist.display());
    let mut args = vec!["--test"];
    args.extend(tests.iter().map(String::as_str));
    let result = shell.run(shell.cmd("node", &args).env("SIAMS_URL", &url));
    server.stop();
    result
}

/// The browser test files, `tests/browser/*.test.mjs` (and `.test.js`), relative to the root
/// and sorted; an error when there are none, so a missing suite cannot pass unnoticed.
fn browser_test_files(shell: &Shell) -> Result<Vec<String>> {
    let dir = shell.root().join(BROWSER_TESTS);
    let entries = std::fs::read_dir(&dir).with_context(|| format!("listing {}", dir.display()))?;
    let mut files = Vec::new();
    for entry in entries {
        let name = entry
            .with_context(|| format!("listing {}", dir.display()))?
            .file_name();
        let Some(name) = name.to_str() else { continue };
        if name.ends_with(".test.mjs") || name.ends_with(".test.js") {
            files.push(format!("{BROWSER_TESTS}/{name}"));
        }
    }
    files.sort();
    if files.is_empty() {
        bail!("no browser tests (*.test.mjs) in {}", dir.display());
    }
    Ok(files)
}
