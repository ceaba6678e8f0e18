//! The page's world view: a taskable environment ([`siams_env::TaskEnv`]) that a person drives
//! by keyboard, with detectable areas to drag and spec fields to edit.
//!
//! Everything the page draws comes from [`WorldSession::state`], one serialisable snapshot:
//! the agent, the landmarks, every proposition's detectable region with its spec, the task and
//! its progression, the last reward and the return. Keys map to actions here, not in JS, so the
//! mapping is tested natively:
//!
//! | world | key | action |
//! |---|---|---|
//! | nav | `ArrowLeft` / `ArrowRight` | turn left / right 30° (actions 0 / 1) |
//! | nav | `ArrowUp` | move forward 0.5 m (action 2) |
//! | arm | `w` / `s` | end-effector +y / −y (away from / towards the robot) |
//! | arm | `a` / `d` | −x / +x |
//! | arm | `q` / `e` | up (+z) / down (−z) |

use glam::Vec2;
use serde::Serialize;
use siams_env::{Action, Env, ObsMode, Scenario, TaskEnv, target_of};
use siams_ltl::Status;
use siams_policy::Method;
use siams_render::{OBS_HEIGHT, OBS_WIDTH};
use siams_spec::{Anchor, AreaRanges, ConeRanges, Pose, Range, SpecRanges, SymbolSpec};
use siams_train::{Agent, PolicyAbout, ValueGrid, ValueMap, now_or_never};

use crate::presentation::{
    MapColours, SpecField, area_colour, drive_keys, key_help, map_colours, spec_fields,
};
use crate::trace::{EpisodeTrace, TraceView};
use crate::{PropositionProblem, WebError};

/// How close to a disc's rim (m) a press must be to drag its radius rather than its centre.
pub const RIM_GRAB: f32 = 0.2;

/// Wider spec ranges for exploring by hand (the "paper ranges" switch off): letters anywhere in
/// front of the wall and discs of any useful size, cones of any size around the objects.
pub fn explore_ranges() -> SpecRanges {
    SpecRanges {
        area: AreaRanges {
            d: Range { min: 0.5, max: 6.0 },
            theta_deg: Range {
                min: -85.0,
                max: 85.0,
            },
            r_d: Range { min: 0.3, max: 2.5 },
        },
        cone: ConeRanges {
            d: Range {
                min: 0.05,
                max: 0.8,
            },
            r_c: Range { min: 0.0, max: 0.4 },
            theta_deg: Range {
                min: -180.0,
                max: 180.0,
            },
            r_d: Range {
                min: 0.05,
                max: 0.3,
            },
        },
        ..SpecRanges::default()
    }
}

/// One environment as the page plays it.
pub struct WorldSession {
    env: TaskEnv,
    seed: u64,
    paper_ranges: bool,
    last_reward: Option<f32>,
    rgba: Vec<u8>,
    /// The trained policy that drives the agent on request ([`WorldSession::policy_step`]).
    agent: Option<Agent>,
    /// The episode's timing diagram.
    trace: EpisodeTrace,
}

/// One proposition's detectable region, as the map draws it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AreaState {
    /// The proposition.
    pub proposition: String,
    /// The environment symbol it is evaluated as.
    pub symbol: String,
    /// Its spec.
    pub spec: SymbolSpec,
    /// The region's centre: `[x, y]` for planar specs, `[x, y, z]` for cones.
    pub centre: Vec<f32>,
    /// The region's radius.
    pub radius: f32,
    /// The heading the agent must face there (degrees), if any.
    pub heading_deg: Option<f32>,
    /// The anchor: `[x, y]` (or `[x, y, z]`) of the letter, box or object.
    pub anchor: Vec<f32>,
    /// The anchor's normal (planar) or axis (spatial).
    pub anchor_direction: Vec<f32>,
    /// Whether this is the next symbol's region.
    pub is_next: bool,
    /// Whether the proposition held at the last step.
    pub holds: bool,
    /// The colour it is drawn in (`#rrggbb`, the top view's).
    pub colour: String,
    /// Its spec's fields as the spec table shows them.
    pub fields: Vec<SpecField>,
}

/// Everything the world view shows.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorldState {
    /// The world: `nav` or `arm`.
    pub env: &'static str,
    /// The scenario: `nav1`, `nav2` or `arm`.
    pub scenario: Scenario,
    /// The episode's seed.
    pub seed: u64,
    /// Steps taken in this episode.
    pub steps: u32,
    /// The time limit.
    pub max_steps: u32,
    /// The last step's reward (`null` before the first step).
    pub reward: Option<f32>,
    /// The episode's return so far.
    pub episode_return: f32,
    /// Whether the episode has ended.
    pub done: bool,
    /// `pending`, `true` (accomplished) or `false` (violated).
    pub status: Status,
    /// The episode's task, as it was at reset.
    pub task: String,
    /// The task as progressed so far.
    pub formula: String,
    /// The propositions that held at the last step.
    pub symbols: Vec<String>,
    /// The next symbol's proposition, if any.
    pub next: Option<String>,
    /// The agent: `[x, y]` and a heading for nav, `[x, y, z]` for the arm's end-effector.
    pub agent: Vec<f32>,
    /// The agent's heading in degrees (nav only).
    pub heading_deg: Option<f32>,
    /// The map's world rectangle: `[min_x, min_y, max_x, max_y]`.
    pub bounds: [f32; 4],
    /// The landmarks to draw.
    pub landmarks: Vec<siams_env::Landmark>,
    /// Every proposition's detectable region.
    pub areas: Vec<AreaState>,
    /// The episode's timing diagram (the task's subformulas over the latest steps).
    pub trace: TraceView,
    /// The keys that drive this world, in words.
    pub key_help: String,
    /// The room's agent radius (m), which the map draws; `null` for the arm.
    pub agent_radius: Option<f32>,
    /// The map's colours.
    pub colours: MapColours,
    /// The camera image's size: `[width, height]` (the observation's).
    pub camera_size: [u32; 2],
    /// The spec ranges in force.
    pub ranges: SpecRanges,
    /// Whether those are the paper's ranges.
    pub paper_ranges: bool,
}

/// A value map for the page's overlay: the map, and each cell's CSS colour (`null` where it
/// has no value), the same ramp as `siams value-map`'s figure.
#[derive(Clone, Debug, Serialize)]
pub struct ValueOverlay {
    /// The map.
    #[serde(flatten)]
    pub map: ValueMap,
    /// Each cell's colour, as the cells are ordered.
    pub colours: Vec<Option<String>>,
}

/// The policy a [`WorldSession`] drives the agent with.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PolicyInfo {
    /// The task-conditioning method it was trained with.
    pub method: Method,
    /// The observations it reads.
    pub obs: ObsMode,
    /// The curriculum scenario it was trained on.
    pub scenario: Scenario,
    /// The run's seed.
    pub seed: u64,
    /// Where it comes from and how it did (evaluations only in a policy file).
    pub about: PolicyAbout,
}

/// The result of one key press or step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepReport {
    /// The action taken.
    pub action: Action,
    /// The state after it.
    pub state: WorldState,
}

impl WorldSession {
    /// The world of `scenario` (`nav1`, `nav2` or `arm`) with its propositions, reset with
    /// seed 0; an unknown name is an error.
    pub fn new(scenario: &str) -> Result<Self, WebError> {
        let scenario: Scenario = scenario.parse()?;
        let env = TaskEnv::new(scenario, ObsMode::Pixels)?;
        let trace = EpisodeTrace::new(env.store(), env.task());
        let mut session = WorldSession {
            env,
            seed: 0,
            paper_ranges: true,
            last_reward: None,
            rgba: vec![255; (OBS_WIDTH * OBS_HEIGHT * 4) as usize],
            agent: None,
            trace,
        };
        session.reset(0);
        Ok(session)
    }

    /// The environment.
    pub fn env(&self) -> &TaskEnv {
        &self.env
    }

    /// The first of `preferred` and the page's scenarios whose propositions include every
    /// proposition `text` names (`None` when the text does not parse or no scenario fits).
    pub fn scenario_for(text: &str, preferred: &str) -> Option<&'static str> {
        let mut store = siams_ltl::Store::new();
        let formula = store.parse(text).ok()?;
        let names: Vec<String> = store
            .props_of(formula)
            .iter()
            .map(|p| store.prop_name(p).to_owned())
            .collect();
        let fits = |s: &Scenario| {
            let props = s.propositions();
            names.iter().all(|n| props.contains(n))
        };
        let preferred = Scenario::ALL.into_iter().find(|s| s.name() == preferred);
        preferred
            .into_iter()
            .chain(Scenario::ALL)
            .find(fits)
            .map(Scenario::name)
    }

    /// Sets the task to `text` and restarts the episode with the current seed. A formula that
    /// does not parse or names a proposition this scenario lacks is an error; nothing changes.
    pub fn set_formula(&mut self, text: &str) -> Result<WorldState, WebError> {
        self.env.set_formula(text)?;
        Ok(self.reset(self.seed))
    }

    /// Restarts the episode with `seed` (the start pose).
    pub fn reset(&mut self, seed: u64) -> WorldState {
        self.seed = seed;
        self.last_reward = None;
        self.env.reset(seed);
        self.trace = EpisodeTrace::new(self.env.store(), self.env.task());
        self.state()
    }

    /// The action a key stands for in this world ([`crate::presentation::drive_keys`]), if
    /// any; letters in either case.
    pub fn action_for_key(&self, key: &str) -> Option<Action> {
        drive_keys(self.env.scenario().world_name())
            .iter()
            .find(|k| k.key == key || (k.key.len() == 1 && k.key.eq_ignore_ascii_case(key)))
            .map(|k| k.action)
    }

    /// Takes one step with `action`. A bad action, or a step after the episode ended, is an
    /// error and changes nothing.
    pub fn step(&mut self, action: Action) -> Result<StepReport, WebError> {
        let step = self.env.step(&action)?;
        self.last_reward = Some(step.reward);
        self.trace.push(self.env.store(), &self.env.symbols());
        Ok(StepReport {
            action,
            state: self.state(),
        })
    }

    /// Takes the step `key` stands for; a key that stands for nothing is an error.
    pub fn key(&mut self, key: &str) -> Result<StepReport, WebError> {
        let action = self
            .action_for_key(key)
            .ok_or_else(|| WebError::NoSuchKey {
                key: key.to_owned(),
                world: self.env.scenario().world_name(),
            })?;
        self.step(action)
    }

    /// Takes the scripted controller's step towards the next symbol's region ("autopilot");
    /// an error when there is no next symbol.
    pub fn autopilot(&mut self) -> Result<StepReport, WebError> {
        let target = self.env.target().ok_or(WebError::NoNextSymbol)?;
        let action = self.env.world().scripted_action(&target);
        self.step(action)
    }

    /// Loads the policy of a checkpoint or policy file to drive the agent (sampled actions
    /// follow `seed`). A file that does not read, or whose policy was trained on another world
    /// or scenario, is an error, and the previous policy stays.
    pub fn set_policy(&mut self, checkpoint: &[u8], seed: u64) -> Result<PolicyInfo, WebError> {
        let agent = Agent::from_bytes(checkpoint, seed)?;
        agent.check(&self.env)?;
        let c = agent.config();
        let info = PolicyInfo {
            method: c.method,
            obs: c.obs,
            scenario: c.scenario,
            seed: c.seed,
            about: agent.about().clone(),
        };
        let greedy = self.agent.as_ref().is_some_and(Agent::greedy);
        self.agent = Some(agent);
        self.set_policy_greedy(greedy);
        Ok(info)
    }

    /// Whether the policy takes its most likely action instead of sampling one.
    pub fn set_policy_greedy(&mut self, greedy: bool) {
        if let Some(agent) = &mut self.agent {
            agent.set_greedy(greedy);
        }
    }

    /// Takes the loaded policy's step on the current formula and specs; an error when no
    /// policy is loaded or the episode is over.
    pub fn policy_step(&mut self) -> Result<StepReport, WebError> {
        let agent = self.agent.as_mut().ok_or(WebError::NoPolicy)?;
        let action = now_or_never(agent.act(&mut self.env)).ok_or(WebError::NotAtOnce)??;
        self.step(action)
    }

    /// The loaded policy's value map of the world now — its task as progressed, its specs —
    /// over `cells` × `cells` ([`Agent::value_map`], what `siams value-map` draws), with each
    /// cell's colour on the value ramp; an error when no policy is loaded or `cells` is out of
    /// range. The episode is left as it was.
    pub fn value_map(&mut self, cells: usize) -> Result<ValueOverlay, WebError> {
        let agent = self.agent.as_mut().ok_or(WebError::NoPolicy)?;
        let map = now_or_never(agent.value_map(&mut self.env, ValueGrid::square(cells)))
            .ok_or(WebError::NotAtOnce)??;
        let colours = map
            .cells
            .iter()
            .map(|c| {
                let (value, lo, hi) = (c.value?, map.lowest?, map.highest?);
                siams_report::value_colour(value.into(), lo.into(), hi.into())
                    .ok()
                    .map(|rgb| rgb.hex())
            })
            .collect();
        Ok(ValueOverlay { map, colours })
    }

    /// Sets `proposition`'s spec (from the fields or a drag); an invalid spec is an error naming
    /// the field, and nothing changes.
    pub fn set_spec(
        &mut self,
        proposition: &str,
        spec: SymbolSpec,
    ) -> Result<WorldState, WebError> {
        self.env.set_spec(proposition, spec)?;
        Ok(self.state())
    }

    /// Moves a navigation disc's centre to the floor point `(x, y)`: `(d, θ)` from the anchor,
    /// clamped to the ranges (`r_d` kept). An error for cone or reach specs.
    pub fn drag_area(&mut self, proposition: &str, x: f32, y: f32) -> Result<WorldState, WebError> {
        let (anchor, area) = self.planar_area(proposition)?;
        let v = Vec2::new(x, y) - anchor.position;
        if !v.is_finite() {
            return Err(WebError::NotAFinitePoint);
        }
        let theta = libm::atan2f(anchor.normal.perp_dot(v), anchor.normal.dot(v));
        let dragged = SymbolSpec::Area(siams_spec::AreaSpec {
            d: v.length(),
            theta_deg: theta.to_degrees(),
            r_d: area.r_d,
        });
        let clamped = self.env.ranges().clamp(&dragged);
        self.set_spec(proposition, clamped)
    }

    /// Moves a navigation disc's rim through the floor point `(x, y)`: `r_d` becomes its
    /// distance from the disc's centre, clamped to the ranges (with the paper's ranges `r_d` is
    /// fixed at 1).
    pub fn drag_rim(&mut self, proposition: &str, x: f32, y: f32) -> Result<WorldState, WebError> {
        let (anchor, area) = self.planar_area(proposition)?;
        let r_d = area.centre(&anchor).distance(Vec2::new(x, y));
        if !r_d.is_finite() {
            return Err(WebError::NotAFinitePoint);
        }
        let dragged = SymbolSpec::Area(siams_spec::AreaSpec { r_d, ..area });
        let clamped = self.env.ranges().clamp(&dragged);
        self.set_spec(proposition, clamped)
    }

    /// What a press at the floor point `(x, y)` grabs: the proposition whose disc rim (within
    /// [`RIM_GRAB`]) or inside is there, preferring rims, then the nearest centre. Only area
    /// specs can be dragged.
    pub fn grab(&self, x: f32, y: f32) -> Option<(String, bool)> {
        let point = Vec2::new(x, y);
        let mut best: Option<(f32, String, bool)> = None;
        for binding in self.env.bindings() {
            let (Anchor::Planar(anchor), SymbolSpec::Area(area)) = (&binding.anchor, &binding.spec)
            else {
                continue;
            };
            let distance = area.centre(anchor).distance(point);
            let on_rim = (distance - area.r_d).abs() <= RIM_GRAB;
            if !(on_rim || distance <= area.r_d) {
                continue;
            }
            let score = if on_rim { -1.0 } else { distance };
            if best.as_ref().is_none_or(|(s, _, _)| score < *s) {
                let name = self.env.store().prop_name(binding.prop).to_owned();
                best = Some((score, name, on_rim));
            }
        }
        best.map(|(_, name, rim)| (name, rim))
    }

    /// Switches between the paper's spec ranges and [`explore_ranges`]. Going back to the
    /// paper's clamps every spec into them first.
    pub fn set_paper_ranges(&mut self, paper: bool) -> Result<WorldState, WebError> {
        if paper {
            let ranges = SpecRanges::default();
            let clamped: Vec<(String, SymbolSpec)> = self
                .env
                .bindings()
                .iter()
                .map(|b| {
                    let name = self.env.store().prop_name(b.prop).to_owned();
                    (name, ranges.clamp(&b.spec))
                })
                .collect();
            for (name, spec) in clamped {
                self.env.set_spec(&name, spec)?;
            }
            self.env.set_ranges(ranges)?;
        } else {
            self.env.set_ranges(explore_ranges())?;
        }
        self.paper_ranges = paper;
        Ok(self.state())
    }

    /// The agent's 80×60 camera image as RGBA (for a canvas `ImageData`).
    pub fn camera_rgba(&mut self) -> &[u8] {
        let rgb = self.env.camera_image();
        for (out, px) in self.rgba.chunks_exact_mut(4).zip(rgb.chunks_exact(3)) {
            out[..3].copy_from_slice(px);
        }
        &self.rgba
    }

    /// FNV-1a 64 of the camera image's RGB bytes, as 16 hex digits (the page's determinism
    /// check compares it with the native value).
    pub fn camera_checksum(&mut self) -> String {
        format!("{:016x}", siams_render::checksum(self.env.camera_image()))
    }

    /// Everything the world view shows now.
    pub fn state(&self) -> WorldState {
        let env = &self.env;
        let store = env.store();
        let world = env.world();
        let next = env.next_symbol().map(|i| env.propositions()[i]);
        let symbols = env.symbols();
        let areas = env
            .bindings()
            .iter()
            .zip(env.scenario().symbols())
            .enumerate()
            .filter_map(|(index, (b, entry))| {
                let target = target_of(&b.anchor, &b.spec)?;
                let (anchor, anchor_direction, planar) = match &b.anchor {
                    Anchor::Planar(a) => (
                        a.position.to_array().to_vec(),
                        a.normal.to_array().to_vec(),
                        true,
                    ),
                    Anchor::Spatial(a) => (
                        a.centre.to_array().to_vec(),
                        a.axis.to_array().to_vec(),
                        false,
                    ),
                };
                let centre = if planar {
                    target.centre.truncate().to_array().to_vec()
                } else {
                    target.centre.to_array().to_vec()
                };
                Some(AreaState {
                    proposition: store.prop_name(b.prop).to_owned(),
                    symbol: entry.symbol.to_owned(),
                    spec: b.spec,
                    centre,
                    radius: target.radius,
                    heading_deg: target.heading.map(f32::to_degrees),
                    anchor,
                    anchor_direction,
                    is_next: next == Some(b.prop),
                    holds: symbols.contains(b.prop),
                    colour: area_colour(index),
                    fields: spec_fields(b.spec.kind()),
                })
            })
            .collect();
        let (agent, heading_deg) = match world.pose() {
            Pose::Planar { position, heading } => {
                (position.to_array().to_vec(), Some(heading.to_degrees()))
            }
            Pose::Spatial { position } => (position.to_array().to_vec(), None),
        };
        let view = world.top_view();
        WorldState {
            env: env.scenario().world_name(),
            scenario: env.scenario(),
            seed: self.seed,
            steps: env.steps(),
            max_steps: env.max_steps(),
            reward: self.last_reward,
            episode_return: env.episode_return(),
            done: env.is_done(),
            status: store.status(env.formula()),
            task: store.display(env.task()).to_string(),
            formula: store.display(env.formula()).to_string(),
            symbols: symbols
                .iter()
                .map(|p| store.prop_name(p).to_owned())
                .collect(),
            next: next.map(|p| store.prop_name(p).to_owned()),
            agent,
            heading_deg,
            bounds: [view.min.x, view.min.y, view.max.x, view.max.y],
            landmarks: world.landmarks(),
            areas,
            trace: self.trace.view(),
            key_help: key_help(env.scenario().world_name()),
            agent_radius: (env.scenario().world_name() == "nav")
                .then_some(siams_env::nav::AGENT_RADIUS),
            colours: map_colours(env.scenario().world_name()),
            camera_size: [OBS_WIDTH, OBS_HEIGHT],
            ranges: *env.ranges(),
            paper_ranges: self.paper_ranges,
        }
    }

    fn planar_area(
        &self,
        proposition: &str,
    ) -> Result<(siams_spec::PlanarAnchor, siams_spec::AreaSpec), WebError> {
        let problem = |problem| WebError::Proposition {
            proposition: proposition.to_owned(),
            problem,
        };
        let prop = self
            .env
            .store()
            .lookup_prop(proposition)
            .filter(|p| self.env.propositions().contains(p))
            .ok_or_else(|| problem(PropositionProblem::NotInScenario))?;
        let binding = self
            .env
            .bindings()
            .iter()
            .find(|b| b.prop == prop)
            .ok_or_else(|| problem(PropositionProblem::NoSpec))?;
        match (&binding.anchor, &binding.spec) {
            (Anchor::Planar(anchor), SymbolSpec::Area(area)) => Ok((*anchor, *area)),
            _ => Err(problem(PropositionProblem::NotDraggable)),
        }
    }
}
