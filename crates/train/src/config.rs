//! Training configuration: PPO's hyper-parameters, the curriculum, the tests, and the policy
//! derived from the environment.
//!
//! Every field has a default: the paper's value where it gives one, LTL2Action's otherwise (each
//! field's doc says which). Unknown fields are refused, so a typo in a
//! JSON config is an error rather than a silently ignored setting.

use serde::{Deserialize, Serialize};
use siams_env::{Env, ObsMode, Scenario, Space, TaskEnv};
use siams_ltl::Store;
use siams_ltl::graph::Vocabulary;
use siams_policy::{
    ActionHead, CnnConfig, ConvImpl, DEFAULT_PROP_SLOTS, FilmLayers, GaussianStd, Method,
    MlpConfig, ObservationConfig, PolicyConfig,
};
use siams_spec::{Holdout, SpecRanges, SpecRegion};

use crate::TrainError;

/// PPO's hyper-parameters (LTL2Action's defaults; CleanRL's names).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoConfig {
    /// Environments stepped in parallel (16).
    pub envs: usize,
    /// Steps each environment takes per rollout (128): a batch is `envs · steps` samples.
    pub steps: usize,
    /// Passes over the batch per update (4).
    pub epochs: usize,
    /// Samples per minibatch (256).
    pub minibatch_size: usize,
    /// Adam's learning rate (3e-4).
    pub lr: f64,
    /// Adam's ε (1e-8).
    pub adam_eps: f32,
    /// Anneal the learning rate linearly to 0 over the run (off, as LTL2Action).
    pub anneal_lr: bool,
    /// Discount γ (0.99).
    pub gamma: f32,
    /// GAE's λ (0.95).
    pub gae_lambda: f32,
    /// The clipping ε of the surrogate objective and of the value loss (0.2).
    pub clip: f32,
    /// Clip the value loss around the rollout's values with the same ε (on).
    pub clip_value: bool,
    /// Entropy bonus coefficient; unset is [`DISCRETE_ENTROPY_COEF`] (LTL2Action's 0.01) for
    /// the rooms' discrete actions and [`CONTINUOUS_ENTROPY_COEF`] (0.001) for the arm's
    /// continuous ones. Measured on the arm (SIAMS, seed 1): at 0.01 the state-independent
    /// log σ grows without bound (entropy 4 → 25 over 2.3 M steps, test success at chance,
    /// 0.2), as the environment clips the actions; at 0 level 1 passes only at 3.7 M steps and
    /// level 2 collapses (entropy down to −3, success 0.2); at 0.001 both levels pass by 1.2 M.
    pub entropy_coef: Option<f32>,
    /// Value loss coefficient (0.5).
    pub value_coef: f32,
    /// Global gradient-norm limit over all parameters, as PyTorch's `clip_grad_norm_` (0.5).
    pub max_grad_norm: f32,
    /// Normalise advantages per minibatch (off: LTL2Action does not; CleanRL does).
    pub normalize_advantages: bool,
    /// Shards each minibatch's gradient is computed in (1): with `S > 1` the shards' gradients
    /// are added in shard order (`shards.rs`), computed in parallel by helpers where a pool of
    /// them is set (`Trainer::set_shard_pool`) and in turn otherwise, so a run's bytes depend
    /// on `S` and not on the helpers. CPU backend only: a trainer on another device sets it
    /// to 1.
    pub shards: usize,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            envs: 16,
            steps: 128,
            epochs: 4,
            minibatch_size: 256,
            lr: 3e-4,
            adam_eps: 1e-8,
            anneal_lr: false,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip: 0.2,
            clip_value: true,
            entropy_coef: None,
            value_coef: 0.5,
            max_grad_norm: 0.5,
            normalize_advantages: false,
            shards: 1,
        }
    }
}

impl PpoConfig {
    /// Samples per update: `envs · steps`.
    pub fn batch_size(&self) -> usize {
        self.envs.saturating_mul(self.steps)
    }
}

/// The entropy bonus of discrete-action runs when the config leaves it unset (LTL2Action's).
pub const DISCRETE_ENTROPY_COEF: f32 = 0.01;
/// The entropy bonus of the arm's continuous-action runs when the config leaves it unset
/// (see [`PpoConfig::entropy_coef`] for the measurements behind it).
pub const CONTINUOUS_ENTROPY_COEF: f32 = 0.001;

/// The curriculum strategy (paper §VI-A, "Curriculum strategy").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CurriculumKind {
    /// Symbol-number curriculum: start at level 1, train on the tasks at or below the level,
    /// go up by one when their mean test success exceeds the threshold.
    #[default]
    Symbol,
    /// Anti-curriculum: start at the highest level, train on the tasks at or above the level,
    /// go down by one when their mean test success exceeds the threshold.
    Anti,
    /// No curriculum: every level's tasks from the start; tests cover all of them.
    None,
}

impl CurriculumKind {
    /// Every strategy: the paper's symbol-number curriculum first, then its two ablations.
    pub const ALL: [CurriculumKind; 3] = [
        CurriculumKind::Symbol,
        CurriculumKind::Anti,
        CurriculumKind::None,
    ];
}

impl std::str::FromStr for CurriculumKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "symbol" => Ok(CurriculumKind::Symbol),
            "anti" => Ok(CurriculumKind::Anti),
            "none" => Ok(CurriculumKind::None),
            other => Err(format!(
                "unknown curriculum `{other}` (expected symbol, anti or none)"
            )),
        }
    }
}

/// The curriculum's periodic tests (paper: 20 episodes per task every 25 updates, 0.9).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TestConfig {
    /// Episodes run for every tested task (20).
    pub episodes_per_task: usize,
    /// Test after every this many updates (25); 0 never tests.
    pub every_updates: u64,
    /// The level changes when the mean success over the tested tasks exceeds this (0.9).
    pub threshold: f32,
    /// Also test before the first update (off).
    pub at_start: bool,
    /// Act greedily (argmax / mean) in tests instead of sampling (off: LTL2Action samples).
    pub greedy: bool,
    /// At most this many test episodes run side by side in one batched forward (64).
    pub parallel: usize,
    /// Sample the tested tasks, `tasks_per_level` for every level the test covers, drawn
    /// afresh at each test from the run's test stream as [`TestConfig::sampling`] says; unset
    /// is the scenario's default (every task for nav1 and the arm, 24 for nav2, whose 1,956
    /// tasks would make a literal level-6 test about 39,000 episodes). The paper tests every
    /// task: this is the project's deviation for nav2.
    pub tasks_per_level: Option<usize>,
    /// How a sampled test draws its tasks: `pooled` (the default) or `per_level` (what runs
    /// made before issue 26 did). See [`TestSampling`].
    pub sampling: TestSampling,
}

/// How a curriculum test that samples its tasks ([`TestConfig::tasks_per_level`]) draws them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TestSampling {
    /// `tasks_per_level × levels` distinct tasks drawn uniformly from all the tasks at or
    /// below the level: every task is as likely to be tested, so the mean success over the
    /// sample is an unbiased estimate of the paper's mean over all of them, the level rule's
    /// threshold means what the paper's does.
    #[default]
    Pooled,
    /// `tasks_per_level` distinct tasks from each level: every level weighs alike in the mean
    /// (nav2 with 24: levels 1–2, 1.8 % of the tasks, weigh 24 %; levels 5–6, 74 %, weigh
    /// 38 %), which makes the 0.9 threshold easier to pass than the paper's mean. The runs of
    /// issues before 26 sampled so.
    PerLevel,
}

impl Default for TestConfig {
    fn default() -> Self {
        TestConfig {
            episodes_per_task: 20,
            every_updates: 25,
            threshold: 0.9,
            at_start: false,
            greedy: false,
            parallel: 64,
            tasks_per_level: None,
            sampling: TestSampling::Pooled,
        }
    }
}

/// The test sample size per level [`TestConfig::tasks_per_level`] falls back to.
pub fn default_test_tasks_per_level(scenario: Scenario) -> Option<usize> {
    match scenario {
        Scenario::Nav2 => Some(24),
        Scenario::Nav1 | Scenario::Arm => None,
    }
}

/// Everything a training run needs; [`TrainConfig::default`] is the paper's navigation
/// scenario 1 with SIAMS, pixels and the symbol curriculum.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// The scenario: `nav1`, `nav2` or `arm` (it decides the world, the propositions, the
    /// curriculum and the defaults).
    pub scenario: Scenario,
    /// The task-conditioning method (SIAMS).
    pub method: Method,
    /// The curriculum strategy (symbol).
    pub curriculum: CurriculumKind,
    /// The observations (pixels, the paper's 80×60 camera; or state, the world as numbers).
    pub obs: ObsMode,
    /// The run's seed: weights, environments, actions, shuffles and test seeds follow from it.
    pub seed: u64,
    /// Stop after this many environment steps; unset is the scenario's budget in the paper
    /// (nav1 40 M, nav2 50 M, arm 30 M). A trainer's own config always has it set.
    pub total_steps: Option<u64>,
    /// PPO's hyper-parameters.
    pub ppo: PpoConfig,
    /// The curriculum's tests.
    pub test: TestConfig,
    /// Threads natively: the environments step on them, and `siams train` runs the CPU
    /// backend's kernels on as many (1; wasm always uses 1).
    pub threads: usize,
    /// Which state-encoder layers FiLM modulates; unset is the scenario's default, the
    /// paper's best (the last layer for navigation, all three for the arm).
    pub film_layers: Option<FilmLayers>,
    /// The region of the spec space held out from training and the curriculum's tests (letters
    /// θ ∈ [20°, 40°], cones θ ∈ [60°, 120°]); `null` trains on every spec.
    pub holdout: Option<Holdout>,
    /// Which convolution the pixel CNN runs: `auto` (siams's im2col on the CPU backend,
    /// burn's on a GPU) or `burn` (burn's conv2d everywhere). Both compute the same function;
    /// `burn` is there to compare speed.
    pub conv: ConvImpl,
    /// The `state` encoder's hidden widths, one linear layer with ReLU each (the layers FiLM
    /// can modulate); unset is two layers of 64. The paper's CNN has three layers: with two,
    /// Table 2's `last_two` and `all` are the same placement, so its `state` ablation sets
    /// three. Only for `state` observations.
    pub state_encoder: Option<Vec<usize>>,
    /// Every this many updates all environments start fresh episodes, seeded by `(seed,
    /// updates)` exactly as a resumed run's are, so that a run checkpointed at these updates
    /// and resumed trains the same as one that never stopped (`siams train` then checkpoints
    /// at them). 0 (the default): episodes run on across updates, and a resumed run starts
    /// fresh ones wherever it stopped.
    pub fresh_episodes_every: u64,
    /// The Gaussian head's σ, for the arm's continuous actions: `state_independent` (the
    /// default, and what a config of before the field reads as: one learned `log σ` per action
    /// dimension, unbounded, which [`CONTINUOUS_ENTROPY_COEF`] was tuned to) or `bounded`
    /// (LTL2Action's state-dependent `σ = softplus(tanh(·)) + 1e-3`, within about `(0.314,
    /// 1.314)`; see [`GaussianStd`]). A scenario with discrete actions refuses `bounded`.
    pub gaussian_std: GaussianStd,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            scenario: Scenario::Nav1,
            method: Method::Siams,
            curriculum: CurriculumKind::Symbol,
            obs: ObsMode::Pixels,
            seed: 0,
            total_steps: None,
            ppo: PpoConfig::default(),
            test: TestConfig::default(),
            threads: 1,
            film_layers: None,
            holdout: Some(Holdout::default()),
            conv: ConvImpl::Auto,
            state_encoder: None,
            fresh_episodes_every: 0,
            gaussian_std: GaussianStd::StateIndependent,
        }
    }
}

/// The most environments a rollout steps at once (`ppo.envs`). Every size a config gives has
/// an upper bound, far above any experiment's, so that a typo is an error naming the field
/// instead of an allocation that aborts the process or a loop that never ends.
pub const MAX_ENVS: usize = 1024;
/// The most steps of one rollout per environment (`ppo.steps`).
pub const MAX_ROLLOUT_STEPS: usize = 8192;
/// The most samples of one rollout (`ppo.envs × ppo.steps`) and of a minibatch.
pub const MAX_BATCH: usize = 1 << 17;
/// The most passes over a rollout (`ppo.epochs`).
pub const MAX_EPOCHS: usize = 1000;
/// The most episodes per task of a test or an evaluation.
pub const MAX_EPISODES_PER_TASK: usize = 10_000;
/// The most episodes run side by side in a test or an evaluation.
pub const MAX_PARALLEL: usize = 4096;
/// The most tasks a test samples per level.
pub const MAX_TASKS_PER_LEVEL: usize = 100_000;
/// The most shards a minibatch may be split into (`ppo.shards`).
pub const MAX_SHARDS: usize = 64;
/// The most episodes of one evaluation (tasks × episodes per task).
pub const MAX_EVAL_EPISODES: usize = 1 << 22;
/// The most threads stepping environments.
pub const MAX_THREADS: usize = 256;
/// The most hidden layers of the `state` encoder (`state_encoder`).
pub const MAX_STATE_LAYERS: usize = 8;
/// The widest hidden layer of the `state` encoder.
pub const MAX_STATE_WIDTH: usize = 4096;

/// `value` of `field` is between 1 and `max`.
pub(crate) fn check_size(field: &'static str, value: usize, max: usize) -> Result<(), TrainError> {
    if value == 0 {
        return Err(TrainError::config(field, "must be at least 1"));
    }
    if value > max {
        return Err(TrainError::config(
            field,
            format!("must be at most {max}, got {value}"),
        ));
    }
    Ok(())
}

impl TrainConfig {
    /// Checks every value a run depends on, naming the first field at fault.
    pub fn validate(&self) -> Result<(), TrainError> {
        let p = &self.ppo;
        let sizes = [
            ("ppo.envs", p.envs, MAX_ENVS),
            ("ppo.steps", p.steps, MAX_ROLLOUT_STEPS),
            ("ppo.epochs", p.epochs, MAX_EPOCHS),
            ("ppo.minibatch_size", p.minibatch_size, MAX_BATCH),
            ("ppo.shards", p.shards, MAX_SHARDS),
            (
                "test.episodes_per_task",
                self.test.episodes_per_task,
                MAX_EPISODES_PER_TASK,
            ),
            ("test.parallel", self.test.parallel, MAX_PARALLEL),
            ("threads", self.threads, MAX_THREADS),
        ];
        for (field, value, max) in sizes {
            check_size(field, value, max)?;
        }
        if p.shards > p.minibatch_size {
            return Err(TrainError::config(
                "ppo.shards",
                format!(
                    "must be at most ppo.minibatch_size ({}), got {}",
                    p.minibatch_size, p.shards
                ),
            ));
        }
        if p.batch_size() > MAX_BATCH {
            return Err(TrainError::config(
                "ppo.envs",
                format!(
                    "× ppo.steps is the rollout's size, which must be at most {MAX_BATCH}, got \
                     {} × {}",
                    p.envs, p.steps
                ),
            ));
        }
        if !(p.lr.is_finite() && p.lr > 0.0) {
            return Err(TrainError::config(
                "ppo.lr",
                format!("must be a positive number, got {}", p.lr),
            ));
        }
        let unit = [
            ("ppo.gamma", p.gamma),
            ("ppo.gae_lambda", p.gae_lambda),
            ("test.threshold", self.test.threshold),
        ];
        for (field, value) in unit {
            if !(0.0..=1.0).contains(&value) {
                return Err(TrainError::config(
                    field,
                    format!("must lie in [0, 1], got {value}"),
                ));
            }
        }
        let non_negative = [
            ("ppo.adam_eps", p.adam_eps),
            ("ppo.clip", p.clip),
            ("ppo.entropy_coef", p.entropy_coef.unwrap_or(0.0)),
            ("ppo.value_coef", p.value_coef),
            ("ppo.max_grad_norm", p.max_grad_norm),
        ];
        for (field, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(TrainError::config(
                    field,
                    format!("must be a finite number ≥ 0, got {value}"),
                ));
            }
        }
        if p.clip <= 0.0 {
            return Err(TrainError::config("ppo.clip", "must be positive (PPO's ε)"));
        }
        if let Some(tasks) = self.test.tasks_per_level {
            check_size("test.tasks_per_level", tasks, MAX_TASKS_PER_LEVEL)?;
        }
        if let Some(holdout) = &self.holdout {
            holdout
                .validate(&SpecRanges::default())
                .map_err(|e| TrainError::config("holdout", e.to_string()))?;
        }
        if let Some(widths) = &self.state_encoder {
            self.validate_state_encoder(widths)?;
        }
        if self.gaussian_std != GaussianStd::StateIndependent && !self.continuous_actions() {
            return Err(TrainError::config(
                "gaussian_std",
                format!(
                    "is the Gaussian head's σ, but {}'s actions are discrete (unset it)",
                    self.scenario
                ),
            ));
        }
        Ok(())
    }

    /// Whether the scenario's world acts continuously (the arm, through a Gaussian head) rather
    /// than by discrete actions (the rooms).
    fn continuous_actions(&self) -> bool {
        match self.scenario {
            Scenario::Arm => true,
            Scenario::Nav1 | Scenario::Nav2 => false,
        }
    }

    /// `state_encoder` names 1 to [`MAX_STATE_LAYERS`] widths of 1 to [`MAX_STATE_WIDTH`], for
    /// a run on `state` (the pixel CNN's layout is the paper's).
    fn validate_state_encoder(&self, widths: &[usize]) -> Result<(), TrainError> {
        const FIELD: &str = "state_encoder";
        if self.obs != ObsMode::State {
            return Err(TrainError::config(
                FIELD,
                "is the `state` encoder's layout, but this run observes pixels (unset it)",
            ));
        }
        if widths.is_empty() || widths.len() > MAX_STATE_LAYERS {
            return Err(TrainError::config(
                FIELD,
                format!(
                    "must name 1 to {MAX_STATE_LAYERS} hidden widths, got {}",
                    widths.len()
                ),
            ));
        }
        for &w in widths {
            check_size("state_encoder's widths", w, MAX_STATE_WIDTH)?;
        }
        Ok(())
    }

    /// The entropy bonus: [`PpoConfig::entropy_coef`], or the default of the scenario's action
    /// space ([`CONTINUOUS_ENTROPY_COEF`] for the arm, [`DISCRETE_ENTROPY_COEF`] otherwise).
    pub fn entropy_coef(&self) -> f32 {
        let default = if self.continuous_actions() {
            CONTINUOUS_ENTROPY_COEF
        } else {
            DISCRETE_ENTROPY_COEF
        };
        self.ppo.entropy_coef.unwrap_or(default)
    }

    /// The config with the scenario's defaults filled in where it leaves them unset (the step
    /// budget, the entropy bonus, FiLM's layers): what a trainer runs and writes into every
    /// checkpoint and `config.json`. Two configs run the same experiment exactly when their
    /// resolved forms are equal.
    pub fn resolved(mut self) -> TrainConfig {
        self.total_steps = Some(self.step_budget());
        self.ppo.entropy_coef = Some(self.entropy_coef());
        self.film_layers = Some(self.film_layers_or_default());
        self
    }

    /// The FiLM layers: [`TrainConfig::film_layers`] or the scenario's default
    /// ([`Scenario::film_last_layers`]).
    pub fn film_layers_or_default(&self) -> FilmLayers {
        self.film_layers
            .unwrap_or_else(|| FilmLayers::last(self.scenario.film_last_layers()))
    }

    /// The step budget: [`TrainConfig::total_steps`] or the scenario's paper budget.
    pub fn step_budget(&self) -> u64 {
        self.total_steps
            .unwrap_or_else(|| self.scenario.paper_steps())
    }

    /// The tasks tested per level: [`TestConfig::tasks_per_level`] or the scenario's default
    /// (`None`: every task).
    pub fn test_tasks_per_level(&self) -> Option<usize> {
        self.test
            .tasks_per_level
            .or_else(|| default_test_tasks_per_level(self.scenario))
    }

    /// Where training and the curriculum's tests draw specs: outside the held-out region.
    pub fn training_region(&self) -> SpecRegion {
        self.holdout.map_or(SpecRegion::All, SpecRegion::Outside)
    }

    /// One environment as the run builds them: the scenario's world and propositions, specs
    /// sampled at every reset (as the paper trains) outside the held-out region, the
    /// curriculum's first level as task source.
    pub fn make_env(&self) -> Result<TaskEnv, TrainError> {
        let mut env = TaskEnv::new(self.scenario, self.obs)?;
        env.set_spec_sampling(true);
        env.set_spec_region(self.training_region())?;
        Ok(env)
    }

    /// The vocabulary the task GNN reads: the scenario's propositions (interned in `store`,
    /// in scenario order) over [`DEFAULT_PROP_SLOTS`] slots.
    pub fn vocabulary(&self, store: &mut Store) -> Result<Vocabulary, TrainError> {
        let props = self
            .scenario
            .propositions()
            .iter()
            .map(|p| store.prop(p))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| TrainError::Formula(e.to_string()))?;
        Vocabulary::new(props, DEFAULT_PROP_SLOTS).map_err(|e| {
            TrainError::config(
                "scenario",
                format!("its propositions do not fit the GNN vocabulary: {e}"),
            )
        })
    }

    /// The policy this run trains: the method, the observation kind and length and the
    /// action head of the world (with [`TrainConfig::gaussian_std`]'s σ for continuous
    /// actions), FiLM layers, and the vocabulary's size.
    pub fn policy_config(&self) -> Result<PolicyConfig, TrainError> {
        let env = self.make_env()?;
        let observation = match self.obs {
            ObsMode::Pixels => ObservationConfig::Pixels,
            ObsMode::State => ObservationConfig::State {
                len: env.observation_space().len(),
            },
        };
        let action = match env.action_space() {
            Space::Discrete { n } => ActionHead::Categorical { n: n as usize },
            Space::Box { shape, .. } => ActionHead::Gaussian {
                dim: shape.iter().product(),
                mean_scale: 1.0,
                init_log_std: 0.0,
                std: self.gaussian_std,
            },
        };
        let film_layers = self.film_layers_or_default();
        let mut store = Store::new();
        let vocab = self.vocabulary(&mut store)?;
        Ok(PolicyConfig {
            method: self.method,
            observation,
            action,
            film_layers,
            vocab_size: vocab.len(),
            max_symbols: DEFAULT_PROP_SLOTS,
            cnn: CnnConfig {
                conv: self.conv,
                ..CnnConfig::default()
            },
            mlp: self
                .state_encoder
                .clone()
                .map_or_else(MlpConfig::default, |hidden| MlpConfig { hidden }),
            ..PolicyConfig::default()
        })
    }
}

#[cfg(test)]
mod tests;
