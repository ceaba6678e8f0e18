//! siams-web — the wasm-bindgen API of the siams page.
//!
//! It owns what the page calls: formula analysis for the LTL playground ([`analyze`]: canonical
//! form, prefix form, co-safety verdict, size, propositions and a capped display tree), the
//! progression playground ([`Session`], wrapped for JS as [`Playground`]), the world view
//! ([`WorldSession`], wrapped as [`WorldView`], which a trained policy can drive), the training
//! panel's run ([`TrainSession`]; the worker's wasm API is `worker::Training`, wasm only, with
//! burn's WebGPU backend behind the `webgpu` feature), and the panic hook that shows a Rust
//! panic in the page's error banner instead of losing it.
//!
//! All logic is plain Rust, tested natively (`cargo test -p siams-web`); the `#[wasm_bindgen]`
//! items are thin wrappers that turn results into JS values with `serde-wasm-bindgen` (JSON
//! shapes: objects, arrays, `null`). Every result has an `ok` field: `{ok: true, …}` or
//! `{ok: false, error: {message, start, end, start_utf16, end_utf16, column}}`.
//!
//! ```
//! use siams_web::{analyze, Session};
//! use siams_ltl::Status;
//!
//! let a = analyze("F(read_meter & F check_rust_valve)").ok().unwrap();
//! assert_eq!(
//!     a.report.prefix.as_deref(),
//!     Some(r#"["eventually", ["and", "read_meter", ["eventually", "check_rust_valve"]]]"#)
//! );
//! assert_eq!(a.report.propositions, ["read_meter", "check_rust_valve"]);
//!
//! let mut s = Session::new();
//! s.set_formula("!check_letter_left U reach_bluebox");
//! let r = s.step(&["check_letter_left"]).ok().unwrap();
//! assert_eq!(r.status, Status::False);
//! assert!(s.step(&["reach_bluebox"]).err().is_some()); // decided: an error, not a panic
//! ```

pub mod analysis;
pub mod automaton;
pub mod embedding;
mod error;
pub mod playground;
pub mod presentation;
#[cfg(target_arch = "wasm32")]
pub mod shards;
pub mod trace;
pub mod train;
pub mod train_form;
pub mod view3d;
#[cfg(target_arch = "wasm32")]
pub mod worker;
pub mod world;

pub use analysis::{Analysis, Failure, MAX_TREE_NODES, NodeKind, Outcome, TreeNode, analyze};
pub use embedding::{EmbedFigure, EmbedProgress, EmbedSession};
pub use error::{PropositionProblem, WebError};
pub use playground::{HistoryEntry, Session, StepResult};
pub use train::{Backend, Heatmap, Progress, SessionInfo, TrainSession};
pub use world::{PolicyInfo, WorldSession, WorldState};

use serde::Serialize;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

/// The name of the page's global function that shows a panic message (see `index.html`).
pub const PANIC_REPORTER: &str = "siamsReportPanic";

/// Serializes `value` for JS (plain objects and arrays, `null` for `None`).
pub(crate) fn to_js<T: Serialize>(value: &T) -> JsValue {
    let serializer = serde_wasm_bindgen::Serializer::json_compatible();
    match value.serialize(&serializer) {
        Ok(v) => v,
        Err(e) => Failure::message(format!(
            "internal error: could not pass a result to JS: {e}"
        ))
        .serialize(&serializer)
        .unwrap_or(JsValue::NULL),
    }
}

/// Hands `message` to the page's `window.siamsReportPanic`, or to `console.error` when the page
/// has none (or it throws).
fn report_panic(message: &str) {
    let reporter = js_sys::Reflect::get(&js_sys::global(), &JsValue::from_str(PANIC_REPORTER))
        .ok()
        .and_then(|f| f.dyn_into::<js_sys::Function>().ok());
    let shown = reporter
        .map(|f| f.call1(&JsValue::NULL, &JsValue::from_str(message)).is_ok())
        .unwrap_or(false);
    if !shown {
        web_sys::console::error_1(&JsValue::from_str(&format!("siams panicked: {message}")));
    }
}

#[cfg(target_family = "wasm")]
unsafe extern "C" {
    /// The static constructors (the `inventory` registrations of burn's GPU runtime), which
    /// wasm-ld synthesises.
    fn __wasm_call_ctors();
}

/// Runs when the module is instantiated: runs the static constructors once and installs the
/// panic hook.
///
/// Calling `__wasm_call_ctors` here matters for speed: a module whose exports never call it is
/// linked "command-style", and wasm-ld then wraps *every* export (each JS → wasm call, down to
/// wasm-bindgen's own table helpers) in a call of all the constructors — with burn's WebGPU
/// backend in the build that made a formula analysis take seconds.
#[wasm_bindgen(start)]
pub fn start() {
    // SAFETY: the constructors are wasm-ld's, run once at instantiation before any other call
    // into the module; the registrations they make are idempotent.
    #[cfg(target_family = "wasm")]
    unsafe {
        __wasm_call_ctors();
    }
    std::panic::set_hook(Box::new(|info| report_panic(&info.to_string())));
}

/// Panics with `message`: lets the browser tests (and a curious person) check that a Rust panic
/// reaches the page's error banner.
#[wasm_bindgen]
pub fn debug_panic(message: &str) {
    panic!("{message}");
}

/// The size of this instance's linear memory in bytes (0 off wasm). The page and the training
/// worker each have their own instance; the long-session browser test watches both.
#[wasm_bindgen]
pub fn memory_bytes() -> f64 {
    #[cfg(target_arch = "wasm32")]
    let pages = core::arch::wasm32::memory_size(0);
    #[cfg(not(target_arch = "wasm32"))]
    let pages = 0;
    (pages * 65_536) as f64
}

/// The training form's defaults for the scenario `scenario` (`nav1`, `nav2`, `arm`): `{ok: true,
/// config}` with the TrainConfig a run started from an unchanged form gets
/// ([`train::form_defaults`]), or `{ok: false, error}` for an unknown scenario.
#[wasm_bindgen]
pub fn train_form_defaults(scenario: &str) -> JsValue {
    /// `config`, the field the page reads.
    #[derive(Serialize)]
    struct Defaults {
        config: siams_train::TrainConfig,
    }
    result_js(train::form_defaults(scenario).map(|config| Defaults { config }))
}

/// The training form's fields: `[{control, path, value: {kind: "whole" | "real" | "choice",
/// options?: [{value, label}]}, optional, scenario}]` ([`train_form::train_form_fields`]).
#[wasm_bindgen]
pub fn train_form_fields() -> JsValue {
    to_js(&train_form::train_form_fields())
}

/// Fig. 5's colours for the training panel's heatmap, as the CLI's figure has them: `{ramp,
/// untested}`, `ramp[i]` the colour of a success rate of `i / 255` (`#rrggbb`), `untested` that
/// of a cell not tested.
#[wasm_bindgen]
pub fn success_colours() -> JsValue {
    to_js(&presentation::success_colours())
}

/// Every scenario for the page's selects: `[{name, label}]`, in `Scenario::ALL`'s order.
#[wasm_bindgen]
pub fn scenarios() -> JsValue {
    to_js(&presentation::scenario_choices())
}

/// The playground's preset formulas: `[{label, formula}]`.
#[wasm_bindgen]
pub fn presets() -> JsValue {
    to_js(&presentation::presets())
}

/// Analyses `text`: `{ok: true, formula, prefix, co_safe, co_safe_reason, size, depth,
/// propositions, tree, tree_truncated}` or `{ok: false, error}` (see [`analysis::analyze`]).
#[wasm_bindgen(js_name = analyze)]
pub fn analyze_js(text: &str) -> JsValue {
    to_js(&analyze(text))
}

/// The progression playground for JS: a formula with its own store, stepped one truth
/// assignment at a time.
#[wasm_bindgen]
#[derive(Default)]
pub struct Playground {
    session: Session,
}

#[wasm_bindgen]
impl Playground {
    /// A playground with no formula yet.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Playground {
        Playground::default()
    }

    /// Sets the formula (same result shape as `analyze`); on success the history is cleared, on
    /// an error nothing changes.
    pub fn set_formula(&mut self, text: &str) -> JsValue {
        to_js(&self.session.set_formula(text))
    }

    /// Progresses one step where exactly `true_props` hold: `{ok: true, formula, status, step,
    /// size}` or `{ok: false, error}` (no formula yet, or already decided).
    pub fn step(&mut self, true_props: Vec<String>) -> JsValue {
        to_js(&self.session.step(&true_props))
    }

    /// Back to the formula as set, with an empty history.
    pub fn reset(&mut self) {
        self.session.reset();
    }

    /// Where the formula stands now: `{ok: true, formula, status, step, size}`.
    pub fn current(&self) -> JsValue {
        to_js(&self.session.current())
    }

    /// The steps so far: a list of `{step, true_props, formula, status}`.
    pub fn history(&self) -> JsValue {
        to_js(&self.session.history())
    }

    /// The progression automaton of the formula as set: `{states: [{formula, status, column,
    /// row}], edges: [{from, to, guard}], columns, rows, note}` (`note` says why nothing is
    /// drawn), or `null` before a formula is set.
    pub fn automaton(&mut self) -> JsValue {
        to_js(&self.session.automaton())
    }

    /// The formula's propositions, in order of first appearance.
    pub fn propositions(&self) -> Vec<String> {
        self.session.propositions()
    }
}

/// A successful world-view result for JS: `{ok: true, …the value's fields}`.
#[derive(Serialize)]
pub(crate) struct Done<T> {
    pub ok: bool,
    #[serde(flatten)]
    pub value: T,
}

/// `{ok: true, …}` for `Ok`, `{ok: false, error: {message, …}}` for `Err`.
pub(crate) fn result_js<T: Serialize>(result: Result<T, WebError>) -> JsValue {
    match result {
        Ok(value) => to_js(&Done { ok: true, value }),
        Err(e) => to_js(&Failure::message(e.to_string())),
    }
}

/// A world state wrapped for JS: `{ok: true, state}`.
#[derive(Serialize)]
struct StateResult {
    state: WorldState,
}

fn state_js(result: Result<WorldState, WebError>) -> JsValue {
    result_js(result.map(|state| StateResult { state }))
}

/// The world view for JS: one environment driven by keys, with draggable specs. Every method
/// that can fail returns `{ok: false, error: {message}}` and changes nothing.
#[wasm_bindgen]
pub struct WorldView {
    session: WorldSession,
}

impl WorldView {
    /// The session behind the view (for other Rust-side views, such as the 3D arm view).
    pub fn session(&self) -> &WorldSession {
        &self.session
    }
}

#[wasm_bindgen]
impl WorldView {
    /// The world of `scenario` (`nav1`, `nav2` or `arm`), reset with seed 0; throws a message
    /// on an unknown name.
    #[wasm_bindgen(constructor)]
    pub fn new(scenario: &str) -> Result<WorldView, JsError> {
        WorldSession::new(scenario)
            .map(|session| WorldView { session })
            .map_err(JsError::from)
    }

    /// The first of `preferred` and the other scenarios that has every proposition of `text`,
    /// or `undefined`.
    pub fn scenario_for(text: &str, preferred: &str) -> Option<String> {
        WorldSession::scenario_for(text, preferred).map(str::to_owned)
    }

    /// Sets the task and restarts the episode: `{ok, state}` or `{ok: false, error}`.
    pub fn set_formula(&mut self, text: &str) -> JsValue {
        state_js(self.session.set_formula(text))
    }

    /// Restarts the episode with `seed`: `{ok: true, state}`.
    pub fn reset(&mut self, seed: u32) -> JsValue {
        state_js(Ok(self.session.reset(u64::from(seed))))
    }

    /// Takes the step a key (`KeyboardEvent.key`) stands for: `{ok, action, state}` or
    /// `{ok: false, error}`.
    pub fn key(&mut self, key: &str) -> JsValue {
        result_js(self.session.key(key))
    }

    /// Whether `key` stands for an action in this world.
    pub fn handles_key(&self, key: &str) -> bool {
        self.session.action_for_key(key).is_some()
    }

    /// One scripted step towards the next symbol's region: `{ok, action, state}`.
    pub fn autopilot(&mut self) -> JsValue {
        result_js(self.session.autopilot())
    }

    /// Everything the view shows: `{ok: true, state}`.
    pub fn state(&self) -> JsValue {
        state_js(Ok(self.session.state()))
    }

    /// Sets `proposition`'s spec from an object such as `{kind: "area", d, theta_deg, r_d}`:
    /// `{ok, state}` or `{ok: false, error}` naming the bad field.
    pub fn set_spec(&mut self, proposition: &str, spec: JsValue) -> JsValue {
        let spec: Result<siams_spec::SymbolSpec, WebError> =
            serde_wasm_bindgen::from_value(spec).map_err(|e| WebError::NotASpec(e.to_string()));
        state_js(spec.and_then(|spec| self.session.set_spec(proposition, spec)))
    }

    /// Moves a letter area's centre to the floor point `(x, y)`, clamped to the ranges.
    pub fn drag_area(&mut self, proposition: &str, x: f32, y: f32) -> JsValue {
        state_js(self.session.drag_area(proposition, x, y))
    }

    /// Moves a letter area's rim through the floor point `(x, y)`, clamped to the ranges.
    pub fn drag_rim(&mut self, proposition: &str, x: f32, y: f32) -> JsValue {
        state_js(self.session.drag_rim(proposition, x, y))
    }

    /// What a press at the floor point `(x, y)` grabs: `{proposition, rim}` or `null`.
    pub fn grab(&self, x: f32, y: f32) -> JsValue {
        #[derive(Serialize)]
        struct Grab {
            proposition: String,
            rim: bool,
        }
        let grab = self
            .session
            .grab(x, y)
            .map(|(proposition, rim)| Grab { proposition, rim });
        to_js(&grab)
    }

    /// The paper's spec ranges (`true`) or wider ones for exploring (`false`).
    pub fn set_paper_ranges(&mut self, paper: bool) -> JsValue {
        state_js(self.session.set_paper_ranges(paper))
    }

    /// The agent's 80×60 camera image, RGBA.
    pub fn camera_rgba(&mut self) -> Vec<u8> {
        self.session.camera_rgba().to_vec()
    }

    /// Loads the policy of a checkpoint or policy file to drive the agent: `{ok: true, method,
    /// obs, scenario, seed, about}` or `{ok: false, error}` (the previous policy stays).
    pub fn set_policy(&mut self, checkpoint: &[u8], seed: u32) -> JsValue {
        result_js(self.session.set_policy(checkpoint, u64::from(seed)))
    }

    /// Whether the policy takes its most likely action instead of sampling.
    pub fn set_policy_greedy(&mut self, greedy: bool) {
        self.session.set_policy_greedy(greedy);
    }

    /// One step of the loaded policy: `{ok, action, state}` or `{ok: false, error}`.
    pub fn policy_step(&mut self) -> JsValue {
        result_js(self.session.policy_step())
    }

    /// The loaded policy's value map over `cells` × `cells` of the world now: `{ok: true, min,
    /// max, grid, headings, formula, cells: [{x, y, value, heading_deg, action, mean, arrow}],
    /// lowest, highest, colours}` or `{ok: false, error}`.
    pub fn value_map(&mut self, cells: u32) -> JsValue {
        result_js(self.session.value_map(cells as usize))
    }

    /// FNV-1a 64 of the camera image's RGB bytes (16 hex digits).
    pub fn camera_checksum(&mut self) -> String {
        self.session.camera_checksum()
    }
}

/// Fig. 6 for JS: a policy's rollouts, an episode per [`Embedding::step`], then the PCA
/// figure ([`EmbedSession`]).
#[wasm_bindgen]
pub struct Embedding {
    session: EmbedSession,
}

#[wasm_bindgen]
impl Embedding {
    /// A collection of `episodes` rollouts of the policy in `policy` (a policy file or a
    /// checkpoint) from `seed`; a bad policy or count is an error saying why. The count comes
    /// as a JS number, so that one beyond `u32` is refused instead of wrapped.
    #[wasm_bindgen(constructor)]
    pub fn new(policy: &[u8], seed: u32, episodes: f64) -> Result<Embedding, JsError> {
        // `as` saturates: any count that does not survive the round trip is out of range.
        let count = episodes as usize;
        if count as f64 != episodes {
            return Err(JsError::new(&format!(
                "episodes must be a whole number in 1..={}, got {episodes}",
                embedding::MAX_EPISODES
            )));
        }
        EmbedSession::new(policy, u64::from(seed), count)
            .map(|session| Embedding { session })
            .map_err(JsError::from)
    }

    /// Runs the next episode: `{ok, episodes, of, points}` or `{ok: false, error}`.
    pub fn step(&mut self) -> JsValue {
        result_js(self.session.step())
    }

    /// Whether every episode has run.
    pub fn is_done(&self) -> bool {
        self.session.is_done()
    }

    /// The figure of the points so far: `{ok, points, legend, explained_variance_ratio,
    /// embedding_dim, episodes}` or `{ok: false, error}`.
    pub fn figure(&self) -> JsValue {
        result_js(self.session.figure())
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod world_tests;
