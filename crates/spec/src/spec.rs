//! The mapping specifications `c_p`, their evaluation functions `ψ_p(s, c_p)`, the detectable
//! region each describes ([`Target`]), and sampling / clamping / normalisation.

use glam::{Vec2, Vec3};
use parry2d::query::PointQuery as _;
use parry3d::query::PointQuery as _;
use serde::{Deserialize, Serialize};

use crate::anchor::{angle_difference, radians, rotate};
use crate::{Anchor, PlanarAnchor, Pose, SpatialAnchor, SpecError, SpecKind, SpecRanges};

/// How many `f32`s every spec normalises to ([`SymbolSpec::to_vector`]).
pub const SPEC_DIM: usize = 5;

/// The heading condition of a 2D detectable area: the agent's heading must be within this many
/// degrees (inclusive) of the required heading (paper §VI-B: 20°).
pub const HEADING_TOLERANCE_DEG: f32 = 20.0;

/// [`HEADING_TOLERANCE_DEG`] in radians.
pub const HEADING_TOLERANCE_RAD: f32 = HEADING_TOLERANCE_DEG * (core::f32::consts::PI / 180.0);

/// The 2D detectable area (paper §VI-B), for the navigation `check_letter_*` symbols:
/// `c_p = (d, θ, r_d)`.
///
/// The area is the disc of radius `r_d` whose centre lies at distance `d` from the anchor, along
/// the anchor's normal rotated by `θ` (counter-clockwise positive, seen from above with z up):
///
/// ```text
///   wall ──────────■──────────     ■ anchor (the letter), n its normal into the room
///                  │╲
///                  │θ╲ d           u = n rotated by θ;  centre = position + d·u
///                  n  ╲
///                    .-○-.         ○ centre of the disc of radius r_d
///                   (  ↖  )        ↖ required heading: along −u, i.e. from the centre
///                    `---´           towards the letter
/// ```
///
/// ψ holds when both
/// 1. the agent's position is in the closed disc (`|position − centre| ≤ r_d`), and
/// 2. its heading is within [`HEADING_TOLERANCE_DEG`] (inclusive) of
///    [`AreaSpec::required_heading`], the direction of −u.
///
/// Choice: the paper's "angular difference between the agent's heading and the (d, θ) vector"
/// is read as facing the letter along the (d, θ) ray — the required heading is the direction of
/// the ray reversed (centre → letter) wherever in the disc the agent stands, not the direction
/// from the agent's own position to the letter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AreaSpec {
    /// Distance of the disc's centre from the anchor, metres.
    pub d: f32,
    /// Angle of the disc's centre from the anchor's normal, degrees, counter-clockwise positive.
    pub theta_deg: f32,
    /// Radius of the disc, metres.
    pub r_d: f32,
}

/// The 3D cone spec (paper §VI-C), for the arm's inspection symbols: `c_p = (d, r_c, θ, r_d)`.
///
/// A cone has its apex at the object's centre, height `d` along the object's axis and base
/// radius `r_c`. The detectable sphere of radius `r_d` sits on the base circle at angle `θ`
/// around the axis (θ = 0 at the anchor's `reference`, positive by the right-hand rule about
/// `axis`):
///
/// ```text
///                 axis
///                  ▲
///      base  .-----+-----.        + base centre = centre + d·axis
///           (      ·──r_c─○ )     ○ sphere centre = base centre
///            `-----------´              + r_c·(cos θ·reference + sin θ·(axis × reference))
///                ╲   │   ╱
///                 ╲  │d ╱
///                  ╲ │ ╱
///                    ●            ● apex = the object's centre
/// ```
///
/// ψ holds when the end effector's position is within `r_d` (inclusive) of the sphere's centre.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConeSpec {
    /// Cone height along the object's axis, metres.
    pub d: f32,
    /// Cone base radius, metres.
    pub r_c: f32,
    /// Angle around the axis, degrees (θ = 0 at `reference`, right-hand rule about `axis`).
    pub theta_deg: f32,
    /// Radius of the detectable sphere, metres.
    pub r_d: f32,
}

/// Reaching an object (the paper's `reach_bluebox` / `reach_redbox`, which have no adjustable
/// spec; the default range fixes `distance` at [`crate::REACH_DISTANCE`]).
///
/// ```text
///      .---.
///     (  ■──)── distance       ■ anchor position; the anchor's normal is ignored
///      `---´
/// ```
///
/// ψ holds when the planar distance between the agent and the anchor's position is
/// `≤ distance`, whatever the heading.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReachSpec {
    /// Reach distance, metres.
    pub distance: f32,
}

/// One symbol's mapping specification `c_p`.
///
/// serde: internally tagged by `"kind"`, e.g.
/// `{"kind": "area", "d": 2.5, "theta_deg": 0.0, "r_d": 1.0}`,
/// `{"kind": "cone", "d": 0.4, "r_c": 0.15, "theta_deg": 90.0, "r_d": 0.15}`,
/// `{"kind": "reach", "distance": 1.35}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SymbolSpec {
    /// A 2D detectable area; needs a planar anchor.
    Area(AreaSpec),
    /// A 3D cone; needs a spatial anchor.
    Cone(ConeSpec),
    /// Reaching an object; needs a planar anchor.
    Reach(ReachSpec),
}

/// The detectable region a spec describes for one anchor, in world coordinates: what ψ tests,
/// and what the environment draws and scripted controllers steer to.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Target {
    /// A disc on the floor, plus a heading condition for area specs.
    Planar {
        /// The disc's centre.
        centre: Vec2,
        /// The disc's radius (inclusive).
        radius: f32,
        /// The required heading in radians (within [`HEADING_TOLERANCE_DEG`]), or `None`
        /// when any heading will do (reach specs).
        heading: Option<f32>,
    },
    /// A ball in 3D.
    Spatial {
        /// The ball's centre.
        centre: Vec3,
        /// The ball's radius (inclusive).
        radius: f32,
    },
}

impl Target {
    /// The region's radius.
    pub fn radius(&self) -> f32 {
        match *self {
            Target::Planar { radius, .. } | Target::Spatial { radius, .. } => radius,
        }
    }

    /// Whether the pose satisfies the region: inside the closed disc/ball (parry's
    /// `Ball::contains_local_point`), and for a required heading within
    /// [`HEADING_TOLERANCE_DEG`] of it. A pose of the other kind never does; nor does a
    /// non-finite one.
    pub fn contains(&self, pose: &Pose) -> bool {
        match (*self, *pose) {
            (
                Target::Planar {
                    centre,
                    radius,
                    heading,
                },
                Pose::Planar {
                    position,
                    heading: agent_heading,
                },
            ) => {
                parry2d::shape::Ball::new(radius).contains_local_point(position - centre)
                    && heading.is_none_or(|required| {
                        angle_difference(agent_heading, required).abs() <= HEADING_TOLERANCE_RAD
                    })
            }
            (Target::Spatial { centre, radius }, Pose::Spatial { position }) => {
                parry3d::shape::Ball::new(radius).contains_local_point(position - centre)
            }
            _ => false,
        }
    }

    /// The pose's distance from the region's centre minus the radius (negative inside), or
    /// `None` for a pose of the other kind.
    pub fn signed_distance(&self, pose: &Pose) -> Option<f32> {
        match (*self, *pose) {
            (Target::Planar { centre, radius, .. }, Pose::Planar { position, .. }) => {
                Some((position - centre).length() - radius)
            }
            (Target::Spatial { centre, radius }, Pose::Spatial { position }) => {
                Some((position - centre).length() - radius)
            }
            _ => None,
        }
    }

    /// The pose's heading minus the required heading, wrapped into `[-π, π]` radians, or `None`
    /// when there is no heading condition or the pose is not planar.
    pub fn heading_error(&self, pose: &Pose) -> Option<f32> {
        match (*self, *pose) {
            (
                Target::Planar {
                    heading: Some(required),
                    ..
                },
                Pose::Planar { heading, .. },
            ) => Some(angle_difference(heading, required)),
            _ => None,
        }
    }
}

impl AreaSpec {
    /// The unit direction u from the anchor to the disc's centre (the normal rotated by θ).
    /// A degenerate normal is used as given (see [`SymbolSpec::check`]).
    pub fn direction(&self, anchor: &PlanarAnchor) -> Vec2 {
        let normal = anchor.unit_normal().unwrap_or(anchor.normal);
        rotate(normal, radians(self.theta_deg))
    }

    /// The disc's centre, `position + d·u`.
    pub fn centre(&self, anchor: &PlanarAnchor) -> Vec2 {
        anchor.position + self.direction(anchor) * self.d
    }

    /// The required heading in radians (in `[-π, π]`): the direction of −u, from the disc's
    /// centre towards the anchor.
    pub fn required_heading(&self, anchor: &PlanarAnchor) -> f32 {
        let u = self.direction(anchor);
        libm::atan2f(-u.y, -u.x)
    }

    /// The detectable region for `anchor`.
    pub fn target(&self, anchor: &PlanarAnchor) -> Target {
        Target::Planar {
            centre: self.centre(anchor),
            radius: self.r_d,
            heading: Some(self.required_heading(anchor)),
        }
    }
}

impl ConeSpec {
    /// The centre of the cone's base circle, `centre + d·axis`.
    pub fn base_centre(&self, anchor: &SpatialAnchor) -> Vec3 {
        let (axis, _, _) = frame_or_raw(anchor);
        anchor.centre + axis * self.d
    }

    /// The detectable sphere's centre: the base centre plus
    /// `r_c·(cos θ·reference + sin θ·(axis × reference))`. A degenerate anchor's vectors are
    /// used as given (see [`SymbolSpec::check`]).
    pub fn centre(&self, anchor: &SpatialAnchor) -> Vec3 {
        let (axis, reference, binormal) = frame_or_raw(anchor);
        let (s, c) = libm::sincosf(radians(self.theta_deg));
        anchor.centre + axis * self.d + (reference * c + binormal * s) * self.r_c
    }

    /// The detectable region for `anchor`.
    pub fn target(&self, anchor: &SpatialAnchor) -> Target {
        Target::Spatial {
            centre: self.centre(anchor),
            radius: self.r_d,
        }
    }
}

fn frame_or_raw(anchor: &SpatialAnchor) -> (Vec3, Vec3, Vec3) {
    anchor.frame().unwrap_or((
        anchor.axis,
        anchor.reference,
        anchor.axis.cross(anchor.reference),
    ))
}

impl ReachSpec {
    /// The detectable region for `anchor`: the disc of radius `distance` around its position.
    pub fn target(&self, anchor: &PlanarAnchor) -> Target {
        Target::Planar {
            centre: anchor.position,
            radius: self.distance,
            heading: None,
        }
    }
}

impl SymbolSpec {
    /// The field names of `kind`'s specs, in the order [`SymbolSpec::from_values`] reads them.
    pub fn field_names(kind: SpecKind) -> &'static str {
        match kind {
            SpecKind::Area => "d, theta_deg, r_d",
            SpecKind::Cone => "d, r_c, theta_deg, r_d",
            SpecKind::Reach => "distance",
        }
    }

    /// A spec of `kind` from its field values in declaration order (area `d, θ, r_d`; cone
    /// `d, r_c, θ, r_d`; reach `distance`), as the command line writes them
    /// (`check_letter_left=2.5,30,1`). Only the count is checked here; ranges are
    /// [`SymbolSpec::validate`]'s.
    pub fn from_values(kind: SpecKind, values: &[f32]) -> Result<SymbolSpec, SpecError> {
        let count = |expected| SpecError::FieldCount {
            kind,
            expected,
            fields: SymbolSpec::field_names(kind),
            got: values.len(),
        };
        match (kind, values) {
            (SpecKind::Area, &[d, theta_deg, r_d]) => {
                Ok(SymbolSpec::Area(AreaSpec { d, theta_deg, r_d }))
            }
            (SpecKind::Cone, &[d, r_c, theta_deg, r_d]) => Ok(SymbolSpec::Cone(ConeSpec {
                d,
                r_c,
                theta_deg,
                r_d,
            })),
            (SpecKind::Reach, &[distance]) => Ok(SymbolSpec::Reach(ReachSpec { distance })),
            (SpecKind::Area, _) => Err(count(3)),
            (SpecKind::Cone, _) => Err(count(4)),
            (SpecKind::Reach, _) => Err(count(1)),
        }
    }

    /// The spec's field values in [`SymbolSpec::field_names`] order: the inverse of
    /// [`SymbolSpec::from_values`].
    pub fn values(&self) -> Vec<f32> {
        match *self {
            SymbolSpec::Area(AreaSpec { d, theta_deg, r_d }) => vec![d, theta_deg, r_d],
            SymbolSpec::Cone(ConeSpec {
                d,
                r_c,
                theta_deg,
                r_d,
            }) => vec![d, r_c, theta_deg, r_d],
            SymbolSpec::Reach(ReachSpec { distance }) => vec![distance],
        }
    }

    /// The spec's kind.
    pub fn kind(&self) -> SpecKind {
        match self {
            SymbolSpec::Area(_) => SpecKind::Area,
            SymbolSpec::Cone(_) => SpecKind::Cone,
            SymbolSpec::Reach(_) => SpecKind::Reach,
        }
    }

    /// Checks that `anchor` fits the spec: the right kind ([`SpecError::KindMismatch`]) and
    /// usable geometry ([`SpecError::DegenerateAnchor`]): a finite position and a non-zero
    /// normal for areas, a finite position for reach, a finite centre, non-zero axis and a
    /// reference not parallel to it for cones.
    pub fn check(&self, anchor: &Anchor) -> Result<(), SpecError> {
        match (self, anchor) {
            (SymbolSpec::Area(_), Anchor::Planar(a)) => {
                a.check_position()?;
                a.unit_normal().map(|_| ())
            }
            (SymbolSpec::Reach(_), Anchor::Planar(a)) => a.check_position(),
            (SymbolSpec::Cone(_), Anchor::Spatial(a)) => a.frame().map(|_| ()),
            _ => Err(SpecError::KindMismatch {
                spec: self.kind(),
                needed: self.kind().anchor_kind(),
                found: anchor.kind(),
            }),
        }
    }

    /// The detectable region for `anchor`, or the reason [`check`](Self::check) gives.
    pub fn try_target(&self, anchor: &Anchor) -> Result<Target, SpecError> {
        self.check(anchor)?;
        Ok(match (self, anchor) {
            (SymbolSpec::Area(s), Anchor::Planar(a)) => s.target(a),
            (SymbolSpec::Reach(s), Anchor::Planar(a)) => s.target(a),
            (SymbolSpec::Cone(s), Anchor::Spatial(a)) => s.target(a),
            // `check` rejected every other pairing.
            _ => {
                return Err(SpecError::KindMismatch {
                    spec: self.kind(),
                    needed: self.kind().anchor_kind(),
                    found: anchor.kind(),
                });
            }
        })
    }

    /// The detectable region for `anchor`: centre, radius and required heading if any. `None`
    /// when [`check`](Self::check) fails.
    pub fn target(&self, anchor: &Anchor) -> Option<Target> {
        self.try_target(anchor).ok()
    }

    /// The evaluation function `ψ_p(s, c_p)`: whether `pose` satisfies this spec for `anchor`.
    /// False on a kind mismatch (spec vs anchor, or anchor vs pose) and for a degenerate anchor;
    /// [`check`](Self::check) tells those apart.
    pub fn holds(&self, anchor: &Anchor, pose: &Pose) -> bool {
        self.target(anchor).is_some_and(|t| t.contains(pose))
    }

    /// Checks every field against `ranges`: finite ([`SpecError::NonFinite`]) and inside its
    /// closed range ([`SpecError::OutOfRange`]), fields in declaration order.
    pub fn validate(&self, ranges: &SpecRanges) -> Result<(), SpecError> {
        match self {
            SymbolSpec::Area(s) => {
                let r = &ranges.area;
                r.d.check("d", s.d)?;
                r.theta_deg.check("theta_deg", s.theta_deg)?;
                r.r_d.check("r_d", s.r_d)
            }
            SymbolSpec::Cone(s) => {
                let r = &ranges.cone;
                r.d.check("d", s.d)?;
                r.r_c.check("r_c", s.r_c)?;
                r.theta_deg.check("theta_deg", s.theta_deg)?;
                r.r_d.check("r_d", s.r_d)
            }
            SymbolSpec::Reach(s) => ranges.reach.distance.check("distance", s.distance),
        }
    }

    /// The spec as the networks read it, `SPEC_DIM` floats; `norm(x)` maps its field's range
    /// `[min, max]` linearly to `[-1, 1]` and a fixed field (`min == max`) to 0:
    ///
    /// | kind  | 0         | 1         | 2         | 3     | 4         |
    /// |-------|-----------|-----------|-----------|-------|-----------|
    /// | area  | norm(d)   | norm(θ)   | norm(r_d) | 0     | 0         |
    /// | cone  | norm(d)   | norm(r_c) | sin θ     | cos θ | norm(r_d) |
    /// | reach | norm(distance) | 0    | 0         | 0     | 0         |
    ///
    /// The cone's θ spans the full circle, so it enters as sin/cos (continuous across ±180°).
    /// The kind itself is not encoded: the symbol that the spec belongs to tells it.
    pub fn to_vector(&self, ranges: &SpecRanges) -> [f32; SPEC_DIM] {
        match self {
            SymbolSpec::Area(s) => {
                let r = &ranges.area;
                [
                    r.d.normalise(s.d),
                    r.theta_deg.normalise(s.theta_deg),
                    r.r_d.normalise(s.r_d),
                    0.0,
                    0.0,
                ]
            }
            SymbolSpec::Cone(s) => {
                let r = &ranges.cone;
                let (sin, cos) = libm::sincosf(radians(s.theta_deg));
                [
                    r.d.normalise(s.d),
                    r.r_c.normalise(s.r_c),
                    sin,
                    cos,
                    r.r_d.normalise(s.r_d),
                ]
            }
            SymbolSpec::Reach(s) => [
                ranges.reach.distance.normalise(s.distance),
                0.0,
                0.0,
                0.0,
                0.0,
            ],
        }
    }
}

impl SpecRanges {
    /// `spec` with every field held inside its range (NaN becomes the range's minimum): what
    /// the page applies to dragged values. The result passes [`SymbolSpec::validate`] whenever
    /// the ranges pass [`SpecRanges::validate`].
    pub fn clamp(&self, spec: &SymbolSpec) -> SymbolSpec {
        match spec {
            SymbolSpec::Area(s) => {
                let r = &self.area;
                SymbolSpec::Area(AreaSpec {
                    d: r.d.clamp(s.d),
                    theta_deg: r.theta_deg.clamp(s.theta_deg),
                    r_d: r.r_d.clamp(s.r_d),
                })
            }
            SymbolSpec::Cone(s) => {
                let r = &self.cone;
                SymbolSpec::Cone(ConeSpec {
                    d: r.d.clamp(s.d),
                    r_c: r.r_c.clamp(s.r_c),
                    theta_deg: r.theta_deg.clamp(s.theta_deg),
                    r_d: r.r_d.clamp(s.r_d),
                })
            }
            SymbolSpec::Reach(s) => SymbolSpec::Reach(ReachSpec {
                distance: self.reach.distance.clamp(s.distance),
            }),
        }
    }

    /// The spec of `kind` with every field at the middle of its range (the paper's defaults:
    /// area d = 2.5, θ = 0°, r_d = 1; cone d = 0.4, r_c = 0.15, θ = 0°, r_d = 0.15; reach
    /// 1.35): a sensible starting value for the page.
    pub fn middle(&self, kind: SpecKind) -> SymbolSpec {
        match kind {
            SpecKind::Area => SymbolSpec::Area(AreaSpec {
                d: self.area.d.middle(),
                theta_deg: self.area.theta_deg.middle(),
                r_d: self.area.r_d.middle(),
            }),
            SpecKind::Cone => SymbolSpec::Cone(ConeSpec {
                d: self.cone.d.middle(),
                r_c: self.cone.r_c.middle(),
                theta_deg: self.cone.theta_deg.middle(),
                r_d: self.cone.r_d.middle(),
            }),
            SpecKind::Reach => SymbolSpec::Reach(ReachSpec {
                distance: self.reach.distance.middle(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AnchorKind;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const LETTER: PlanarAnchor = PlanarAnchor {
        position: Vec2::new(0.0, 5.0),
        normal: Vec2::new(1.0, 0.0),
    };

    const VALVE: SpatialAnchor = SpatialAnchor {
        centre: Vec3::new(1.0, 2.0, 3.0),
        axis: Vec3::new(0.0, 0.0, 1.0),
        reference: Vec3::new(1.0, 0.0, 0.0),
    };

    fn area(d: f32, theta_deg: f32, r_d: f32) -> SymbolSpec {
        SymbolSpec::Area(AreaSpec { d, theta_deg, r_d })
    }

    fn cone(d: f32, r_c: f32, theta_deg: f32, r_d: f32) -> SymbolSpec {
        SymbolSpec::Cone(ConeSpec {
            d,
            r_c,
            theta_deg,
            r_d,
        })
    }

    fn planar(x: f32, y: f32, heading_deg: f32) -> Pose {
        Pose::Planar {
            position: Vec2::new(x, y),
            heading: radians(heading_deg),
        }
    }

    fn close2(a: Vec2, b: Vec2) -> bool {
        (a - b).length() < 1e-5
    }

    fn close3(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-5
    }

    #[test]
    fn values_are_from_values_inverse() {
        for spec in [
            area(2.5, 30.0, 1.0),
            cone(0.4, 0.15, 90.0, 0.12),
            SymbolSpec::Reach(ReachSpec { distance: 1.35 }),
        ] {
            assert_eq!(
                SymbolSpec::from_values(spec.kind(), &spec.values()),
                Ok(spec)
            );
        }
        assert_eq!(
            cone(0.4, 0.15, 90.0, 0.12).values(),
            [0.4, 0.15, 90.0, 0.12]
        );
    }

    #[test]
    fn area_geometry_theta_is_counter_clockwise_from_the_normal() {
        let straight = AreaSpec {
            d: 2.0,
            theta_deg: 0.0,
            r_d: 1.0,
        };
        assert!(close2(straight.centre(&LETTER), Vec2::new(2.0, 5.0)));
        // Facing the letter from the room means facing -x.
        assert!(
            angle_difference(straight.required_heading(&LETTER), core::f32::consts::PI).abs()
                < 1e-6
        );

        let left = AreaSpec {
            d: 2.0,
            theta_deg: 90.0,
            r_d: 1.0,
        };
        // Normal +x rotated by +90° is +y.
        assert!(close2(left.centre(&LETTER), Vec2::new(0.0, 7.0)));
        assert!((left.required_heading(&LETTER) - radians(-90.0)).abs() < 1e-6);

        let right = AreaSpec {
            d: 1.0,
            theta_deg: -60.0,
            r_d: 1.0,
        };
        let c = right.centre(&LETTER);
        assert!(close2(c, Vec2::new(0.5, 5.0 - libm::sqrtf(3.0) / 2.0)));
        // An unnormalised normal gives the same geometry.
        let long = PlanarAnchor {
            normal: Vec2::new(3.0, 0.0),
            ..LETTER
        };
        assert!(close2(right.centre(&long), c));
    }

    #[test]
    fn area_holds_inside_the_disc_facing_the_letter() {
        let spec = area(2.0, 0.0, 1.0);
        let anchor = Anchor::Planar(LETTER);
        // The centre, facing -x.
        assert!(spec.holds(&anchor, &planar(2.0, 5.0, 180.0)));
        // Anywhere in the disc, facing along the ray (not at the letter).
        assert!(spec.holds(&anchor, &planar(2.0, 5.99, 180.0)));
        assert!(spec.holds(&anchor, &planar(2.99, 5.0, -180.0)));
        // Just outside.
        assert!(!spec.holds(&anchor, &planar(2.0, 6.01, 180.0)));
        assert!(!spec.holds(&anchor, &planar(3.01, 5.0, 180.0)));
        // Heading within 20° holds, beyond fails, on both sides and across the ±180° seam.
        assert!(spec.holds(&anchor, &planar(2.0, 5.0, 180.0 + 19.9)));
        assert!(spec.holds(&anchor, &planar(2.0, 5.0, -180.0 + 19.9)));
        assert!(spec.holds(&anchor, &planar(2.0, 5.0, 180.0 - 19.9)));
        assert!(!spec.holds(&anchor, &planar(2.0, 5.0, 180.0 + 20.1)));
        assert!(!spec.holds(&anchor, &planar(2.0, 5.0, 180.0 - 20.1)));
        assert!(!spec.holds(&anchor, &planar(2.0, 5.0, 0.0)));
        // Headings wrap: 180° + 4·360°.
        assert!(spec.holds(&anchor, &planar(2.0, 5.0, 180.0 + 1440.0)));
        assert!(spec.holds(&anchor, &planar(2.0, 5.0, -540.0)));
    }

    #[test]
    fn cone_geometry_right_hand_rule() {
        let spec = ConeSpec {
            d: 0.4,
            r_c: 0.2,
            theta_deg: 90.0,
            r_d: 0.15,
        };
        // axis z, reference x: θ = 90° is +y (z × x = y).
        assert!(close3(spec.centre(&VALVE), Vec3::new(1.0, 2.2, 3.4)));
        assert!(close3(spec.base_centre(&VALVE), Vec3::new(1.0, 2.0, 3.4)));
        let zero = ConeSpec {
            theta_deg: 0.0,
            ..spec
        };
        assert!(close3(zero.centre(&VALVE), Vec3::new(1.2, 2.0, 3.4)));
        let back = ConeSpec {
            theta_deg: 180.0,
            ..spec
        };
        assert!(close3(back.centre(&VALVE), Vec3::new(0.8, 2.0, 3.4)));
        // A skew, unnormalised reference is orthogonalised first.
        let skew = SpatialAnchor {
            reference: Vec3::new(2.0, 0.0, 0.5),
            axis: Vec3::new(0.0, 0.0, 4.0),
            ..VALVE
        };
        assert!(close3(zero.centre(&skew), zero.centre(&VALVE)));
        // r_c = 0 puts the sphere on the axis.
        let apex_line = ConeSpec { r_c: 0.0, ..spec };
        assert!(close3(apex_line.centre(&VALVE), Vec3::new(1.0, 2.0, 3.4)));
    }

    #[test]
    fn cone_holds_within_r_d_of_the_sphere_centre() {
        let spec = cone(0.4, 0.2, 90.0, 0.15);
        let anchor = Anchor::Spatial(VALVE);
        let at = |x, y, z| Pose::Spatial {
            position: Vec3::new(x, y, z),
        };
        assert!(spec.holds(&anchor, &at(1.0, 2.2, 3.4)));
        assert!(spec.holds(&anchor, &at(1.0, 2.2, 3.54)));
        assert!(spec.holds(&anchor, &at(1.1, 2.3, 3.4)));
        assert!(!spec.holds(&anchor, &at(1.0, 2.2, 3.56)));
        assert!(!spec.holds(&anchor, &at(1.0, 1.8, 3.4)));
        // A planar pose never satisfies a cone.
        assert!(!spec.holds(&anchor, &planar(1.0, 2.2, 0.0)));
    }

    #[test]
    fn reach_holds_within_distance_any_heading() {
        let spec = SymbolSpec::Reach(ReachSpec {
            distance: crate::REACH_DISTANCE,
        });
        // A box: its normal is ignored, even when zero.
        let anchor = Anchor::Planar(PlanarAnchor {
            position: Vec2::new(5.0, 5.0),
            normal: Vec2::ZERO,
        });
        assert_eq!(spec.check(&anchor), Ok(()));
        for heading in [0.0, 90.0, 217.0, -45.0] {
            assert!(spec.holds(&anchor, &planar(5.0 + 1.34, 5.0, heading)));
            assert!(!spec.holds(&anchor, &planar(5.0 + 1.36, 5.0, heading)));
        }
        assert!(spec.holds(&anchor, &planar(5.0, 5.0, 0.0)));
        assert_eq!(
            spec.target(&anchor),
            Some(Target::Planar {
                centre: Vec2::new(5.0, 5.0),
                radius: 1.35,
                heading: None
            })
        );
    }

    #[test]
    fn kind_mismatch_is_false_and_detectable() {
        let planar_anchor = Anchor::Planar(LETTER);
        let spatial_anchor = Anchor::Spatial(VALVE);
        let a = area(2.0, 0.0, 1.0);
        let c = cone(0.4, 0.1, 0.0, 0.15);
        let r = SymbolSpec::Reach(ReachSpec { distance: 1.35 });
        let everywhere = [
            planar(2.0, 5.0, 180.0),
            Pose::Spatial {
                position: c.target(&spatial_anchor).map_or(Vec3::ZERO, |t| match t {
                    Target::Spatial { centre, .. } => centre,
                    Target::Planar { .. } => Vec3::ZERO,
                }),
            },
        ];
        for pose in &everywhere {
            assert!(!a.holds(&spatial_anchor, pose));
            assert!(!r.holds(&spatial_anchor, pose));
            assert!(!c.holds(&planar_anchor, pose));
        }
        assert_eq!(
            a.check(&spatial_anchor),
            Err(SpecError::KindMismatch {
                spec: SpecKind::Area,
                needed: AnchorKind::Planar,
                found: AnchorKind::Spatial
            })
        );
        assert_eq!(
            c.check(&planar_anchor).map_err(|e| e.to_string()),
            Err("a cone spec needs a spatial anchor, but the symbol's anchor is planar".into())
        );
        assert!(matches!(
            r.check(&spatial_anchor),
            Err(SpecError::KindMismatch { .. })
        ));
        assert_eq!(a.target(&spatial_anchor), None);
        assert!(a.check(&planar_anchor).is_ok() && c.check(&spatial_anchor).is_ok());
    }

    #[test]
    fn degenerate_anchors_are_rejected_not_panicked_on() {
        let a = area(2.0, 0.0, 1.0);
        let zero_normal = Anchor::Planar(PlanarAnchor {
            normal: Vec2::ZERO,
            ..LETTER
        });
        assert!(matches!(
            a.check(&zero_normal),
            Err(SpecError::DegenerateAnchor {
                field: "normal",
                ..
            })
        ));
        assert!(!a.holds(&zero_normal, &planar(0.0, 5.0, 0.0)));
        let nan_position = Anchor::Planar(PlanarAnchor {
            position: Vec2::new(f32::NAN, 0.0),
            ..LETTER
        });
        assert!(matches!(
            a.check(&nan_position),
            Err(SpecError::DegenerateAnchor {
                field: "position",
                ..
            })
        ));
        let c = cone(0.4, 0.1, 0.0, 0.15);
        let parallel = Anchor::Spatial(SpatialAnchor {
            reference: Vec3::new(0.0, 0.0, -2.0),
            ..VALVE
        });
        assert_eq!(
            c.check(&parallel).map_err(|e| e.to_string()),
            Err("anchor reference is degenerate: parallel to the axis".into())
        );
        let zero_axis = Anchor::Spatial(SpatialAnchor {
            axis: Vec3::ZERO,
            ..VALVE
        });
        assert!(matches!(
            c.check(&zero_axis),
            Err(SpecError::DegenerateAnchor { field: "axis", .. })
        ));
        let inf_centre = Anchor::Spatial(SpatialAnchor {
            centre: Vec3::new(0.0, f32::INFINITY, 0.0),
            ..VALVE
        });
        assert!(c.check(&inf_centre).is_err());
        // The geometry helpers do not panic on them either.
        let SymbolSpec::Area(area_spec) = a else {
            unreachable!()
        };
        let _ = area_spec.required_heading(&PlanarAnchor {
            normal: Vec2::ZERO,
            ..LETTER
        });
        let SymbolSpec::Cone(cone_spec) = c else {
            unreachable!()
        };
        let _ = cone_spec.centre(&SpatialAnchor {
            axis: Vec3::ZERO,
            ..VALVE
        });
    }

    #[test]
    fn validation_names_the_field() {
        let ranges = SpecRanges::default();
        assert!(area(1.0, -60.0, 1.0).validate(&ranges).is_ok());
        assert!(area(4.0, 60.0, 1.0).validate(&ranges).is_ok());
        let field_of = |spec: SymbolSpec| match spec.validate(&ranges) {
            Err(SpecError::OutOfRange { field, .. }) => Some(("range", field)),
            Err(SpecError::NonFinite { field }) => Some(("finite", field)),
            _ => None,
        };
        assert_eq!(field_of(area(0.9, 0.0, 1.0)), Some(("range", "d")));
        assert_eq!(field_of(area(2.0, 61.0, 1.0)), Some(("range", "theta_deg")));
        assert_eq!(field_of(area(2.0, 0.0, 1.1)), Some(("range", "r_d")));
        assert_eq!(field_of(area(f32::NAN, 0.0, 1.0)), Some(("finite", "d")));
        assert_eq!(
            field_of(area(2.0, f32::INFINITY, 1.0)),
            Some(("finite", "theta_deg"))
        );
        assert_eq!(field_of(cone(0.7, 0.1, 0.0, 0.15)), Some(("range", "d")));
        assert_eq!(field_of(cone(0.4, -0.1, 0.0, 0.15)), Some(("range", "r_c")));
        assert_eq!(
            field_of(cone(0.4, 0.1, 181.0, 0.15)),
            Some(("range", "theta_deg"))
        );
        assert_eq!(field_of(cone(0.4, 0.1, 0.0, 0.2)), Some(("range", "r_d")));
        assert_eq!(
            field_of(cone(0.4, 0.1, 0.0, f32::NEG_INFINITY)),
            Some(("finite", "r_d"))
        );
        assert_eq!(
            field_of(SymbolSpec::Reach(ReachSpec { distance: 2.0 })),
            Some(("range", "distance"))
        );
        assert_eq!(
            field_of(SymbolSpec::Reach(ReachSpec { distance: f32::NAN })),
            Some(("finite", "distance"))
        );
        assert_eq!(
            area(5.0, 0.0, 1.0)
                .validate(&ranges)
                .map_err(|e| e.to_string()),
            Err("d = 5 is outside [1, 4]".into())
        );
        assert_eq!(
            cone(0.4, 0.1, -200.0, 0.15)
                .validate(&ranges)
                .map_err(|e| e.to_string()),
            Err("theta_deg = -200 is outside [-180, 180]".into())
        );
    }

    #[test]
    fn sampling_stays_in_range_and_is_deterministic() {
        let ranges = SpecRanges::default();
        for kind in SpecKind::ALL {
            let draw = |seed| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                (0..500)
                    .map(|_| ranges.sample(kind, &mut rng))
                    .collect::<Vec<_>>()
            };
            let a = draw(42);
            assert_eq!(a, draw(42), "{kind}");
            for spec in &a {
                assert_eq!(spec.kind(), kind);
                assert_eq!(spec.validate(&ranges), Ok(()), "{spec:?}");
            }
            if kind != SpecKind::Reach {
                assert_ne!(a, draw(43), "{kind}");
            }
        }
        // Fixed fields come out exactly.
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..50 {
            let SymbolSpec::Area(a) = ranges.sample(SpecKind::Area, &mut rng) else {
                panic!("kind")
            };
            assert_eq!(a.r_d, 1.0);
            let SymbolSpec::Cone(c) = ranges.sample(SpecKind::Cone, &mut rng) else {
                panic!("kind")
            };
            assert_eq!(c.r_d, 0.15);
        }
    }

    #[test]
    fn sampling_draws_one_word_per_field() {
        let ranges = SpecRanges::default();
        for (kind, fields) in [
            (SpecKind::Area, 3),
            (SpecKind::Cone, 4),
            (SpecKind::Reach, 1),
        ] {
            let mut a = ChaCha8Rng::seed_from_u64(5);
            let mut b = ChaCha8Rng::seed_from_u64(5);
            ranges.sample(kind, &mut a);
            for _ in 0..fields {
                rand::RngCore::next_u32(&mut b);
            }
            assert_eq!(
                rand::RngCore::next_u32(&mut a),
                rand::RngCore::next_u32(&mut b)
            );
        }
        // The draws map to the fields in declaration order.
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut words = ChaCha8Rng::seed_from_u64(9);
        let SymbolSpec::Cone(c) = ranges.sample(SpecKind::Cone, &mut rng) else {
            panic!("kind")
        };
        assert_eq!(c.d, crate::uniform(&mut words, 0.2, 0.6));
        assert_eq!(c.r_c, crate::uniform(&mut words, 0.0, 0.3));
        assert_eq!(c.theta_deg, crate::uniform(&mut words, -180.0, 180.0));
    }

    #[test]
    fn to_vector_layout() {
        let ranges = SpecRanges::default();
        assert_eq!(
            area(1.0, -60.0, 1.0).to_vector(&ranges),
            [-1.0, -1.0, 0.0, 0.0, 0.0]
        );
        assert_eq!(
            area(4.0, 60.0, 1.0).to_vector(&ranges),
            [1.0, 1.0, 0.0, 0.0, 0.0]
        );
        assert_eq!(
            area(2.5, 30.0, 1.0).to_vector(&ranges),
            [0.0, 0.5, 0.0, 0.0, 0.0]
        );
        let v = cone(0.6, 0.0, 90.0, 0.15).to_vector(&ranges);
        assert!((v[0] - 1.0).abs() < 1e-6);
        assert_eq!(v[1], -1.0);
        assert!((v[2] - 1.0).abs() < 1e-6 && v[3].abs() < 1e-6);
        assert_eq!(v[4], 0.0);
        let v = cone(0.2, 0.3, 180.0, 0.15).to_vector(&ranges);
        assert!((v[0] + 1.0).abs() < 1e-6 && (v[1] - 1.0).abs() < 1e-6);
        assert!(v[2].abs() < 1e-6 && (v[3] + 1.0).abs() < 1e-6);
        // θ = ±180° encode the same.
        let w = cone(0.2, 0.3, -180.0, 0.15).to_vector(&ranges);
        assert!((v[2] - w[2]).abs() < 1e-6 && v[3] == w[3]);
        assert_eq!(
            SymbolSpec::Reach(ReachSpec { distance: 1.35 }).to_vector(&ranges),
            [0.0; SPEC_DIM]
        );
        let mut wide = ranges;
        wide.reach.distance = crate::Range::new(1.0, 2.0);
        assert_eq!(
            SymbolSpec::Reach(ReachSpec { distance: 2.0 }).to_vector(&wide),
            [1.0, 0.0, 0.0, 0.0, 0.0]
        );
        // A variable r_d is normalised too.
        wide.area.r_d = crate::Range::new(0.5, 1.5);
        assert_eq!(area(2.5, 0.0, 1.5).to_vector(&wide)[2], 1.0);
    }

    #[test]
    fn serde_round_trip_internally_tagged() {
        let specs = [
            area(2.5, -12.5, 1.0),
            cone(0.4, 0.15, 90.0, 0.15),
            SymbolSpec::Reach(ReachSpec { distance: 1.35 }),
        ];
        for spec in specs {
            let json = serde_json::to_string(&spec).unwrap();
            let back: SymbolSpec = serde_json::from_str(&json).unwrap();
            assert_eq!(back, spec, "{json}");
        }
        assert_eq!(
            serde_json::to_value(area(2.5, 0.0, 1.0)).unwrap(),
            serde_json::json!({"kind": "area", "d": 2.5, "theta_deg": 0.0, "r_d": 1.0})
        );
        let reach: SymbolSpec =
            serde_json::from_str(r#"{"kind": "reach", "distance": 1.25}"#).unwrap();
        assert_eq!(reach, SymbolSpec::Reach(ReachSpec { distance: 1.25 }));
        assert!(serde_json::from_str::<SymbolSpec>(r#"{"kind": "disc", "d": 1}"#).is_err());
        assert!(serde_json::from_str::<SymbolSpec>(r#"{"kind": "area", "d": 1}"#).is_err());
        // Anchors, poses and targets round-trip as well.
        let anchor = Anchor::Spatial(VALVE);
        let json = serde_json::to_string(&anchor).unwrap();
        assert_eq!(serde_json::from_str::<Anchor>(&json).unwrap(), anchor);
        let pose = planar(1.0, 2.0, 45.0);
        let json = serde_json::to_string(&pose).unwrap();
        assert_eq!(serde_json::from_str::<Pose>(&json).unwrap(), pose);
        assert_eq!(serde_json::to_string(&SpecKind::Cone).unwrap(), r#""cone""#);
    }

    #[test]
    fn clamp_brings_dragged_values_into_range() {
        let ranges = SpecRanges::default();
        assert_eq!(ranges.clamp(&area(9.0, -100.0, 0.3)), area(4.0, -60.0, 1.0));
        assert_eq!(
            ranges.clamp(&cone(f32::NAN, 1.0, 500.0, f32::INFINITY)),
            cone(0.2, 0.3, 180.0, 0.15)
        );
        assert_eq!(
            ranges.clamp(&SymbolSpec::Reach(ReachSpec { distance: 0.0 })),
            SymbolSpec::Reach(ReachSpec { distance: 1.35 })
        );
        let inside = area(2.0, 10.0, 1.0);
        assert_eq!(ranges.clamp(&inside), inside);
        for spec in [
            area(f32::NAN, f32::NAN, f32::NAN),
            cone(-1.0, -1.0, -1e9, 0.0),
        ] {
            assert_eq!(ranges.clamp(&spec).validate(&ranges), Ok(()));
        }
    }

    #[test]
    fn middle_of_the_papers_ranges() {
        let ranges = SpecRanges::default();
        assert_eq!(ranges.middle(SpecKind::Area), area(2.5, 0.0, 1.0));
        let SymbolSpec::Cone(c) = ranges.middle(SpecKind::Cone) else {
            panic!("kind")
        };
        assert!((c.d - 0.4).abs() < 1e-6 && (c.r_c - 0.15).abs() < 1e-6);
        assert_eq!((c.theta_deg, c.r_d), (0.0, 0.15));
        for kind in SpecKind::ALL {
            assert_eq!(ranges.middle(kind).kind(), kind);
            assert_eq!(ranges.middle(kind).validate(&ranges), Ok(()));
        }
    }

    #[test]
    fn target_helpers() {
        let spec = area(2.0, 0.0, 1.0);
        let t = spec.target(&Anchor::Planar(LETTER)).unwrap();
        assert_eq!(t.radius(), 1.0);
        let d = t.signed_distance(&planar(2.0, 8.0, 0.0)).unwrap();
        assert!((d - 2.0).abs() < 1e-5);
        let e = t.heading_error(&planar(2.0, 5.0, 170.0)).unwrap();
        assert!((e - radians(-10.0)).abs() < 1e-5);
        assert_eq!(
            t.signed_distance(&Pose::Spatial {
                position: Vec3::ZERO
            }),
            None
        );
        assert_eq!(HEADING_TOLERANCE_RAD, radians(HEADING_TOLERANCE_DEG));
    }

    #[test]
    fn specs_read_from_values_in_field_order_and_count_is_checked() {
        let area = SymbolSpec::from_values(SpecKind::Area, &[2.5, 30.0, 1.0]).unwrap();
        assert_eq!(
            area,
            SymbolSpec::Area(AreaSpec {
                d: 2.5,
                theta_deg: 30.0,
                r_d: 1.0
            })
        );
        let cone = SymbolSpec::from_values(SpecKind::Cone, &[0.4, 0.1, -90.0, 0.15]).unwrap();
        assert!(matches!(cone, SymbolSpec::Cone(c) if c.r_c == 0.1 && c.theta_deg == -90.0));
        let err = SymbolSpec::from_values(SpecKind::Cone, &[0.4, 0.1]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "a cone spec has 4 values (d, r_c, theta_deg, r_d), got 2"
        );
    }
}
