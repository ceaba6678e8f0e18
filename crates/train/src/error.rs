//! The crate's error type.

use siams_env::EnvError;
use siams_policy::PolicyError;

/// Everything that can go wrong configuring, running, saving or loading training.
///
/// Every message says what to change: the field or file at fault and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrainError {
    /// A configuration value that cannot be trained with.
    #[error("invalid training configuration: `{field}` {problem}")]
    Config {
        /// The field at fault (`ppo.minibatch_size`, `scenario`, …).
        field: &'static str,
        /// What is wrong and what is expected.
        problem: String,
    },
    /// The environment refused something (an unknown world, a scenario it cannot host, a
    /// formula naming an unknown proposition, an invalid spec…).
    #[error("environment: {0}")]
    Env(#[from] EnvError),
    /// The policy refused its input or configuration.
    #[error("policy: {0}")]
    Policy(#[from] PolicyError),
    /// A formula cannot be used (it does not parse, or does not fit the trainer's store).
    #[error("formula: {0}")]
    Formula(String),
    /// Reading tensor data back from the device failed.
    #[error("reading tensor data from the device failed: {0}")]
    Device(String),
    /// The bytes are not a siams file of the kind expected at all (wrong magic bytes).
    #[error(
        "not a siams {name}: the file does not start with the magic bytes `{}`",
        String::from_utf8_lossy(*magic)
    )]
    NotA {
        /// The kind of file expected ("checkpoint", "policy file").
        name: &'static str,
        /// Its magic bytes.
        magic: &'static [u8; 8],
    },
    /// Bytes that are neither a checkpoint nor a policy file, where either would do.
    #[error(
        "not a siams checkpoint or policy file: the file starts with neither `SIAMSCKP` nor \
         `SIAMSPOL`"
    )]
    NotAPolicy,
    /// A checkpoint or policy file written by a format version this build cannot read.
    #[error(
        "{name} format version {found} is not supported (this build reads version \
         {supported}){reason}; retrain or convert it with the siams version that wrote it"
    )]
    UnsupportedVersion {
        /// The kind of file ("checkpoint", "policy file").
        name: &'static str,
        /// The version the file declares.
        found: u32,
        /// The version this build reads.
        supported: u32,
        /// Why that version is gone, when it is known (starts with `: `), else empty.
        reason: &'static str,
    },
    /// A checkpoint or policy file ends early: it was cut off while being written or copied.
    #[error("truncated {name}: expected {expected} bytes, got {got}")]
    Truncated {
        /// The kind of file ("checkpoint", "policy file").
        name: &'static str,
        /// How many bytes the header promises (or the header's own size), at most `u64::MAX`.
        expected: u64,
        /// How many there are.
        got: u64,
    },
    /// A checkpoint's, policy file's or shard message's bytes were altered after they were
    /// written (checksum mismatch or a malformed section).
    #[error("corrupted data: {0}")]
    Corrupted(String),
    /// A well-formed checkpoint whose parts do not fit together (e.g. weights of another
    /// method or observation mode than its configuration builds).
    #[error("checkpoint does not match its configuration: {0}")]
    Mismatch(String),
    /// Training produced a non-finite loss or parameter: the run cannot go on.
    #[error(
        "training diverged at update {update}: {what} is not finite (is the learning rate too \
         high?); the run stops, and its last checkpoint holds the last good weights"
    )]
    Diverged {
        /// The update that diverged.
        update: u64,
        /// What turned non-finite (`policy_loss`, `the policy's parameters`, …).
        what: &'static str,
    },
    /// A value map that cannot be drawn (a grid out of range).
    #[error("value map: {0}")]
    ValueMap(String),
    /// Reading or writing a checkpoint file failed.
    #[error("checkpoint file `{path}`: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
}

impl TrainError {
    /// A [`TrainError::Config`] for `field`.
    pub(crate) fn config(field: &'static str, problem: impl Into<String>) -> Self {
        TrainError::Config {
            field,
            problem: problem.into(),
        }
    }

    /// Maps a failed device read.
    pub(crate) fn device(err: impl std::fmt::Display) -> Self {
        TrainError::Device(err.to_string())
    }
}
