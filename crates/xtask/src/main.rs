//! `cargo xtask` — the workspace's task runner (the alias lives in `.cargo/config.toml`).
//!
//! - `cargo xtask serve` installs what the page build needs, builds the page in release mode
//!   into `dist/` and serves it on <http://127.0.0.1:8080>.
//! - `cargo xtask test` installs what is missing, then runs every check in order — rustfmt,
//!   clippy (native and wasm32), the docs, `cargo test`, siams-kernels' tests in wasm (Node),
//!   the release page build and the browser tests — stopping at the first failure.
//! - `cargo xtask test-gpu` runs clippy and the GPU test of `siams-cli` with its `gpu` feature (a GPU or
//!   Mesa's software Vulkan; CI does not run it).
//!
//! Installs happen only when a tool is missing or has the wrong version; see [`install`].

mod install;
mod page;
mod serve;
mod shell;
mod static_server;
mod test_flow;
mod versions;

use std::process::ExitCode;

use anyhow::{Result, bail};

use crate::shell::Shell;

/// The usage text printed by `cargo xtask help` and on a bad command line.
const USAGE: &str = "\
usage: cargo xtask <command>

commands:
  serve   build the page (release) and serve it on http://127.0.0.1:8080
  test    run every check: fmt, clippy (native + wasm32), docs, cargo test, kernel tests
          in wasm, page JS types (tsc), page build, browser tests
  test-gpu  clippy siams with --features gpu and run its GPU test (lavapipe unless
          SIAMS_GPU_DEVICE names wgpu or vulkan); not part of `test`
  help    print this text

Both commands first install what is missing (wasm32 target, wasm-bindgen-cli, trunk; for
`test` also rustfmt/clippy, chromium and the npm packages playwright-core, axe-core and
typescript).";

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("xtask: error: {err:#}");
            ExitCode::FAILURE
        }
    }
}

/// Parses the command line and runs the chosen subcommand.
fn run() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    match args.as_slice() {
        ["serve"] => serve::run(&Shell::new()?),
        ["test"] => test_flow::run(&Shell::new()?),
        ["test-gpu"] => test_flow::run_gpu(&Shell::new()?),
        ["help" | "--help" | "-h"] => {
            println!("{USAGE}");
            Ok(())
        }
        [] => bail!("no command given\n\n{USAGE}"),
        other => bail!("unknown arguments `{}`\n\n{USAGE}", other.join(" ")),
    }
}
