//! Installing the tools the page build and the browser tests need, each only when missing or
//! at the wrong version (checked with the tool's own `--version`).
//!
//! Everything comes from the package registries through their ordinary clients — `rustup`,
//! `cargo install`, `apt-get`, `npm` — never a prebuilt download: Trunk runs offline and finds
//! wasm-bindgen on `PATH`. No wasm-opt is installed: the page turns it off
//! (`data-wasm-opt="0"`), and Debian's binaryen must never be used (it breaks wasm-bindgen's
//! output).

use std::path::Path;

use anyhow::{Context, Result, bail};

use crate::shell::Shell;
use crate::versions::{json_string, lockfile_version, tool_version};

/// The rustc target the page compiles to.
pub const WASM_TARGET: &str = "wasm32-unknown-unknown";

/// The Trunk release used to build the page (0.22 needs a newer rustc).
pub const TRUNK_VERSION: &str = "0.21.14";

/// Debian's chromium, the browser the Playwright tests drive.
pub const CHROMIUM: &str = "/usr/bin/chromium";

/// The folder of the Playwright tests and their npm package.
pub const BROWSER_TESTS: &str = "tests/browser";

/// Installs what `cargo xtask serve` needs: the wasm32 target, wasm-bindgen-cli and Trunk.
pub fn page_tools(shell: &Shell) -> Result<()> {
    wasm_target(shell)?;
    wasm_bindgen(shell)?;
    trunk(shell)
}

/// Installs what `cargo xtask test` needs on top of [`page_tools`]: rustfmt, clippy, chromium,
/// the npm packages (playwright-core, axe-core, typescript), and Slurm with munge for the
/// cluster test.
pub fn test_tools(shell: &Shell) -> Result<()> {
    rust_components(shell)?;
    page_tools(shell)?;
    chromium(shell)?;
    slurm(shell)?;
    npm_packages(shell)
}

/// Adds the rustfmt and clippy components when `cargo fmt` / `cargo clippy` do not run.
fn rust_components(shell: &Shell) -> Result<()> {
    for (subcommand, component) in [("fmt", "rustfmt"), ("clippy", "clippy")] {
        if shell.probe("cargo", &[subcommand, "--version"]).is_none() {
            announce(component, &format!("rustup component add {component}"));
            shell
                .run(&mut shell.cmd("rustup", &["component", "add", component]))
                .with_context(|| format!("installing the {component} component"))?;
        }
    }
    Ok(())
}

/// Adds the wasm32 target when `rustup target list --installed` lacks it.
fn wasm_target(shell: &Shell) -> Result<()> {
    let installed = shell
        .probe("rustup", &["target", "list", "--installed"])
        .context("`rustup target list --installed` failed: is rustup installed?")?;
    if installed.lines().any(|line| line.trim() == WASM_TARGET) {
        return Ok(());
    }
    announce(WASM_TARGET, &format!("rustup target add {WASM_TARGET}"));
    shell
        .run(&mut shell.cmd("rustup", &["target", "add", WASM_TARGET]))
        .context("installing the wasm32 target")
}

/// Installs wasm-bindgen-cli at the version of the `wasm-bindgen` crate in `Cargo.lock`: the
/// two must match exactly or wasm-bindgen refuses the module.
fn wasm_bindgen(shell: &Shell) -> Result<()> {
    let version = locked_wasm_bindgen(shell)?;
    // Without `--locked`: wasm-bindgen-cli's own lock file names a yanked dependency.
    cargo_install(shell, "wasm-bindgen", "wasm-bindgen-cli", &version, &[])
}

/// The `wasm-bindgen` version in `Cargo.lock`, creating the lock file first when missing.
fn locked_wasm_bindgen(shell: &Shell) -> Result<String> {
    let lock_path = shell.root().join("Cargo.lock");
    if !lock_path.is_file() {
        println!("xtask: Cargo.lock is missing; creating it with `cargo fetch`");
        shell
            .run(&mut shell.cmd("cargo", &["fetch"]))
            .context("creating Cargo.lock")?;
    }
    let lock = std::fs::read_to_string(&lock_path)
        .with_context(|| format!("reading {}", lock_path.display()))?;
    lockfile_version(&lock, "wasm-bindgen").context("finding the wasm-bindgen version to install")
}

/// Installs Trunk at [`TRUNK_VERSION`].
fn trunk(shell: &Shell) -> Result<()> {
    cargo_install(shell, "trunk", "trunk", TRUNK_VERSION, &["--locked"])
}

/// `cargo install <package> --version <version>` into cargo's default bin dir, unless
/// `<binary> --version` already reports that version.
fn cargo_install(
    shell: &Shell,
    binary: &str,
    package: &str,
    version: &str,
    extra: &[&str],
) -> Result<()> {
    let found = shell.probe(binary, &["--version"]);
    let found_version = found.as_deref().and_then(tool_version);
    if found_version == Some(version) {
        return Ok(());
    }
    let root = shell
        .cargo_home()
        .to_str()
        .context("cargo's home folder is not valid UTF-8")?;
    let mut args = vec!["install", package, "--version", version, "--root", root];
    args.extend_from_slice(extra);
    let why = match found_version {
        Some(other) => format!("found {other}"),
        None => "not found".to_owned(),
    };
    announce(
        &format!("{package} {version} ({why}; takes minutes)"),
        &format!("cargo {}", args.join(" ")),
    );
    shell
        .run(&mut shell.cmd("cargo", &args))
        .with_context(|| format!("installing {package} {version}"))?;
    let now = shell.probe(binary, &["--version"]);
    if now.as_deref().and_then(tool_version) != Some(version) {
        bail!(
            "installed {package} {version}, but `{binary} --version` now says {:?}: \
             another {binary} earlier on PATH?",
            now.unwrap_or_default().trim()
        );
    }
    Ok(())
}

/// Installs Debian's chromium (and its driver) with apt-get when [`CHROMIUM`] is missing.
fn chromium(shell: &Shell) -> Result<()> {
    apt_packages(
        shell,
        "chromium",
        &[CHROMIUM],
        &["chromium", "chromium-driver"],
        true,
    )
}

/// The programs of a one-node Slurm cluster that the Slurm test starts (issue 28).
pub const SLURM_PROGRAMS: [&str; 6] = [
    "/usr/sbin/munged",
    "/usr/sbin/slurmctld",
    "/usr/sbin/slurmd",
    "/usr/bin/sbatch",
    "/usr/bin/squeue",
    "/usr/bin/scontrol",
];

/// Installs Debian's Slurm daemons, its client commands and munge when one of
/// [`SLURM_PROGRAMS`] is missing (no service is started: the test runs its own).
fn slurm(shell: &Shell) -> Result<()> {
    apt_packages(
        shell,
        "Slurm",
        &SLURM_PROGRAMS,
        &["slurmctld", "slurmd", "slurm-client", "munge"],
        false,
    )
}

/// `apt-get update && apt-get install -y PACKAGES` (with `--no-install-recommends` unless
/// `recommends`) when one of `files` is missing, then checks that all are there.
fn apt_packages(
    shell: &Shell,
    what: &str,
    files: &[&str],
    packages: &[&str],
    recommends: bool,
) -> Result<()> {
    if files.iter().all(|f| Path::new(f).exists()) {
        return Ok(());
    }
    let mut install = vec!["install", "-y"];
    if !recommends {
        install.push("--no-install-recommends");
    }
    install.extend(packages.iter().copied());
    announce(
        what,
        &format!("apt-get update && apt-get {}", install.join(" ")),
    );
    for args in [&["update"][..], &install[..]] {
        shell
            .run(
                shell
                    .cmd("apt-get", args)
                    .env("DEBIAN_FRONTEND", "noninteractive"),
            )
            .with_context(|| format!("installing {what} (apt-get needs root)"))?;
    }
    if let Some(missing) = files.iter().find(|f| !Path::new(f).exists()) {
        bail!("apt-get installed {what}, but {missing} is still missing");
    }
    Ok(())
}

/// The npm packages the browser tests and the page's type check use, each pinned in
/// [`BROWSER_TESTS`]' `package.json`: Playwright's driver, axe-core (the accessibility checks)
/// and TypeScript (`tsc`, which type-checks the page's JS).
const NPM_PACKAGES: [&str; 3] = ["playwright-core", "axe-core", "typescript"];

/// Installs the npm packages in [`BROWSER_TESTS`] (`npm ci` from the lock file)
/// when one is missing or not the version `package.json` pins.
fn npm_packages(shell: &Shell) -> Result<()> {
    let dir = shell.root().join(BROWSER_TESTS);
    let manifest_path = dir.join("package.json");
    let manifest = std::fs::read_to_string(&manifest_path)
        .with_context(|| format!("reading {}", manifest_path.display()))?;
    let mut stale = Vec::new();
    for package in NPM_PACKAGES {
        let wanted = json_string(&manifest, package)
            .with_context(|| format!("{} does not pin {package}", manifest_path.display()))?;
        let installed_path = dir.join(format!("node_modules/{package}/package.json"));
        let installed = std::fs::read_to_string(&installed_path)
            .ok()
            .and_then(|text| json_string(&text, "version"));
        if installed.as_deref() != Some(wanted.as_str()) {
            stale.push(format!("{package} {wanted}"));
        }
    }
    if stale.is_empty() {
        return Ok(());
    }
    if shell.probe("node", &["--version"]).is_none() {
        bail!("node is not on PATH: the browser tests need Node.js 20 or newer (with npm)");
    }
    let args: &[&str] = if dir.join("package-lock.json").is_file() {
        &["ci", "--no-audit", "--no-fund"]
    } else {
        &["install", "--no-audit", "--no-fund"]
    };
    announce(
        &stale.join(", "),
        &format!("npm {} (in {BROWSER_TESTS})", args.join(" ")),
    );
    shell
        .run(shell.cmd("npm", args).current_dir(&dir))
        .context("installing the browser tests' npm packages")
}

/// Tells the user what is being installed and how.
fn announce(what: &str, how: &str) {
    println!("xtask: installing {what}: {how}");
}
