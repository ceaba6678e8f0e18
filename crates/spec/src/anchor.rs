//! The geometry the environment supplies per symbol ([`Anchor`]) and the agent's state as far as
//! the evaluation functions need it ([`Pose`]).

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

use crate::{AnchorKind, SpecError};

/// Below this squared length a direction vector counts as zero.
const MIN_DIRECTION_LENGTH_SQUARED: f32 = 1e-12;

/// Below this length the part of a spatial anchor's `reference` orthogonal to its `axis` (both
/// normalised first) counts as zero: the reference is (nearly) parallel to the axis.
pub const MIN_REFERENCE_ORTHOGONAL: f32 = 1e-3;

/// A symbol's anchor on the floor plane, e.g. a letter on a wall or a box.
///
/// ```text
///        wall
///   ─────────■───────   ■ = position (the letter)
///            │
///            ▼ normal (unit, pointing into the room)
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanarAnchor {
    /// The anchor's position on the floor (x, y), metres.
    pub position: Vec2,
    /// The anchor's unit facing normal (into the room). Area specs measure θ from it; reach
    /// specs ignore it. It is normalised before use, so only its direction matters.
    pub normal: Vec2,
}

/// A symbol's anchor in the arm's 3D world: an object with a centre, an axis and a reference
/// direction.
///
/// ```text
///          axis (unit)
///           ▲
///           │
///           ● centre ──► reference (unit, ⟂ axis; θ = 0)
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpatialAnchor {
    /// The object's centre, metres.
    pub centre: Vec3,
    /// The object's unit axis (the cone's height points along it). Normalised before use.
    pub axis: Vec3,
    /// The unit reference direction ⟂ `axis` where θ = 0. Before use it is normalised and made
    /// exactly orthogonal to `axis` (its component along the axis is dropped), so a slightly
    /// skew reference is fine; one within [`MIN_REFERENCE_ORTHOGONAL`] of parallel is rejected.
    pub reference: Vec3,
}

/// A symbol's anchor: planar (navigation) or spatial (arm).
///
/// serde: externally tagged, `{"Planar": {...}}` / `{"Spatial": {...}}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Anchor {
    /// An anchor on the floor plane.
    Planar(PlanarAnchor),
    /// An anchor in 3D.
    Spatial(SpatialAnchor),
}

impl Anchor {
    /// The anchor's kind.
    pub fn kind(&self) -> AnchorKind {
        match self {
            Anchor::Planar(_) => AnchorKind::Planar,
            Anchor::Spatial(_) => AnchorKind::Spatial,
        }
    }
}

impl PlanarAnchor {
    /// Checks that the position is finite.
    pub(crate) fn check_position(&self) -> Result<(), SpecError> {
        if self.position.is_finite() {
            Ok(())
        } else {
            Err(SpecError::DegenerateAnchor {
                field: "position",
                reason: "not a finite point",
            })
        }
    }

    /// The normal, normalised; an error when it is not finite or zero.
    pub(crate) fn unit_normal(&self) -> Result<Vec2, SpecError> {
        unit2(self.normal, "normal")
    }
}

impl SpatialAnchor {
    /// Checks the anchor and returns its orthonormal frame `(axis, reference, binormal)` with
    /// `binormal = axis × reference` (θ = +90°, right-hand rule about the axis).
    pub(crate) fn frame(&self) -> Result<(Vec3, Vec3, Vec3), SpecError> {
        if !self.centre.is_finite() {
            return Err(SpecError::DegenerateAnchor {
                field: "centre",
                reason: "not a finite point",
            });
        }
        let axis = unit3(self.axis, "axis")?;
        let reference = unit3(self.reference, "reference")?;
        let orthogonal = reference - axis * axis.dot(reference);
        let length = orthogonal.length();
        if length.is_nan() || length < MIN_REFERENCE_ORTHOGONAL {
            return Err(SpecError::DegenerateAnchor {
                field: "reference",
                reason: "parallel to the axis",
            });
        }
        let reference = orthogonal / length;
        Ok((axis, reference, axis.cross(reference)))
    }
}

/// The length of a vector that is finite and long enough to normalise, else the error for
/// `field`.
fn normalisable_length(finite: bool, l2: f32, field: &'static str) -> Result<f32, SpecError> {
    if !finite {
        return Err(SpecError::DegenerateAnchor {
            field,
            reason: "not a finite vector",
        });
    }
    if l2 > MIN_DIRECTION_LENGTH_SQUARED && l2.is_finite() {
        Ok(libm::sqrtf(l2))
    } else {
        Err(SpecError::DegenerateAnchor {
            field,
            reason: "zero length (or too long to normalise)",
        })
    }
}

fn unit2(v: Vec2, field: &'static str) -> Result<Vec2, SpecError> {
    Ok(v / normalisable_length(v.is_finite(), v.length_squared(), field)?)
}

fn unit3(v: Vec3, field: &'static str) -> Result<Vec3, SpecError> {
    Ok(v / normalisable_length(v.is_finite(), v.length_squared(), field)?)
}

/// The agent's state as far as the evaluation functions ψ need it.
///
/// serde: externally tagged, `{"Planar": {"position": [x, y], "heading": h}}` /
/// `{"Spatial": {"position": [x, y, z]}}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Pose {
    /// A navigation agent on the floor plane.
    Planar {
        /// Position (x, y), metres.
        position: Vec2,
        /// Heading in radians, counter-clockwise from +x; any real value (it is wrapped).
        heading: f32,
    },
    /// The arm's end effector (camera) in 3D.
    Spatial {
        /// Position (x, y, z), metres.
        position: Vec3,
    },
}

impl Pose {
    /// The pose's kind.
    pub fn kind(&self) -> AnchorKind {
        match self {
            Pose::Planar { .. } => AnchorKind::Planar,
            Pose::Spatial { .. } => AnchorKind::Spatial,
        }
    }
}

/// Degrees to radians, with one multiplication (deterministic everywhere).
pub(crate) fn radians(degrees: f32) -> f32 {
    degrees * (core::f32::consts::PI / 180.0)
}

/// `a - b` wrapped into `[-π, π]` (IEEE remainder, exact), radians.
pub fn angle_difference(a: f32, b: f32) -> f32 {
    libm::remainderf(a - b, core::f32::consts::TAU)
}

/// `v` rotated counter-clockwise by `angle` radians (libm's sin/cos).
pub(crate) fn rotate(v: Vec2, angle: f32) -> Vec2 {
    let (s, c) = libm::sincosf(angle);
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}
