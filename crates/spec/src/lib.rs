//! siams-spec — the mapping specifications of siams.
//!
//! It owns how symbols become true under *adjustable mapping specifications* (the paper's
//! "Problem formulation", §VI-B and §VI-C):
//!
//! - the specs `c_p` ([`SymbolSpec`]): the 2D detectable area `(d, θ, r_d)` ([`AreaSpec`]) of
//!   the navigation `check_letter_*` symbols, the 3D cone `(d, r_c, θ, r_d)` ([`ConeSpec`]) of
//!   the arm's inspection symbols, and the fixed reach distance ([`ReachSpec`]) of
//!   `reach_*box`;
//! - the evaluation functions `ψ_p(s, c_p)` ([`SymbolSpec::holds`]) over the geometry the
//!   environment supplies ([`Anchor`]) and the agent's [`Pose`], and the detectable region each
//!   spec describes ([`Target`]);
//! - the specification-aware symbol mapping `E_c(s, C)` ([`SpecMapping::evaluate`]), which
//!   returns the true propositions as a [`siams_ltl::PropSet`];
//! - held-out regions of the spec space for generalisation tests ([`Holdout`], [`SpecRegion`]);
//! - the spec ranges `C_p` ([`SpecRanges`], the paper's by default), uniform sampling `τ_{c_p}`
//!   from a seeded RNG ([`SpecRanges::sample`], [`uniform`]), validation ([`SpecError`]),
//!   clamping, and the normalised vector the networks read ([`SymbolSpec::to_vector`]).
//!
//! World frame: z is up; the navigation world is the floor plane (x, y), headings are radians
//! counter-clockwise from +x; the arm world is 3D. Angles inside specs are degrees, as the paper
//! writes them. All maths is f32 with `+ - * /`, `sqrt` and `libm` (and glam/parry built with
//! libm), so native and wasm builds agree bit for bit. Containment uses parry's `Ball` point
//! queries.
//!
//! ```
//! use glam::Vec2;
//! use siams_ltl::Store;
//! use siams_spec::{
//!     Anchor, Binding, PlanarAnchor, Pose, SpecKind, SpecMapping, SpecRanges, SymbolSpec,
//! };
//!
//! let mut store = Store::new();
//! let left = store.prop("check_letter_left").unwrap();
//! let ranges = SpecRanges::default(); // the paper's
//!
//! // The letter "LE" on the left wall (x = 0), facing into the room (+x).
//! let letter = PlanarAnchor { position: Vec2::new(0.0, 5.0), normal: Vec2::X };
//! let spec = ranges.middle(SpecKind::Area); // d = 2.5, θ = 0°, r_d = 1
//! let mapping = SpecMapping::new(
//!     vec![Binding { prop: left, anchor: Anchor::Planar(letter), spec }],
//!     &ranges,
//! )
//! .unwrap();
//!
//! // Standing at the detectable area's centre and facing the letter: the symbol holds.
//! let SymbolSpec::Area(area) = spec else { unreachable!() };
//! let at_centre = Pose::Planar {
//!     position: area.centre(&letter),
//!     heading: area.required_heading(&letter),
//! };
//! assert_eq!(area.centre(&letter), Vec2::new(2.5, 5.0));
//! assert!(mapping.evaluate(&at_centre).contains(left));
//!
//! // Same place, looking away from the letter: it does not.
//! let away = Pose::Planar { position: area.centre(&letter), heading: 0.0 };
//! assert!(!mapping.evaluate(&away).contains(left));
//!
//! // Out-of-range specs are rejected with the field named.
//! let bad = SymbolSpec::Area(siams_spec::AreaSpec { d: 5.0, theta_deg: 0.0, r_d: 1.0 });
//! let err = bad.validate(&ranges).unwrap_err();
//! assert_eq!(err.to_string(), "d = 5 is outside [1, 4]");
//! ```

mod anchor;
mod error;
mod holdout;
mod kind;
mod mapping;
mod range;
mod spec;

pub use anchor::{
    Anchor, MIN_REFERENCE_ORTHOGONAL, PlanarAnchor, Pose, SpatialAnchor, angle_difference,
};
pub use error::SpecError;
pub use holdout::{Holdout, SpecRegion};
pub use kind::{AnchorKind, SpecKind};
pub use mapping::{Binding, SpecMapping};
pub use range::{AreaRanges, ConeRanges, REACH_DISTANCE, Range, ReachRanges, SpecRanges, uniform};
pub use spec::{
    AreaSpec, ConeSpec, HEADING_TOLERANCE_DEG, HEADING_TOLERANCE_RAD, ReachSpec, SPEC_DIM,
    SymbolSpec, Target,
};
