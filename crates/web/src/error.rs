//! [`WebError`]: why one of the page's calls failed, by its cause. Its text is what the page
//! shows (`{ok: false, error: {message}}`, or the message thrown by a constructor); a call that
//! fails changes nothing.

use std::fmt;

use siams_env::EnvError;
use siams_report::ReportError;
use siams_train::TrainError;
use siams_train::json::JsonError;

/// Why a call of the page's API failed.
#[derive(Debug)]
pub enum WebError {
    /// The world refused: an unknown scenario, a formula or spec it cannot take, an action of
    /// the wrong kind.
    Env(EnvError),
    /// A step after the episode ended.
    EpisodeOver,
    /// Training, a policy file or a checkpoint failed (siams-train's reason).
    Train(TrainError),
    /// A training configuration (JSON) that does not read.
    Config(JsonError),
    /// A spec object from the page that does not read as a spec.
    NotASpec(String),
    /// A key that stands for no action in the world.
    NoSuchKey {
        /// The key (`KeyboardEvent.key`).
        key: String,
        /// The world's name.
        world: &'static str,
    },
    /// A proposition the call needs is not the scenario's, or lacks what the call needs.
    Proposition {
        /// The proposition as given.
        proposition: String,
        /// What is wrong with it.
        problem: PropositionProblem,
    },
    /// A dragged position that is not a finite point.
    NotAFinitePoint,
    /// A count outside `1..=max`.
    OutOfRange {
        /// What is counted.
        name: &'static str,
        /// The largest count allowed.
        max: usize,
        /// The count given.
        got: usize,
    },
    /// There is no next symbol to walk to.
    NoNextSymbol,
    /// No policy is loaded to act with.
    NoPolicy,
    /// The policy's device would need asynchronous reads where the call reads at once.
    NotAtOnce,
    /// The run has reached its step budget (the budget).
    BudgetReached(u64),
    /// A training backend that does not exist (its name).
    NoSuchBackend(String),
    /// The trainer is busy with another call (the page calls one at a time).
    Busy,
    /// Fewer steps with a next symbol than a projection needs (how many there were).
    TooFewPoints(usize),
    /// The embedding's PCA failed (siams-report's reason).
    Pca(ReportError),
    /// A colour could not be made (siams-report's reason).
    Colour(ReportError),
}

/// What is wrong with a proposition a call names ([`WebError::Proposition`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PropositionProblem {
    /// The scenario has no such proposition.
    NotInScenario,
    /// It has no spec.
    NoSpec,
    /// Its spec is not a detectable area on the floor, so it cannot be dragged.
    NotDraggable,
}

impl fmt::Display for WebError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WebError::Env(e) => e.fmt(f),
            WebError::EpisodeOver => {
                f.write_str("the episode is over: press Reset (or change the task) to play again")
            }
            WebError::Train(e) => e.fmt(f),
            WebError::Config(e) => write!(f, "the configuration: {e}"),
            WebError::NotASpec(why) => write!(f, "not a spec: {why}"),
            WebError::NoSuchKey { key, world } => {
                write!(f, "the key `{key}` does nothing in the {world} world")
            }
            WebError::Proposition {
                proposition,
                problem,
            } => match problem {
                PropositionProblem::NotInScenario => {
                    write!(f, "`{proposition}` is not a proposition of this scenario")
                }
                PropositionProblem::NoSpec => write!(f, "`{proposition}` has no spec"),
                PropositionProblem::NotDraggable => write!(
                    f,
                    "`{proposition}` has no detectable area to drag (only letter areas move)"
                ),
            },
            WebError::NotAFinitePoint => f.write_str("the drag position is not a finite point"),
            WebError::OutOfRange { name, max, got } => {
                write!(f, "{name} must lie in 1..={max}, got {got}")
            }
            WebError::NoNextSymbol => f.write_str("there is no next symbol to walk to"),
            WebError::NoPolicy => {
                f.write_str("no policy is loaded: train one, or load a checkpoint")
            }
            WebError::NotAtOnce => f.write_str("the policy's device needs asynchronous reads"),
            WebError::BudgetReached(steps) => write!(
                f,
                "the run reached its {steps} steps: raise the step budget to go on"
            ),
            WebError::NoSuchBackend(name) => {
                write!(f, "there is no backend `{name}`: use auto, webgpu or cpu")
            }
            WebError::Busy => f.write_str("the trainer is busy with another call"),
            WebError::TooFewPoints(n) => {
                write!(f, "only {n} steps had a next symbol: too few to project")
            }
            WebError::Pca(e) => write!(f, "PCA: {e}"),
            WebError::Colour(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for WebError {}

impl From<EnvError> for WebError {
    fn from(e: EnvError) -> Self {
        match e {
            EnvError::EpisodeOver => WebError::EpisodeOver,
            other => WebError::Env(other),
        }
    }
}

impl From<TrainError> for WebError {
    fn from(e: TrainError) -> Self {
        WebError::Train(e)
    }
}

impl From<JsonError> for WebError {
    fn from(e: JsonError) -> Self {
        WebError::Config(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_error_reads_as_the_page_has_always_shown_it() {
        let cases = [
            (WebError::Busy, "the trainer is busy with another call"),
            (
                WebError::OutOfRange {
                    name: "episodes",
                    max: 64,
                    got: 0,
                },
                "episodes must lie in 1..=64, got 0",
            ),
            (
                WebError::Proposition {
                    proposition: "reach_redbox".into(),
                    problem: PropositionProblem::NotDraggable,
                },
                "`reach_redbox` has no detectable area to drag (only letter areas move)",
            ),
            (
                WebError::from(EnvError::EpisodeOver),
                "the episode is over: press Reset (or change the task) to play again",
            ),
            (
                WebError::BudgetReached(4096),
                "the run reached its 4096 steps: raise the step budget to go on",
            ),
        ];
        for (error, text) in cases {
            assert_eq!(error.to_string(), text);
        }
    }
}
