//! The environment's errors: every bad input a caller can give is one of these, never a panic.

use siams_ltl::parse::ParseError;
use siams_spec::SpecError;

/// What went wrong in an environment call. A call that fails changes nothing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EnvError {
    /// The action does not belong to the action space.
    #[error("action {action} is not in the action space {space}")]
    InvalidAction {
        /// The action as given.
        action: String,
        /// The space it should belong to.
        space: String,
    },
    /// A formula or spec names a proposition that is not one of the scenario's.
    #[error("`{name}` is not a symbol of this task (known: {known})")]
    UnknownProposition {
        /// The unknown name.
        name: String,
        /// The propositions the scenario has, comma-separated.
        known: String,
    },
    /// No scenario has this name.
    #[error("there is no scenario `{0}` (there are: nav1, nav2, arm)")]
    UnknownScenario(String),
    /// A scenario entry names a symbol the environment does not have.
    #[error("the {env} environment has no symbol `{symbol}` (it has: {known})")]
    UnknownSymbol {
        /// The environment's name.
        env: &'static str,
        /// The unknown symbol.
        symbol: String,
        /// The symbols the environment has, comma-separated.
        known: String,
    },
    /// A spec is invalid for its symbol.
    #[error("spec for `{proposition}`: {source}")]
    Spec {
        /// The proposition the spec was meant for.
        proposition: String,
        /// What is wrong with it.
        source: SpecError,
    },
    /// The task formula does not parse.
    #[error("the task formula does not parse: {0}")]
    Parse(#[from] ParseError),
    /// The formula is too large or names too many propositions.
    #[error("the task formula cannot be used: {0}")]
    Formula(String),
    /// The episode has ended; call `reset` first.
    #[error("the episode is over: call reset before stepping again")]
    EpisodeOver,
    /// A batch of actions or seeds has the wrong length.
    #[error("expected {expected} {what}, got {got}")]
    BatchSize {
        /// What was counted (`actions`, `environments`, …).
        what: &'static str,
        /// How many were expected.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// The environments of a batch disagree (different observation modes or spaces).
    #[error("the environments of a batch must agree: {0}")]
    Mismatch(String),
}
