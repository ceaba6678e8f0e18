//! The taskable MDP (LTL2Action's wrapper with the paper's specification-aware mapping `E_c`):
//! a [`World`], a task formula φ, a spec for every proposition, and the reward.
//!
//! One step: the world applies the action; `E_c(s', C)` gives the propositions σ that hold;
//! φ progresses to `prog(σ, φ)`; the reward is [`REWARD_TRUE`] when φ became `true`,
//! [`REWARD_FALSE`] when it became `false`, plus [`STEP_PENALTY`] on every step (the terminal
//! one included). The episode terminates on `true` or `false` and is truncated at the world's
//! time limit. The initial state is not progressed: σ is first evaluated after the first
//! action, as in LTL2Action.
//!
//! On [`Env::reset`] the episode's RNG (seeded by the given seed) draws, in this order, the
//! world's start pose, the task (when a curriculum supplies tasks) and the specs (when specs are
//! sampled), so a seed fixes the whole episode.

use glam::Vec2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use siams_ltl::sample::Curriculum;
use siams_ltl::{Formula, ProgressionCache, Prop, PropSet, Status, Store};
use siams_render::{OBS_HEIGHT, OBS_WIDTH, Rasterizer};
use siams_spec::{Anchor, Binding, SPEC_DIM, SpecMapping, SpecRanges, SpecRegion, SymbolSpec};

use crate::Scenario;
use crate::next::next_symbol;
use crate::world::{Target, World, symbol_index};
use crate::{Action, DType, EnvError, Space};

/// The reward when the task formula progresses to `true`.
pub const REWARD_TRUE: f32 = 1.0;
/// The reward when the task formula progresses to `false`.
pub const REWARD_FALSE: f32 = -1.0;
/// The reward added on every step (paper, training settings).
pub const STEP_PENALTY: f32 = -0.01;
/// The length of one `pixels` observation: 60 rows × 80 columns × RGB.
pub const PIXELS_LEN: usize = (OBS_WIDTH * OBS_HEIGHT * 3) as usize;

/// Which observation an environment produces.
///
/// Neither holds anything derived from a mapping specification or from the task: the spec
/// reaches a policy only through its spec encoder, so that comparing methods measures how well
/// each uses the spec. (The arm's camera looks at the next target object, as the paper's
/// does; that is the object, not where its spec puts the detectable sphere.)
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ObsMode {
    /// The agent's 80×60 RGB8 camera image (the paper's observation), row-major, top row first.
    Pixels,
    /// The full state of the world as numbers (each world's `write_state`): the agent's pose
    /// and every landmark, in view of the camera or not; nothing of a spec or the task.
    State,
}

impl ObsMode {
    /// Every observation mode: `state` first (the fast one), then the paper's `pixels`.
    pub const ALL: [ObsMode; 2] = [ObsMode::State, ObsMode::Pixels];
}

/// Why the `features` observation is refused wherever it is named.
pub const FEATURES_REMOVED: &str = "the `features` observation was removed: it held the next \
     symbol's detectable area (bearing, distance, inside flag, heading), which gives the \
     mapping specification away to every method; use `state` (the full state of the world, \
     no spec or task) or `pixels`";

impl std::str::FromStr for ObsMode {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "pixels" => Ok(ObsMode::Pixels),
            "state" => Ok(ObsMode::State),
            "features" => Err(FEATURES_REMOVED.to_owned()),
            other => Err(format!(
                "unknown observation `{other}` (expected pixels or state)"
            )),
        }
    }
}

impl<'de> Deserialize<'de> for ObsMode {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

/// An observation, borrowed from the environment that produced it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Obs<'a> {
    /// A camera image, [`PIXELS_LEN`] bytes.
    Pixels(&'a [u8]),
    /// A state vector.
    State(&'a [f32]),
}

/// What happened in a step, besides the observation and reward.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// The propositions `E_c(s', C)` made true this step.
    pub symbols: PropSet,
    /// The task formula after progression.
    pub formula: Formula,
    /// Whether it is true, false or pending.
    pub status: Status,
    /// The episode's return so far (this step included).
    pub episode_return: f32,
    /// The episode's length so far (this step included).
    pub episode_length: u32,
}

/// The result of one step, gymnasium's five-tuple.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step<'a> {
    /// The observation after the step.
    pub obs: Obs<'a>,
    /// The step's reward.
    pub reward: f32,
    /// The task formula became true or false.
    pub terminated: bool,
    /// The time limit was reached first.
    pub truncated: bool,
    /// Everything else.
    pub info: StepInfo,
}

/// A gymnasium-style environment.
pub trait Env {
    /// The observations' space.
    fn observation_space(&self) -> Space;
    /// The actions' space.
    fn action_space(&self) -> Space;
    /// Starts a new episode whose randomness all comes from `seed`.
    fn reset(&mut self, seed: u64) -> Obs<'_>;
    /// Takes one step. An invalid action, or a step after the episode ended, is an error and
    /// changes nothing.
    fn step(&mut self, action: &Action) -> Result<Step<'_>, EnvError>;
}

/// Where each episode's task comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskSource {
    /// Always this formula.
    Fixed(Formula),
    /// Drawn uniformly among the scenario's curriculum tasks at or below `level`.
    Curriculum {
        /// The curriculum level (number of symbols), clamped to the scenario's levels.
        level: usize,
    },
}

/// A [`World`] made taskable: formula, specs, progression, reward, observations.
pub struct TaskEnv {
    world: Box<dyn World>,
    scenario: Scenario,
    store: Store,
    cache: ProgressionCache,
    props: Vec<Prop>,
    mapping: SpecMapping,
    ranges: SpecRanges,
    sample_specs: bool,
    region: SpecRegion,
    curriculum: Curriculum,
    source: TaskSource,
    action_space: Space,
    obs_mode: ObsMode,
    rasterizer: Rasterizer,
    pixels: Vec<u8>,
    state: Vec<f32>,
    max_steps: u32,
    task: Formula,
    formula: Formula,
    next: Option<usize>,
    target: Option<Target>,
    symbols: PropSet,
    steps: u32,
    episode_return: f32,
    done: bool,
}

impl TaskEnv {
    /// `scenario`'s world joined to its propositions, each with the world's default spec, the
    /// curriculum at level 1 as the task source, and specs fixed (see
    /// [`TaskEnv::set_spec_sampling`]). Call [`Env::reset`] before stepping.
    pub fn new(scenario: Scenario, obs_mode: ObsMode) -> Result<Self, EnvError> {
        let world = scenario.world();
        let mut store = Store::new();
        let symbols = scenario.symbols();
        let mut props = Vec::with_capacity(symbols.len());
        for entry in &symbols {
            let prop = store
                .prop(&entry.proposition)
                .map_err(|e| EnvError::Formula(e.to_string()))?;
            props.push(prop);
        }
        let ranges = SpecRanges::default();
        let mut bindings = Vec::with_capacity(props.len());
        for (entry, &prop) in symbols.iter().zip(&props) {
            let index = symbol_index(world.as_ref(), entry.symbol)?;
            bindings.push(Binding {
                prop,
                anchor: world.anchor(index),
                spec: world.default_spec(index),
            });
        }
        let mapping = SpecMapping::new(bindings, &ranges).map_err(|source| EnvError::Spec {
            proposition: scenario.name().to_owned(),
            source,
        })?;
        let curriculum = scenario
            .curriculum(&mut store)
            .map_err(|e| EnvError::Formula(e.to_string()))?;
        let task = curriculum
            .tasks(1)
            .first()
            .map_or(store.tt(), |task| task.formula);
        let state_len = world.state_len();
        let mut env = TaskEnv {
            action_space: world.action_space(),
            max_steps: world.max_steps(),
            world,
            scenario,
            store,
            cache: ProgressionCache::new(),
            props,
            mapping,
            ranges,
            sample_specs: false,
            region: SpecRegion::All,
            curriculum,
            source: TaskSource::Curriculum { level: 1 },
            obs_mode,
            rasterizer: Rasterizer::new(OBS_WIDTH, OBS_HEIGHT),
            pixels: vec![0; PIXELS_LEN],
            state: vec![0.0; state_len],
            task,
            formula: task,
            next: None,
            target: None,
            symbols: PropSet::EMPTY,
            steps: 0,
            episode_return: 0.0,
            done: true,
        };
        env.update_next();
        env.observe();
        Ok(env)
    }

    /// Sets the task of the following episodes to `text` (Spot syntax or LTL2Action's prefix
    /// form, as [`Store::parse_any`] reads them). A formula that does not parse or names a
    /// proposition the scenario lacks is an error and changes nothing.
    pub fn set_formula(&mut self, text: &str) -> Result<Formula, EnvError> {
        // Parse into a scratch store first, so bad names never reach the real one.
        let mut scratch = Store::new();
        let parsed = scratch.parse_any(text)?;
        for prop in scratch.props_of(parsed).iter() {
            let name = scratch.prop_name(prop);
            if self
                .store
                .lookup_prop(name)
                .is_none_or(|p| !self.props.contains(&p))
            {
                return Err(self.unknown_proposition(name));
            }
        }
        let formula = self.store.parse_any(text)?;
        self.source = TaskSource::Fixed(formula);
        Ok(formula)
    }

    /// Sets where the following episodes' tasks come from. A fixed formula must have been made
    /// by this environment's store (e.g. by [`TaskEnv::set_formula`] or a curriculum task).
    pub fn set_task_source(&mut self, source: TaskSource) {
        self.source = source;
    }

    /// Where the following episodes' tasks come from.
    pub fn task_source(&self) -> TaskSource {
        self.source
    }

    /// Whether each reset draws every spec uniformly from the ranges (training) or keeps the
    /// current ones (play, evaluation with given specs).
    pub fn set_spec_sampling(&mut self, sample: bool) {
        self.sample_specs = sample;
    }

    /// Where sampled specs are drawn (everywhere by default; outside a held-out region in
    /// training, inside it when evaluating generalisation). Current specs are kept.
    pub fn set_spec_region(&mut self, region: SpecRegion) -> Result<(), EnvError> {
        if let SpecRegion::Outside(h) | SpecRegion::Inside(h) = &region {
            h.validate(&self.ranges).map_err(|source| EnvError::Spec {
                proposition: "holdout".to_owned(),
                source,
            })?;
        }
        self.region = region;
        Ok(())
    }

    /// The region sampled specs are drawn from.
    pub fn spec_region(&self) -> SpecRegion {
        self.region
    }

    /// Replaces the spec ranges specs are validated against and sampled from. Current specs
    /// outside the new ranges are an error, and nothing changes.
    pub fn set_ranges(&mut self, ranges: SpecRanges) -> Result<(), EnvError> {
        for binding in self.mapping.bindings() {
            binding
                .spec
                .validate(&ranges)
                .map_err(|source| EnvError::Spec {
                    proposition: self.store.prop_name(binding.prop).to_owned(),
                    source,
                })?;
        }
        self.ranges = ranges;
        Ok(())
    }

    /// Sets the spec of `proposition`, taking effect at once (the page drags areas while the
    /// agent acts). An unknown proposition or an invalid spec is an error and changes nothing.
    pub fn set_spec(&mut self, proposition: &str, spec: SymbolSpec) -> Result<(), EnvError> {
        let prop = self.scenario_prop(proposition)?;
        self.mapping
            .set_spec(prop, spec, &self.ranges)
            .map_err(|source| EnvError::Spec {
                proposition: proposition.to_owned(),
                source,
            })?;
        self.update_target();
        self.observe();
        Ok(())
    }

    /// The spec of `proposition`.
    pub fn spec(&self, proposition: &str) -> Result<SymbolSpec, EnvError> {
        let prop = self.scenario_prop(proposition)?;
        self.mapping
            .binding(prop)
            .map(|b| b.spec)
            .ok_or_else(|| self.unknown_proposition(proposition))
    }

    /// The spec ranges in use.
    pub fn ranges(&self) -> &SpecRanges {
        &self.ranges
    }

    /// Every proposition's binding (anchor and spec), in scenario order.
    pub fn bindings(&self) -> &[Binding] {
        self.mapping.bindings()
    }

    /// The world.
    pub fn world(&self) -> &dyn World {
        self.world.as_ref()
    }

    /// The scenario.
    pub fn scenario(&self) -> Scenario {
        self.scenario
    }

    /// The store the formulas live in.
    pub fn store(&self) -> &Store {
        &self.store
    }

    /// The store, mutably (to parse or build formulas for [`TaskSource::Fixed`]).
    pub fn store_mut(&mut self) -> &mut Store {
        &mut self.store
    }

    /// The scenario's curriculum, built in this environment's store.
    pub fn curriculum(&self) -> &Curriculum {
        &self.curriculum
    }

    /// The scenario's propositions, in scenario order.
    pub fn propositions(&self) -> &[Prop] {
        &self.props
    }

    /// The current episode's task, as it was at reset.
    pub fn task(&self) -> Formula {
        self.task
    }

    /// The task formula as progressed so far.
    pub fn formula(&self) -> Formula {
        self.formula
    }

    /// The index (into [`TaskEnv::propositions`]) of the next symbol (see [`crate::next`]).
    pub fn next_symbol(&self) -> Option<usize> {
        self.next
    }

    /// Where the next symbol is satisfied, if there is one.
    pub fn target(&self) -> Option<Target> {
        self.target
    }

    /// The next symbol's spec as the spec encoder reads it (zeros without a next symbol).
    pub fn next_spec_vector(&self) -> [f32; SPEC_DIM] {
        self.next
            .and_then(|i| self.mapping.binding(self.props[i]))
            .map_or([0.0; SPEC_DIM], |b| b.spec.to_vector(&self.ranges))
    }

    /// The propositions that held at the last step.
    pub fn symbols(&self) -> PropSet {
        self.symbols
    }

    /// Steps taken in this episode.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// The episode's return so far.
    pub fn episode_return(&self) -> f32 {
        self.episode_return
    }

    /// Whether the episode has ended (call [`Env::reset`]).
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The episode's time limit.
    pub fn max_steps(&self) -> u32 {
        self.max_steps
    }

    /// The observation mode.
    pub fn obs_mode(&self) -> ObsMode {
        self.obs_mode
    }

    /// The current observation.
    pub fn observation(&self) -> Obs<'_> {
        match self.obs_mode {
            ObsMode::Pixels => Obs::Pixels(&self.pixels),
            ObsMode::State => Obs::State(&self.state),
        }
    }

    /// The agent's camera image, rendered now whatever the observation mode.
    pub fn camera_image(&mut self) -> &[u8] {
        self.render_pixels();
        &self.pixels
    }

    /// The `state` observation now, whatever the observation mode, written into `out`
    /// (resized to the world's state length).
    pub fn write_state(&self, out: &mut Vec<f32>) {
        out.resize(self.world.state_len(), 0.0);
        self.world.write_state(out);
    }

    /// The headings a value map considers at each floor point ([`World::map_headings`]).
    pub fn map_headings(&self) -> usize {
        self.world.map_headings()
    }

    /// The arrow a value map draws for `action` taken facing `heading` ([`World::map_arrow`]).
    pub fn map_arrow(&self, heading: f32, action: &Action) -> Vec2 {
        self.world.map_arrow(heading, action)
    }

    /// Runs `probe` with the agent put at floor point `at` facing `heading`, then puts it back
    /// (one pose of [`TaskEnv::with_agent_at_each`]); `None` where the agent does not fit there.
    pub fn with_agent_at<R>(
        &mut self,
        at: Vec2,
        heading: f32,
        probe: impl FnOnce(&mut TaskEnv) -> R,
    ) -> Option<R> {
        let mut probe = Some(probe);
        let mut out = None;
        self.with_agent_at_each([(at, heading)], |_, env| {
            out = probe.take().map(|p| p(env));
        });
        out
    }

    /// Runs `probe(i, env)` with the agent put at the `i`-th of `poses` (floor point and
    /// heading, see [`World::place_on_floor`]) for every pose where it fits, the rest of the
    /// world, the task, the specs and the episode as they are; then puts the agent back where it
    /// was and restores the observation, once. The value map reads the observation the policy
    /// would have at each pose this way ([`TaskEnv::camera_image`], [`TaskEnv::write_state`]);
    /// nothing else in the episode changes (its steps, the true symbols, the formula).
    pub fn with_agent_at_each(
        &mut self,
        poses: impl IntoIterator<Item = (Vec2, f32)>,
        mut probe: impl FnMut(usize, &mut TaskEnv),
    ) {
        let (home, home_heading) = self.world.floor_pose();
        let mut moved = false;
        for (i, (at, heading)) in poses.into_iter().enumerate() {
            if self.world.place_on_floor(at, heading) {
                moved = true;
                probe(i, self);
            }
        }
        if moved {
            let back = self.world.place_on_floor(home, home_heading);
            debug_assert!(back, "the agent fits where it was");
            self.observe();
        }
    }

    /// Whether a prop is one of the scenario's, by name.
    fn scenario_prop(&self, name: &str) -> Result<Prop, EnvError> {
        self.store
            .lookup_prop(name)
            .filter(|p| self.props.contains(p))
            .ok_or_else(|| self.unknown_proposition(name))
    }

    fn unknown_proposition(&self, name: &str) -> EnvError {
        EnvError::UnknownProposition {
            name: name.to_owned(),
            known: self.scenario.propositions().join(", "),
        }
    }

    fn update_next(&mut self) {
        self.next = next_symbol(&mut self.store, &mut self.cache, self.formula, &self.props);
        self.update_target();
    }

    fn update_target(&mut self) {
        self.target = self
            .next
            .and_then(|i| self.mapping.binding(self.props[i]))
            .and_then(|b| target_of(&b.anchor, &b.spec));
    }

    fn render_pixels(&mut self) {
        let camera = self.world.camera(self.target.map(|t| t.focus));
        self.rasterizer
            .render(self.world.scene(), &camera, &mut self.pixels)
            .expect("the pixel buffer has the rasterizer's size");
    }

    fn observe(&mut self) {
        match self.obs_mode {
            ObsMode::Pixels => self.render_pixels(),
            ObsMode::State => self.world.write_state(&mut self.state),
        }
    }
}

/// Where `spec`, anchored at `anchor`, is satisfied; `None` for a spec of the wrong kind.
pub fn target_of(anchor: &Anchor, spec: &SymbolSpec) -> Option<Target> {
    match (anchor, spec) {
        (Anchor::Planar(a), SymbolSpec::Area(s)) => Some(Target {
            centre: s.centre(a).extend(0.0),
            radius: s.r_d,
            heading: Some(s.required_heading(a)),
            focus: a.position.extend(0.0),
        }),
        (Anchor::Planar(a), SymbolSpec::Reach(s)) => Some(Target {
            centre: a.position.extend(0.0),
            radius: s.distance,
            heading: None,
            focus: a.position.extend(0.0),
        }),
        (Anchor::Spatial(a), SymbolSpec::Cone(s)) => Some(Target {
            centre: s.centre(a),
            radius: s.r_d,
            heading: None,
            focus: a.centre,
        }),
        _ => None,
    }
}

impl Env for TaskEnv {
    fn observation_space(&self) -> Space {
        match self.obs_mode {
            ObsMode::Pixels => Space::Box {
                low: 0.0,
                high: 255.0,
                shape: vec![OBS_HEIGHT as usize, OBS_WIDTH as usize, 3],
                dtype: DType::U8,
            },
            ObsMode::State => Space::Box {
                low: f32::NEG_INFINITY,
                high: f32::INFINITY,
                shape: vec![self.state.len()],
                dtype: DType::F32,
            },
        }
    }

    fn action_space(&self) -> Space {
        self.action_space.clone()
    }

    fn reset(&mut self, seed: u64) -> Obs<'_> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        self.world.reset(&mut rng);
        self.task = match self.source {
            TaskSource::Fixed(formula) => formula,
            TaskSource::Curriculum { level } => self.curriculum.sample(level, &mut rng).formula,
        };
        if self.sample_specs {
            for i in 0..self.props.len() {
                let prop = self.props[i];
                let Some(binding) = self.mapping.binding(prop) else {
                    continue;
                };
                let spec = self
                    .ranges
                    .sample_in(binding.spec.kind(), &self.region, &mut rng);
                // A spec drawn from the ranges is valid by construction.
                let _ = self.mapping.set_spec(prop, spec, &self.ranges);
            }
        }
        self.formula = self.task;
        self.symbols = PropSet::EMPTY;
        self.steps = 0;
        self.episode_return = 0.0;
        self.done = false;
        self.update_next();
        self.observe();
        self.observation()
    }

    fn step(&mut self, action: &Action) -> Result<Step<'_>, EnvError> {
        if self.done {
            return Err(EnvError::EpisodeOver);
        }
        self.action_space.check(action)?;
        self.world.apply(action);
        self.steps += 1;
        self.symbols = self.mapping.evaluate(&self.world.pose());
        let progressed = self
            .cache
            .progress(&mut self.store, self.formula, &self.symbols);
        let status = self.store.status(progressed);
        let outcome = match status {
            Status::True => REWARD_TRUE,
            Status::False => REWARD_FALSE,
            Status::Pending => 0.0,
        };
        let reward = outcome + STEP_PENALTY;
        let terminated = status != Status::Pending;
        let truncated = !terminated && self.steps >= self.max_steps;
        self.done = terminated || truncated;
        self.episode_return += reward;
        if progressed != self.formula {
            self.formula = progressed;
            self.update_next();
        }
        self.observe();
        Ok(Step {
            obs: self.observation(),
            reward,
            terminated,
            truncated,
            info: StepInfo {
                symbols: self.symbols,
                formula: self.formula,
                status,
                episode_return: self.episode_return,
                episode_length: self.steps,
            },
        })
    }
}
