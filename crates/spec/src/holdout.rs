//! Held-out specs: a region of the spec space that training never draws from, so that
//! evaluating inside it measures generalisation to specifications never seen.
//!
//! The spec space is continuous, so "unseen" needs a region: a closed θ interval per spec kind
//! ([`Holdout`]). A [`SpecRegion`] says where draws come from: everywhere, outside the
//! held-out region (training and curriculum tests), or only inside it (`siams eval
//! --holdout`). Reach specs have nothing to adjust and are never held out.
//!
//! ```text
//!  area θ:  −60°                  20°  40°        60°      training draws: [−60, 20) ∪ (40, 60]
//!            ├─────────────────────┼████┼──────────┤        held out:       [20, 40]
//! ```
//!
//! Draws keep the ranges' RNG discipline: one [`uniform`] draw per field, whatever the region,
//! so the RNG stream advances the same way in every region.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::{
    AreaSpec, ConeSpec, Range, ReachSpec, SpecError, SpecKind, SpecRanges, SymbolSpec, uniform,
};

/// The region of each spec kind held out from training: a closed θ interval (degrees) for 2D
/// detectable areas and one for 3D cones; `None` holds nothing of that kind out.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Holdout {
    /// Held-out θ of the letters' detectable areas (degrees).
    pub area_theta_deg: Option<Range>,
    /// Held-out θ of the arm's cones (degrees).
    pub cone_theta_deg: Option<Range>,
}

impl Default for Holdout {
    /// The experiments' held-out region: letters θ ∈ [20°, 40°], cones θ ∈ [60°, 120°].
    fn default() -> Self {
        Holdout {
            area_theta_deg: Some(Range::new(20.0, 40.0)),
            cone_theta_deg: Some(Range::new(60.0, 120.0)),
        }
    }
}

/// Where spec draws come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpecRegion {
    /// Anywhere in the ranges.
    #[default]
    All,
    /// Anywhere in the ranges except the held-out region (training, curriculum tests).
    Outside(Holdout),
    /// Only inside the held-out region (evaluation on unseen specs).
    Inside(Holdout),
}

impl Holdout {
    /// The held-out θ interval of `kind`, if any.
    pub fn theta_deg(&self, kind: SpecKind) -> Option<Range> {
        match kind {
            SpecKind::Area => self.area_theta_deg,
            SpecKind::Cone => self.cone_theta_deg,
            SpecKind::Reach => None,
        }
    }

    /// Whether `spec` lies in the held-out region.
    pub fn contains(&self, spec: &SymbolSpec) -> bool {
        let theta = match spec {
            SymbolSpec::Area(s) => s.theta_deg,
            SymbolSpec::Cone(s) => s.theta_deg,
            SymbolSpec::Reach(_) => return false,
        };
        self.theta_deg(spec.kind())
            .is_some_and(|held| held.contains(theta))
    }

    /// Checks the region against `ranges`: each interval finite, ordered, inside its θ range,
    /// and leaving some of that range to train on. Errors name the field.
    pub fn validate(&self, ranges: &SpecRanges) -> Result<(), SpecError> {
        let kinds = [
            (
                "holdout.area_theta_deg",
                self.area_theta_deg,
                ranges.area.theta_deg,
            ),
            (
                "holdout.cone_theta_deg",
                self.cone_theta_deg,
                ranges.cone.theta_deg,
            ),
        ];
        for (field, held, range) in kinds {
            let Some(held) = held else { continue };
            held.check_range(field, false)?;
            let invalid = |reason| SpecError::InvalidRange {
                field,
                min: held.min,
                max: held.max,
                reason,
            };
            if held.min < range.min || held.max > range.max {
                return Err(invalid("the held-out interval must lie inside the θ range"));
            }
            if held.max - held.min >= range.max - range.min {
                return Err(invalid("the held-out interval leaves nothing to train on"));
            }
        }
        Ok(())
    }
}

impl SpecRegion {
    /// Whether `spec` may be drawn in this region.
    pub fn contains(&self, spec: &SymbolSpec) -> bool {
        match self {
            SpecRegion::All => true,
            SpecRegion::Outside(h) => !h.contains(spec),
            SpecRegion::Inside(h) => h.contains(spec) || h.theta_deg(spec.kind()).is_none(),
        }
    }
}

/// θ drawn in `region` for a spec of `kind` whose θ range is `range`: one [`uniform`] draw.
fn theta_in<R: Rng + ?Sized>(
    rng: &mut R,
    range: Range,
    kind: SpecKind,
    region: &SpecRegion,
) -> f32 {
    let held = match region {
        SpecRegion::All => None,
        SpecRegion::Outside(h) | SpecRegion::Inside(h) => h.theta_deg(kind),
    };
    match (region, held) {
        (SpecRegion::Inside(_), Some(held)) => uniform(rng, held.min, held.max),
        (SpecRegion::Outside(_), Some(held)) => {
            // One draw over the total length left, then skip over the held-out interval.
            let width = held.max - held.min;
            let x = uniform(rng, range.min, range.max - width);
            if x >= held.min { x + width } else { x }
        }
        _ => uniform(rng, range.min, range.max),
    }
}

impl SpecRanges {
    /// Draws a spec of `kind` uniformly from the ranges (the paper's `τ_{c_p}`): one
    /// [`crate::uniform`] draw per field in declaration order — area d, θ, r_d; cone d, r_c,
    /// θ, r_d; reach distance — fixed fields included, so the RNG stream advances the same
    /// whatever the ranges.
    pub fn sample<R: Rng + ?Sized>(&self, kind: SpecKind, rng: &mut R) -> SymbolSpec {
        self.sample_in(kind, &SpecRegion::All, rng)
    }

    /// [`SpecRanges::sample`] restricted to `region`: the same draws in the same order, with θ
    /// drawn outside or inside the held-out interval. A kind with nothing held out is drawn
    /// from its whole range in every region.
    pub fn sample_in<R: Rng + ?Sized>(
        &self,
        kind: SpecKind,
        region: &SpecRegion,
        rng: &mut R,
    ) -> SymbolSpec {
        match kind {
            SpecKind::Area => {
                let r = &self.area;
                let d = r.d.sample(rng);
                let theta_deg = theta_in(rng, r.theta_deg, kind, region);
                let r_d = r.r_d.sample(rng);
                SymbolSpec::Area(AreaSpec { d, theta_deg, r_d })
            }
            SpecKind::Cone => {
                let r = &self.cone;
                let d = r.d.sample(rng);
                let r_c = r.r_c.sample(rng);
                let theta_deg = theta_in(rng, r.theta_deg, kind, region);
                let r_d = r.r_d.sample(rng);
                SymbolSpec::Cone(ConeSpec {
                    d,
                    r_c,
                    theta_deg,
                    r_d,
                })
            }
            SpecKind::Reach => SymbolSpec::Reach(ReachSpec {
                distance: self.reach.distance.sample(rng),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use rand::{RngCore, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    fn theta(spec: &SymbolSpec) -> f32 {
        match spec {
            SymbolSpec::Area(s) => s.theta_deg,
            SymbolSpec::Cone(s) => s.theta_deg,
            SymbolSpec::Reach(_) => f32::NAN,
        }
    }

    #[test]
    fn draws_respect_the_region_and_cover_it() {
        let ranges = SpecRanges::default();
        let holdout = Holdout::default();
        holdout.validate(&ranges).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for kind in [SpecKind::Area, SpecKind::Cone] {
            let held = holdout.theta_deg(kind).unwrap();
            let outside: Vec<SymbolSpec> = (0..4000)
                .map(|_| ranges.sample_in(kind, &SpecRegion::Outside(holdout), &mut rng))
                .collect();
            assert!(
                outside
                    .iter()
                    .all(|s| !holdout.contains(s) && s.validate(&ranges).is_ok())
            );
            // Both sides of the held-out interval are trained on.
            assert!(outside.iter().any(|s| theta(s) < held.min - 1.0));
            assert!(outside.iter().any(|s| theta(s) > held.max + 1.0));
            let inside: Vec<SymbolSpec> = (0..1000)
                .map(|_| ranges.sample_in(kind, &SpecRegion::Inside(holdout), &mut rng))
                .collect();
            assert!(
                inside
                    .iter()
                    .all(|s| holdout.contains(s) && s.validate(&ranges).is_ok())
            );
        }
        let reach = ranges.sample_in(SpecKind::Reach, &SpecRegion::Inside(holdout), &mut rng);
        assert!(!holdout.contains(&reach));
        assert!(
            SpecRegion::Inside(holdout).contains(&reach),
            "nothing to hold out"
        );
    }

    #[test]
    fn every_region_advances_the_rng_alike() {
        let ranges = SpecRanges::default();
        let regions = [
            SpecRegion::All,
            SpecRegion::Outside(Holdout::default()),
            SpecRegion::Inside(Holdout::default()),
        ];
        let next: Vec<u32> = regions
            .iter()
            .map(|region| {
                let mut rng = ChaCha8Rng::seed_from_u64(4);
                ranges.sample_in(SpecKind::Cone, region, &mut rng);
                rng.next_u32()
            })
            .collect();
        assert!(next.iter().all(|&n| n == next[0]));
    }

    #[test]
    fn bad_regions_name_their_field() {
        let ranges = SpecRanges::default();
        let wide = Holdout {
            area_theta_deg: Some(Range::new(-60.0, 60.0)),
            cone_theta_deg: None,
        };
        let err = wide.validate(&ranges).unwrap_err().to_string();
        assert!(
            err.contains("holdout.area_theta_deg") && err.contains("nothing to train"),
            "{err}"
        );
        let outside = Holdout {
            area_theta_deg: None,
            cone_theta_deg: Some(Range::new(100.0, 200.0)),
        };
        let err = outside.validate(&ranges).unwrap_err().to_string();
        assert!(err.contains("holdout.cone_theta_deg"), "{err}");
        let nan = Holdout {
            area_theta_deg: Some(Range {
                min: f32::NAN,
                max: 1.0,
            }),
            cone_theta_deg: None,
        };
        assert!(nan.validate(&ranges).is_err());
    }
}
