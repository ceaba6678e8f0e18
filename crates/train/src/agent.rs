//! A trained policy acting in one environment a step at a time: the page's world view drives
//! the agent with it while the user drags detectable areas.
//!
//! The policy runs on `Device::flex()` (a copy of the checkpoint's weights, without the
//! optimizer), so [`Agent::act`]'s reads never wait and [`crate::now_or_never`] can drive it
//! from synchronous code, also in wasm.

use burn::tensor::Device;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use siams_env::{Action, Env, ObsMode, TaskEnv};
use siams_policy::ActorCritic;

use crate::batch::{HostBatch, HostObs, Pool, TaskSpace};
use crate::eval::{choose_actions, choose_from};
use crate::policy::{PolicyAbout, PolicyParts, read_policy};
use crate::weights::load_weights;
use crate::{TrainConfig, TrainError};

/// A checkpoint's policy, ready to act in environments of its world and scenario.
pub struct Agent {
    pub(crate) config: TrainConfig,
    about: PolicyAbout,
    pub(crate) model: ActorCritic,
    pub(crate) space: TaskSpace,
    pub(crate) device: Device,
    rng: ChaCha8Rng,
    greedy: bool,
    pub(crate) states: Vec<f32>,
}

impl Agent {
    /// The policy of a policy file or a checkpoint ([`crate::read_policy`]); sampled actions
    /// follow `seed`.
    pub fn from_bytes(bytes: &[u8], seed: u64) -> Result<Agent, TrainError> {
        let PolicyParts {
            config,
            about,
            weights,
        } = read_policy(bytes)?;
        let device = Device::flex();
        let model = config.policy_config()?.init(&device)?;
        let model = load_weights(model, weights, &config)?;
        Ok(Agent {
            space: TaskSpace::new(&config)?,
            config,
            about,
            model,
            device,
            rng: ChaCha8Rng::seed_from_u64(seed),
            greedy: false,
            states: Vec::new(),
        })
    }

    /// Where the policy comes from and how it did.
    pub fn about(&self) -> &PolicyAbout {
        &self.about
    }

    /// The configuration the policy was trained with.
    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    /// Take the most likely action (the Gaussian's mean) instead of sampling.
    pub fn set_greedy(&mut self, greedy: bool) {
        self.greedy = greedy;
    }

    /// Whether the policy takes the most likely action.
    pub fn greedy(&self) -> bool {
        self.greedy
    }

    /// Whether `env` is of the world and scenario the policy was trained on (an error saying
    /// which when not).
    pub fn check(&self, env: &TaskEnv) -> Result<(), TrainError> {
        let (trained, given) = (self.config.scenario, env.scenario());
        if trained != given {
            return Err(TrainError::Mismatch(format!(
                "the policy was trained on {} scenario {trained}, not {} scenario {given}",
                trained.world_name(),
                given.world_name()
            )));
        }
        Ok(())
    }

    /// The policy's action for `env`'s current state (its camera image or state, whatever
    /// `env`'s own observation mode), clipped to the action space. An environment of another
    /// world or scenario is an error. Use one agent per environment: it remembers the
    /// translations of that environment's formulas into its own store.
    pub async fn act(&mut self, env: &mut TaskEnv) -> Result<Action, TrainError> {
        let input = self.input(env)?;
        let actions = choose_actions(
            &self.model,
            &input,
            self.greedy,
            &mut self.rng,
            &self.device,
        )
        .await?;
        Ok(env.action_space().clip(&actions.action(0)))
    }

    /// The policy's action for `env`'s current state (as [`Agent::act`]) and the embedding it
    /// acted on: the state embedding (after FiLM or the method's conditioning) and the task
    /// embedding, concatenated (`ActorCritic::embed`, what the paper's Fig. 6 projects). One
    /// forward pass gives both.
    pub async fn act_and_embed(
        &mut self,
        env: &mut TaskEnv,
    ) -> Result<(Action, Vec<f32>), TrainError> {
        let input = self.input(env)?;
        let embedding = self.model.embed(&input)?;
        let out = self.model.heads(embedding.clone());
        let actions = choose_from(out, self.greedy, &mut self.rng, &self.device).await?;
        let rows = crate::rollout::read_floats(vec![embedding.flatten::<1>(0, 1)]).await?;
        let action = env.action_space().clip(&actions.action(0));
        Ok((action, rows.into_iter().next().unwrap_or_default()))
    }

    /// The critic's value of `env`'s current state for its task and specs now (the value map
    /// computes it over the floor: [`Agent::value_map`]).
    pub async fn value(&mut self, env: &mut TaskEnv) -> Result<f32, TrainError> {
        let input = self.input(env)?;
        let out = self.model.forward(&input)?;
        let read = crate::rollout::read_floats(vec![out.value]).await?;
        Ok(read[0][0])
    }

    /// The policy's input for `env`'s current state, after [`Agent::check`].
    fn input(&mut self, env: &mut TaskEnv) -> Result<siams_policy::PolicyInput, TrainError> {
        self.check(env)?;
        let formula = self.space.shared(Pool::Test, 0, env, env.formula())?;
        let (spec, next) = (env.next_spec_vector(), env.next_symbol());
        let obs = match self.config.obs {
            ObsMode::Pixels => HostObs::Pixels(env.camera_image()),
            ObsMode::State => {
                env.write_state(&mut self.states);
                HostObs::State(&self.states, self.states.len())
            }
        };
        self.space.input(
            &HostBatch {
                obs,
                specs: &[spec],
                next: &[next],
                formulas: &[formula],
            },
            self.model.config().max_symbols,
            &self.device,
        )
    }
}
