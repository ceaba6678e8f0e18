//! The policy's embeddings along its own rollouts: what the paper's Fig. 6 projects. One
//! collection for `siams embed` and for the page's Fig. 6 card, so both see the same points
//! for the same policy and seed.
//!
//! Episodes draw tasks from every curriculum level and specs from the policy's training
//! distribution (outside its held-out region). Episode `i` starts from
//! `episode_seed(seed ^ EMBED_STREAM, i, 0)` (never a training or test episode); the agent
//! samples its actions with its own seed. Every step with a next symbol is one point.

use siams_env::{Env, TaskEnv, TaskSource, episode_seed};
use siams_spec::{SpecRanges, SymbolSpec};

use crate::{Agent, TrainError};

/// XORed into the seed for the embedding rollouts' starts: never a training or test episode.
pub const EMBED_STREAM: u64 = 0xE3B0_5EED_E3B0_5EED;

/// One step of a rollout that had a next symbol.
#[derive(Clone, Debug, PartialEq)]
pub struct EmbedPoint {
    /// The episode (0-based, in collection order).
    pub episode: usize,
    /// The environment step within it.
    pub step: u32,
    /// The next symbol: an index into [`EmbedRollouts::propositions`].
    pub symbol: usize,
    /// The next symbol's spec in this episode.
    pub spec: SymbolSpec,
    /// The policy's state and task embeddings, concatenated ([`Agent::act_and_embed`]).
    pub embedding: Vec<f32>,
}

/// Where a spec lies in its ranges, each in [0, 1]: θ (the colour's hue in Fig. 6 b) and d
/// (its brightness). `None` for a reach spec, which has neither.
pub fn spec_units(spec: &SymbolSpec, ranges: &SpecRanges) -> Option<(f32, f32)> {
    let unit = |v: f32| (v + 1.0) / 2.0;
    match spec {
        SymbolSpec::Area(s) => Some((
            unit(ranges.area.theta_deg.normalise(s.theta_deg)),
            unit(ranges.area.d.normalise(s.d)),
        )),
        SymbolSpec::Cone(s) => Some((
            unit(ranges.cone.theta_deg.normalise(s.theta_deg)),
            unit(ranges.cone.d.normalise(s.d)),
        )),
        SymbolSpec::Reach(_) => None,
    }
}

/// Rollouts of one policy, an episode at a time, and the points they gave.
pub struct EmbedRollouts {
    env: TaskEnv,
    propositions: Vec<String>,
    seed: u64,
    episodes: usize,
    points: Vec<EmbedPoint>,
}

impl EmbedRollouts {
    /// An empty collection for `agent`'s scenario and observation, starts from `seed`.
    pub fn new(agent: &Agent, seed: u64) -> Result<Self, TrainError> {
        let config = agent.config();
        let mut env = TaskEnv::new(config.scenario, config.obs)?;
        env.set_spec_sampling(true);
        env.set_spec_region(config.training_region())?;
        env.set_task_source(TaskSource::Curriculum {
            level: config.scenario.max_level(),
        });
        Ok(EmbedRollouts {
            propositions: config.scenario.propositions(),
            env,
            seed,
            episodes: 0,
            points: Vec::new(),
        })
    }

    /// Runs the next episode with `agent` (which must be the one given to [`Self::new`], or
    /// one of its scenario) and returns how many points it added.
    pub async fn run_episode(&mut self, agent: &mut Agent) -> Result<usize, TrainError> {
        let before = self.points.len();
        let env = &mut self.env;
        env.reset(episode_seed(
            self.seed ^ EMBED_STREAM,
            self.episodes as u64,
            0,
        ));
        while !env.is_done() {
            let action = match env.next_symbol() {
                Some(symbol) => {
                    let (action, embedding) = agent.act_and_embed(env).await?;
                    self.points.push(EmbedPoint {
                        episode: self.episodes,
                        step: env.steps(),
                        symbol,
                        spec: env.spec(&self.propositions[symbol])?,
                        embedding,
                    });
                    action
                }
                None => agent.act(env).await?,
            };
            env.step(&action)?;
        }
        self.episodes += 1;
        Ok(self.points.len() - before)
    }

    /// The episodes run so far.
    pub fn episodes(&self) -> usize {
        self.episodes
    }

    /// The points collected so far, in order.
    pub fn points(&self) -> &[EmbedPoint] {
        &self.points
    }

    /// The scenario's propositions, which [`EmbedPoint::symbol`] indexes.
    pub fn propositions(&self) -> &[String] {
        &self.propositions
    }

    /// The ranges the specs were drawn in (for [`spec_units`]).
    pub fn ranges(&self) -> &SpecRanges {
        self.env.ranges()
    }
}
