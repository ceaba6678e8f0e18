//! `siams export-policy`: a checkpoint's policy alone (no optimizer state, no curriculum test
//! history) as a policy file, with its evaluations on fresh specs and inside the held-out
//! region run here, on the very weights the file holds: what the page ships
//! (`web/policies/`).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Result;
use serde::Serialize;
use siams_train::{EvalSummary, PolicyAbout, read_policy};

use crate::files::{check_output_file, write_atomic};
use crate::output::{bad_input, write_json_line};
use crate::train::{EvalRequest, evaluate, load_policy};

/// What `siams export-policy` does.
#[derive(Clone, Debug)]
pub struct ExportRequest {
    /// The checkpoint (or policy file) to read.
    pub checkpoint: PathBuf,
    /// The evaluations' episodes, seeds and tasks (`holdout` is ignored: both regions run).
    pub eval: EvalRequest,
    /// The policy file to write.
    pub out: PathBuf,
}

/// What `siams export-policy` prints.
#[derive(Debug, Serialize)]
struct ExportReport<'a> {
    out: &'a Path,
    bytes: usize,
    scenario: siams_env::Scenario,
    method: siams_policy::Method,
    obs: siams_env::ObsMode,
    seed: u64,
    about: &'a PolicyAbout,
}

/// Evaluates the checkpoint's policy on fresh and held-out specs, writes the policy file with
/// both summaries, and prints an [`ExportReport`] line.
pub fn export_policy(request: &ExportRequest, out: &mut dyn Write) -> Result<()> {
    let path = &request.checkpoint;
    // Regression: `--out` at the checkpoint overwrote the file it read.
    check_output_file(&request.out, &[path])?;
    let bytes = std::fs::read(path).map_err(|e| bad_input(format!("{}: {e}", path.display())))?;
    let mut parts =
        read_policy(&bytes).map_err(|e| bad_input(format!("{}: {e}", path.display())))?;
    let mut trainer = load_policy(path, request.eval.device)?;
    let mut summary = |holdout| -> Result<EvalSummary> {
        let eval = EvalRequest {
            holdout,
            ..request.eval.clone()
        };
        Ok(EvalSummary::from(&evaluate(&mut trainer, &eval)?))
    };
    parts.about.fresh = Some(summary(false)?);
    parts.about.holdout = Some(summary(true)?);
    let file = parts.to_bytes()?;
    write_atomic(&request.out, &file)?;
    write_json_line(
        out,
        &ExportReport {
            out: &request.out,
            bytes: file.len(),
            scenario: parts.config.scenario,
            method: parts.config.method,
            obs: parts.config.obs,
            seed: parts.config.seed,
            about: &parts.about,
        },
    )
}
