//! The rollout: [`Trainer::collect`] acts in the batch of environments for `ppo.steps` steps,
//! records what PPO needs (observations, specs, next symbols, formulas, actions, their
//! log-probabilities, values, rewards and ends) and computes GAE's advantages and returns.

use burn::module::Module;
use siams_env::{Action, ObsMode, Space};
use siams_policy::ActorCritic;

use super::Trainer;
use crate::CurriculumKind;
use crate::TrainError;
use crate::batch::{HostBatch, HostObs, Pool};
use crate::gae::gae;
use crate::rollout::{HostActions, Rollout, read_batch, read_floats};

/// What the episodes that ended during one rollout did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct EndedEpisodes {
    pub count: usize,
    pub return_sum: f32,
    pub successes: usize,
}

impl Trainer {
    /// Fills the rollout buffer; returns what the episodes that ended during it did.
    pub(crate) async fn collect(&mut self) -> Result<EndedEpisodes, TrainError> {
        let (steps, n) = (self.config.ppo.steps, self.config.ppo.envs);
        let model = self.model.valid();
        let dim = match self.action_space {
            Space::Discrete { .. } => 0,
            Space::Box { .. } => self.action_space.len(),
        };
        self.rollout.clear(steps, n, self.obs_len, dim);
        let mut ended = EndedEpisodes::default();
        let mut env_actions = Vec::with_capacity(n);
        for t in 0..steps {
            self.collect_step(&model, t, &mut env_actions, &mut ended)
                .await?;
        }
        self.bootstrap(&model).await?;
        let p = &self.config.ppo;
        let (adv, ret) = gae(
            &self.rollout.rewards,
            &self.rollout.values,
            &self.rollout.dones,
            &self.rollout.last_values,
            p.gamma,
            p.gae_lambda,
        );
        self.rollout.advantages = adv;
        self.rollout.returns = ret;
        Ok(ended)
    }

    /// Rollout step `t`: records the batch's observations, acts with `model` (sampling from
    /// its distribution with the trainer's RNG), steps the environments with the actions
    /// (`env_actions`: a reused buffer) and records what they gave; counts the episodes that
    /// ended in `ended`.
    async fn collect_step(
        &mut self,
        model: &ActorCritic,
        t: usize,
        env_actions: &mut Vec<Action>,
        ended: &mut EndedEpisodes,
    ) -> Result<(), TrainError> {
        let n = self.config.ppo.envs;
        self.record_obs()?;
        let base = t * n;
        let value_input = {
            let r = &self.rollout;
            let batch = HostBatch {
                obs: step_obs(r, base, n),
                specs: &r.specs[base..],
                next: &r.next[base..],
                formulas: &r.formulas[base..],
            };
            self.space
                .input(&batch, self.policy_config.max_symbols, &self.infer_device)?
        };
        let out = model.forward(&value_input)?;
        let noise = out.dist.draw_noise(&mut self.rng, &self.infer_device);
        let actions = out.dist.sample(noise)?;
        let log_prob = out.dist.log_prob(&actions)?;
        let (actions, floats) = read_batch(actions, vec![log_prob, out.value]).await?;
        self.rollout.log_probs.extend_from_slice(&floats[0]);
        self.rollout.values.extend_from_slice(&floats[1]);
        env_actions.clear();
        for e in 0..n {
            env_actions.push(self.action_space.clip(&actions.action(e)));
        }
        match actions {
            HostActions::Discrete(a) => self.rollout.actions.extend_from_slice(&a),
            HostActions::Continuous(v, _) => self.rollout.continuous.extend_from_slice(&v),
        }
        self.envs.step(env_actions)?;
        self.rollout.rewards.extend_from_slice(self.envs.rewards());
        // This step's episode ends, written straight into the rollout (no buffer a step).
        let first = self.rollout.dones.len();
        let ends = self.envs.terminated().iter().zip(self.envs.truncated());
        self.rollout.dones.extend(ends.map(|(a, b)| *a || *b));
        for summary in self.envs.drain_finished() {
            ended.count += 1;
            ended.return_sum += summary.episode_return;
            ended.successes += usize::from(summary.success);
        }
        if self.curriculum.kind == CurriculumKind::Anti {
            for (e, &done) in self.rollout.dones[first..].iter().enumerate() {
                if done && let Some(env) = self.envs.env_mut(e) {
                    let source = self.curriculum.task_source(env, &mut self.rng);
                    env.set_task_source(source);
                }
            }
        }
        Ok(())
    }

    /// Reads `model`'s values of the observations after the rollout's last step (GAE's
    /// bootstrap) into the rollout.
    async fn bootstrap(&mut self, model: &ActorCritic) -> Result<(), TrainError> {
        let rows = self.current_rows()?;
        let input = self.space.input(
            &HostBatch {
                obs: match self.config.obs {
                    ObsMode::Pixels => HostObs::Pixels(self.envs.pixels()),
                    ObsMode::State => HostObs::State(self.envs.states(), self.obs_len),
                },
                specs: &rows.0,
                next: &rows.1,
                formulas: &rows.2,
            },
            self.policy_config.max_symbols,
            &self.infer_device,
        )?;
        let value = model.forward(&input)?.value;
        let last = read_floats(vec![value]).await?;
        self.rollout.last_values = last.into_iter().next().unwrap_or_default();
        Ok(())
    }

    /// The spec vectors, next symbols and shared formulas of the batch's current episodes.
    #[allow(clippy::type_complexity)]
    fn current_rows(
        &mut self,
    ) -> Result<
        (
            Vec<[f32; siams_spec::SPEC_DIM]>,
            Vec<Option<usize>>,
            Vec<siams_ltl::Formula>,
        ),
        TrainError,
    > {
        let n = self.envs.len();
        let (mut specs, mut next, mut formulas) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for e in 0..n {
            let Some(env) = self.envs.env(e) else {
                continue;
            };
            specs.push(env.next_spec_vector());
            next.push(env.next_symbol());
            formulas.push(self.space.shared(Pool::Train, e, env, env.formula())?);
        }
        Ok((specs, next, formulas))
    }

    /// Appends the batch's current observations, specs, next symbols and formulas.
    fn record_obs(&mut self) -> Result<(), TrainError> {
        match self.config.obs {
            ObsMode::Pixels => self.rollout.pixels.extend_from_slice(self.envs.pixels()),
            ObsMode::State => self.rollout.states.extend_from_slice(self.envs.states()),
        }
        let (specs, next, formulas) = self.current_rows()?;
        self.rollout.specs.extend(specs);
        self.rollout.next.extend(next);
        self.rollout.formulas.extend(formulas);
        Ok(())
    }
}

/// Observation rows `base..base + n` of the rollout.
fn step_obs(r: &Rollout, base: usize, n: usize) -> HostObs<'_> {
    let len = r.obs_len;
    if r.pixels.is_empty() {
        HostObs::State(&r.states[base * len..(base + n) * len], len)
    } else {
        HostObs::Pixels(&r.pixels[base * len..(base + n) * len])
    }
}
