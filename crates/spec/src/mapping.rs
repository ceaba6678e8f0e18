//! The specification-aware symbol mapping `E_c(s, C)` of one episode.

use siams_ltl::{Prop, PropSet};

use crate::{Anchor, Pose, SpecError, SpecRanges, SymbolSpec, Target};

/// One symbol of an episode: its proposition, the geometry the environment anchors it to, and
/// its mapping specification `c_p`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Binding {
    /// The proposition this binding makes true.
    pub prop: Prop,
    /// Where the symbol's object is.
    pub anchor: Anchor,
    /// The symbol's mapping specification.
    pub spec: SymbolSpec,
}

/// The specification-aware symbol mapping `E_c(s, C)`: a list of [`Binding`]s, each checked
/// against its anchor and the ranges when it enters, with its detectable region computed once.
///
/// Each proposition has at most one binding; two propositions may share one anchor with
/// different specs (navigation scenario 2 checks each letter twice). Every change is
/// all-or-nothing: a rejected spec or anchor leaves the mapping as it was.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecMapping {
    bindings: Vec<Binding>,
    /// `targets[i]` is `bindings[i].spec`'s region for `bindings[i].anchor`.
    targets: Vec<Target>,
}

impl SpecMapping {
    /// A mapping from `bindings`, in their order. Fails on the first binding whose spec does
    /// not fit its anchor ([`SymbolSpec::check`]) or lies outside `ranges`
    /// ([`SymbolSpec::validate`]), or whose proposition is already bound
    /// ([`SpecError::DuplicateProp`]).
    pub fn new(bindings: Vec<Binding>, ranges: &SpecRanges) -> Result<Self, SpecError> {
        let mut targets = Vec::with_capacity(bindings.len());
        for (i, b) in bindings.iter().enumerate() {
            if bindings[..i].iter().any(|earlier| earlier.prop == b.prop) {
                return Err(SpecError::DuplicateProp {
                    index: b.prop.index(),
                });
            }
            targets.push(admit(&b.anchor, &b.spec, ranges)?);
        }
        Ok(SpecMapping { bindings, targets })
    }

    /// `E_c(s, C)`: the propositions whose spec `pose` satisfies. Allocation-free.
    pub fn evaluate(&self, pose: &Pose) -> PropSet {
        let mut set = PropSet::EMPTY;
        for (b, t) in self.bindings.iter().zip(&self.targets) {
            if t.contains(pose) {
                set.insert(b.prop);
            }
        }
        set
    }

    /// The bindings, in the order given.
    pub fn bindings(&self) -> &[Binding] {
        &self.bindings
    }

    /// The binding of `prop`, if any.
    pub fn binding(&self, prop: Prop) -> Option<&Binding> {
        self.bindings.iter().find(|b| b.prop == prop)
    }

    /// The detectable region of `prop`'s binding, if any.
    pub fn target(&self, prop: Prop) -> Option<&Target> {
        self.position(prop).map(|i| &self.targets[i])
    }

    /// The detectable regions, in binding order.
    pub fn targets(&self) -> &[Target] {
        &self.targets
    }

    /// How many bindings there are.
    pub fn len(&self) -> usize {
        self.bindings.len()
    }

    /// Whether there are no bindings.
    pub fn is_empty(&self) -> bool {
        self.bindings.is_empty()
    }

    /// The propositions bound, as a set.
    pub fn props(&self) -> PropSet {
        self.bindings.iter().map(|b| b.prop).collect()
    }

    /// Replaces `prop`'s spec (e.g. dragged in the page, or resampled at reset). A spec that
    /// does not fit the anchor or the ranges, or an unbound `prop`, changes nothing.
    pub fn set_spec(
        &mut self,
        prop: Prop,
        spec: SymbolSpec,
        ranges: &SpecRanges,
    ) -> Result<(), SpecError> {
        let i = self.position(prop).ok_or(SpecError::UnknownProp {
            index: prop.index(),
        })?;
        let target = admit(&self.bindings[i].anchor, &spec, ranges)?;
        self.bindings[i].spec = spec;
        self.targets[i] = target;
        Ok(())
    }

    /// Replaces `prop`'s anchor (e.g. an object placed elsewhere at reset). An anchor the spec
    /// does not fit, or an unbound `prop`, changes nothing.
    pub fn set_anchor(&mut self, prop: Prop, anchor: Anchor) -> Result<(), SpecError> {
        let i = self.position(prop).ok_or(SpecError::UnknownProp {
            index: prop.index(),
        })?;
        let target = self.bindings[i].spec.try_target(&anchor)?;
        self.bindings[i].anchor = anchor;
        self.targets[i] = target;
        Ok(())
    }

    fn position(&self, prop: Prop) -> Option<usize> {
        self.bindings.iter().position(|b| b.prop == prop)
    }
}

/// Checks `spec` against `anchor` and `ranges`; its region when both pass.
fn admit(anchor: &Anchor, spec: &SymbolSpec, ranges: &SpecRanges) -> Result<Target, SpecError> {
    let target = spec.try_target(anchor)?;
    spec.validate(ranges)?;
    Ok(target)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{AreaSpec, ConeSpec, PlanarAnchor, ReachSpec, SpatialAnchor};
    use glam::{Vec2, Vec3};
    use siams_ltl::Store;

    struct Fixture {
        ranges: SpecRanges,
        blue: Prop,
        left_near: Prop,
        left_far: Prop,
        meter: Prop,
        letter: PlanarAnchor,
        mapping: SpecMapping,
    }

    fn area(d: f32, theta_deg: f32) -> SymbolSpec {
        SymbolSpec::Area(AreaSpec {
            d,
            theta_deg,
            r_d: 1.0,
        })
    }

    fn fixture() -> Fixture {
        let mut store = Store::new();
        let blue = store.prop("reach_bluebox").unwrap();
        let left_near = store.prop("check_letter_left_1").unwrap();
        let left_far = store.prop("check_letter_left_2").unwrap();
        let meter = store.prop("read_meter").unwrap();
        let ranges = SpecRanges::default();
        let letter = PlanarAnchor {
            position: Vec2::new(0.0, 5.0),
            normal: Vec2::X,
        };
        let mapping = SpecMapping::new(
            vec![
                Binding {
                    prop: blue,
                    anchor: Anchor::Planar(PlanarAnchor {
                        position: Vec2::new(8.0, 8.0),
                        normal: Vec2::ZERO,
                    }),
                    spec: SymbolSpec::Reach(ReachSpec { distance: 1.35 }),
                },
                // The same letter twice, with different specs.
                Binding {
                    prop: left_near,
                    anchor: Anchor::Planar(letter),
                    spec: area(1.0, 0.0),
                },
                Binding {
                    prop: left_far,
                    anchor: Anchor::Planar(letter),
                    spec: area(4.0, 0.0),
                },
            ],
            &ranges,
        )
        .unwrap();
        Fixture {
            ranges,
            blue,
            left_near,
            left_far,
            meter,
            letter,
            mapping,
        }
    }

    fn at(x: f32, y: f32, heading: f32) -> Pose {
        Pose::Planar {
            position: Vec2::new(x, y),
            heading,
        }
    }

    const FACING_LEFT_WALL: f32 = core::f32::consts::PI;

    #[test]
    fn two_props_share_one_anchor_with_different_specs() {
        let f = fixture();
        let near = f.mapping.evaluate(&at(1.0, 5.0, FACING_LEFT_WALL));
        assert!(near.contains(f.left_near) && !near.contains(f.left_far));
        assert_eq!(near.len(), 1);
        let far = f.mapping.evaluate(&at(4.0, 5.0, FACING_LEFT_WALL));
        assert!(far.contains(f.left_far) && !far.contains(f.left_near));
        // Discs at d = 1 and d = 4 (r_d = 1) are disjoint; move the far one to d = 2 and both
        // hold where they overlap.
        let mut m = f.mapping.clone();
        m.set_spec(f.left_far, area(2.0, 0.0), &f.ranges).unwrap();
        let both = m.evaluate(&at(1.5, 5.0, FACING_LEFT_WALL));
        assert!(both.contains(f.left_near) && both.contains(f.left_far));
        // Facing away, neither.
        assert!(m.evaluate(&at(1.5, 5.0, 0.0)).is_empty());
    }

    #[test]
    fn evaluate_collects_every_true_prop() {
        let f = fixture();
        let sigma = f.mapping.evaluate(&at(7.5, 7.5, 0.3));
        assert_eq!(sigma.iter().collect::<Vec<_>>(), vec![f.blue]);
        assert!(f.mapping.evaluate(&at(5.0, 1.0, 0.0)).is_empty());
        // A spatial pose satisfies no planar binding.
        assert!(
            f.mapping
                .evaluate(&Pose::Spatial {
                    position: Vec3::new(8.0, 8.0, 0.0)
                })
                .is_empty()
        );
        // A NaN pose satisfies nothing and does not panic.
        assert!(f.mapping.evaluate(&at(f32::NAN, 5.0, f32::NAN)).is_empty());
        assert_eq!(f.mapping.props().len(), 3);
        assert_eq!(f.mapping.len(), 3);
        assert!(!f.mapping.is_empty());
    }

    #[test]
    fn evaluate_agrees_with_holds() {
        let f = fixture();
        for i in 0..40 {
            for j in 0..40 {
                for k in 0..12 {
                    let pose = at(
                        i as f32 * 0.25,
                        j as f32 * 0.25,
                        k as f32 * core::f32::consts::FRAC_PI_6,
                    );
                    let sigma = f.mapping.evaluate(&pose);
                    for b in f.mapping.bindings() {
                        assert_eq!(sigma.contains(b.prop), b.spec.holds(&b.anchor, &pose));
                    }
                }
            }
        }
    }

    #[test]
    fn lookups() {
        let f = fixture();
        assert_eq!(f.mapping.bindings().len(), 3);
        assert_eq!(
            f.mapping.binding(f.left_far).map(|b| b.spec),
            Some(area(4.0, 0.0))
        );
        assert!(f.mapping.binding(f.meter).is_none());
        assert!(f.mapping.target(f.meter).is_none());
        assert_eq!(f.mapping.target(f.blue).map(|t| t.radius()), Some(1.35));
        assert_eq!(f.mapping.targets().len(), 3);
    }

    #[test]
    fn new_rejects_bad_bindings() {
        let f = fixture();
        let ranges = SpecRanges::default();
        let binding = |prop, spec| Binding {
            prop,
            anchor: Anchor::Planar(f.letter),
            spec,
        };
        assert_eq!(
            SpecMapping::new(
                vec![
                    binding(f.left_near, area(1.0, 0.0)),
                    binding(f.left_near, area(2.0, 0.0)),
                ],
                &ranges,
            ),
            Err(SpecError::DuplicateProp {
                index: f.left_near.index()
            })
        );
        assert_eq!(
            SpecMapping::new(vec![binding(f.left_near, area(5.0, 0.0))], &ranges),
            Err(SpecError::OutOfRange {
                field: "d",
                value: 5.0,
                min: 1.0,
                max: 4.0
            })
        );
        let cone = SymbolSpec::Cone(ConeSpec {
            d: 0.4,
            r_c: 0.1,
            theta_deg: 0.0,
            r_d: 0.15,
        });
        assert!(matches!(
            SpecMapping::new(vec![binding(f.meter, cone)], &ranges),
            Err(SpecError::KindMismatch { .. })
        ));
        let ok = SpecMapping::new(
            vec![Binding {
                prop: f.meter,
                anchor: Anchor::Spatial(SpatialAnchor {
                    centre: Vec3::ZERO,
                    axis: Vec3::Z,
                    reference: Vec3::X,
                }),
                spec: cone,
            }],
            &ranges,
        )
        .unwrap();
        assert!(
            ok.evaluate(&Pose::Spatial {
                position: Vec3::new(0.1, 0.0, 0.4)
            })
            .contains(f.meter)
        );
        assert!(SpecMapping::new(Vec::new(), &ranges).unwrap().is_empty());
    }

    #[test]
    fn set_spec_with_a_bad_spec_changes_nothing() {
        let f = fixture();
        let mut m = f.mapping.clone();
        let bad = [
            area(0.5, 0.0),
            area(2.0, f32::NAN),
            SymbolSpec::Cone(ConeSpec {
                d: 0.4,
                r_c: 0.1,
                theta_deg: 0.0,
                r_d: 0.15,
            }),
            SymbolSpec::Reach(ReachSpec { distance: 3.0 }),
        ];
        for spec in bad {
            assert!(
                m.set_spec(f.left_near, spec, &f.ranges).is_err(),
                "{spec:?}"
            );
            assert_eq!(m, f.mapping);
        }
        assert_eq!(
            m.set_spec(f.meter, area(2.0, 0.0), &f.ranges),
            Err(SpecError::UnknownProp {
                index: f.meter.index()
            })
        );
        assert_eq!(m, f.mapping);
        // A good one changes the binding and the evaluation.
        let pose = at(2.5, 5.0, FACING_LEFT_WALL);
        assert!(!m.evaluate(&pose).contains(f.left_near));
        m.set_spec(f.left_near, area(2.5, 0.0), &f.ranges).unwrap();
        assert!(m.evaluate(&pose).contains(f.left_near));
        assert_eq!(m.binding(f.left_near).map(|b| b.spec), Some(area(2.5, 0.0)));
        // Reach may become a reach spec again, with a wider range.
        let mut wide = f.ranges;
        wide.reach.distance = crate::Range::new(1.0, 2.0);
        m.set_spec(
            f.blue,
            SymbolSpec::Reach(ReachSpec { distance: 2.0 }),
            &wide,
        )
        .unwrap();
        assert!(m.evaluate(&at(8.0, 6.1, 0.0)).contains(f.blue));
    }

    #[test]
    fn set_anchor_moves_the_region_or_changes_nothing() {
        let f = fixture();
        let mut m = f.mapping.clone();
        assert!(
            m.set_anchor(
                f.left_near,
                Anchor::Planar(PlanarAnchor {
                    normal: Vec2::ZERO,
                    ..f.letter
                })
            )
            .is_err()
        );
        assert!(
            m.set_anchor(
                f.left_near,
                Anchor::Spatial(SpatialAnchor {
                    centre: Vec3::ZERO,
                    axis: Vec3::Z,
                    reference: Vec3::X,
                })
            )
            .is_err()
        );
        assert!(m.set_anchor(f.meter, Anchor::Planar(f.letter)).is_err());
        assert_eq!(m, f.mapping);
        // The right wall at x = 10, facing -x.
        m.set_anchor(
            f.left_near,
            Anchor::Planar(PlanarAnchor {
                position: Vec2::new(10.0, 5.0),
                normal: Vec2::NEG_X,
            }),
        )
        .unwrap();
        assert!(m.evaluate(&at(9.0, 5.0, 0.0)).contains(f.left_near));
        assert!(
            !m.evaluate(&at(1.0, 5.0, FACING_LEFT_WALL))
                .contains(f.left_near)
        );
    }
}
