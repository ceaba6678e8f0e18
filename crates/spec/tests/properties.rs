//! Property tests of the evaluation functions ψ and the mapping E_c: a spec's own region
//! satisfies it, everything farther than r_d or facing more than 20° away does not, and E_c does
//! not depend on where the world is or how it is turned.

use glam::{Quat, Vec2, Vec3};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use siams_ltl::{Prop, Store};
use siams_spec::{
    Anchor, AreaSpec, Binding, ConeSpec, HEADING_TOLERANCE_RAD, PlanarAnchor, Pose, ReachSpec,
    SPEC_DIM, SpatialAnchor, SpecKind, SpecMapping, SpecRanges, SymbolSpec, Target,
    angle_difference,
};

/// Sampled points keep at least this far from every boundary (metres or radians), so float
/// rounding cannot flip a verdict.
const MARGIN: f32 = 1e-3;

const PI: f32 = core::f32::consts::PI;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        max_global_rejects: 4096,
        ..ProptestConfig::default()
    }
}

fn unit2(angle: f32) -> Vec2 {
    let (s, c) = libm::sincosf(angle);
    Vec2::new(c, s)
}

fn rotate2(v: Vec2, angle: f32) -> Vec2 {
    let (s, c) = libm::sincosf(angle);
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

fn point2() -> impl Strategy<Value = Vec2> {
    (-20.0f32..20.0, -20.0f32..20.0).prop_map(|(x, y)| Vec2::new(x, y))
}

fn point3() -> impl Strategy<Value = Vec3> {
    (-5.0f32..5.0, -5.0f32..5.0, -5.0f32..5.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// A unit vector in 3D, uniform enough: a normalised point of the cube away from 0.
fn direction3() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_map(|(x, y, z)| Vec3::new(x, y, z))
        .prop_filter("not near zero", |v| v.length() > 0.1)
        .prop_map(|v| v.normalize())
}

fn planar_anchor() -> impl Strategy<Value = PlanarAnchor> {
    (point2(), -PI..PI).prop_map(|(position, a)| PlanarAnchor {
        position,
        normal: unit2(a),
    })
}

/// A spatial anchor whose reference is any direction not within ~25° of the axis (the anchor
/// orthogonalises it).
fn spatial_anchor() -> impl Strategy<Value = SpatialAnchor> {
    (point3(), direction3(), direction3())
        .prop_filter("reference not parallel to axis", |(_, a, r)| {
            a.cross(*r).length() > 0.4
        })
        .prop_map(|(centre, axis, reference)| SpatialAnchor {
            centre,
            axis,
            reference,
        })
}

fn area_spec() -> impl Strategy<Value = AreaSpec> {
    (1.0f32..=4.0, -60.0f32..=60.0).prop_map(|(d, theta_deg)| AreaSpec {
        d,
        theta_deg,
        r_d: 1.0,
    })
}

fn cone_spec() -> impl Strategy<Value = ConeSpec> {
    (0.2f32..=0.6, 0.0f32..=0.3, -180.0f32..=180.0).prop_map(|(d, r_c, theta_deg)| ConeSpec {
        d,
        r_c,
        theta_deg,
        r_d: 0.15,
    })
}

fn props(n: usize) -> Vec<Prop> {
    let mut store = Store::new();
    (0..n)
        .map(|i| {
            store
                .prop(&format!("p{i}"))
                .expect("a fresh store takes a few props")
        })
        .collect()
}

/// Whether the pose is within MARGIN of some binding's boundary (distance or heading).
fn near_a_boundary(mapping: &SpecMapping, pose: &Pose) -> bool {
    mapping.targets().iter().any(|t: &Target| {
        let distance = t.signed_distance(pose).is_some_and(|d| d.abs() < MARGIN);
        let heading = t
            .heading_error(pose)
            .is_some_and(|e| (e.abs() - HEADING_TOLERANCE_RAD).abs() < MARGIN);
        distance || heading
    })
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn area_centre_facing_the_letter_holds(
        anchor in planar_anchor(),
        spec in area_spec(),
        turns in -3i32..=3,
    ) {
        let heading = spec.required_heading(&anchor) + turns as f32 * core::f32::consts::TAU;
        let pose = Pose::Planar { position: spec.centre(&anchor), heading };
        prop_assert!(SymbolSpec::Area(spec).holds(&Anchor::Planar(anchor), &pose));
    }

    #[test]
    fn area_inside_the_disc_within_tolerance_holds(
        anchor in planar_anchor(),
        spec in area_spec(),
        angle in -PI..PI,
        fraction in 0.0f32..1.0,
        off in -1.0f32..1.0,
    ) {
        let radius = fraction * (spec.r_d - MARGIN);
        let position = spec.centre(&anchor) + unit2(angle) * radius;
        let heading = spec.required_heading(&anchor) + off * (HEADING_TOLERANCE_RAD - MARGIN);
        let pose = Pose::Planar { position, heading };
        prop_assert!(SymbolSpec::Area(spec).holds(&Anchor::Planar(anchor), &pose));
    }

    #[test]
    fn area_farther_than_r_d_never_holds(
        anchor in planar_anchor(),
        spec in area_spec(),
        angle in -PI..PI,
        extra in 0.0f32..10.0,
        heading in -10.0f32..10.0,
        face_the_letter in any::<bool>(),
    ) {
        let position = spec.centre(&anchor) + unit2(angle) * (spec.r_d + MARGIN + extra);
        let heading = if face_the_letter { spec.required_heading(&anchor) } else { heading };
        let pose = Pose::Planar { position, heading };
        prop_assert!(!SymbolSpec::Area(spec).holds(&Anchor::Planar(anchor), &pose));
    }

    #[test]
    fn area_heading_off_by_more_than_20_degrees_fails(
        anchor in planar_anchor(),
        spec in area_spec(),
        fraction in 0.0f32..=1.0,
        sign in prop_oneof![Just(-1.0f32), Just(1.0f32)],
        turns in -3i32..=3,
        inside in 0.0f32..0.99,
    ) {
        // |off| ∈ [20° + margin, 180°].
        let off = HEADING_TOLERANCE_RAD + MARGIN + fraction * (PI - HEADING_TOLERANCE_RAD - MARGIN);
        let heading = spec.required_heading(&anchor)
            + sign * off
            + turns as f32 * core::f32::consts::TAU;
        let position = spec.centre(&anchor) + unit2(off) * (inside * spec.r_d);
        let pose = Pose::Planar { position, heading };
        prop_assert!(!SymbolSpec::Area(spec).holds(&Anchor::Planar(anchor), &pose));
    }

    #[test]
    fn cone_sphere_centre_holds(anchor in spatial_anchor(), spec in cone_spec()) {
        let pose = Pose::Spatial { position: spec.centre(&anchor) };
        prop_assert!(SymbolSpec::Cone(spec).holds(&Anchor::Spatial(anchor), &pose));
    }

    #[test]
    fn cone_sphere_lies_on_the_base_circle(anchor in spatial_anchor(), spec in cone_spec()) {
        let axis = anchor.axis.normalize();
        let base = anchor.centre + axis * spec.d;
        let from_base = spec.centre(&anchor) - base;
        // On the base plane, at distance r_c from the base centre.
        prop_assert!(from_base.dot(axis).abs() < 1e-4);
        prop_assert!((from_base.length() - spec.r_c).abs() < 1e-4);
        prop_assert!((spec.base_centre(&anchor) - base).length() < 1e-4);
    }

    #[test]
    fn cone_inside_and_outside_the_sphere(
        anchor in spatial_anchor(),
        spec in cone_spec(),
        direction in direction3(),
        fraction in 0.0f32..1.0,
        extra in 0.0f32..3.0,
    ) {
        let centre = spec.centre(&anchor);
        let anchor = Anchor::Spatial(anchor);
        let spec = SymbolSpec::Cone(spec);
        let inside = centre + direction * (fraction * (0.15 - MARGIN));
        let inside = Pose::Spatial { position: inside };
        prop_assert!(spec.holds(&anchor, &inside));
        let outside = centre + direction * (0.15 + MARGIN + extra);
        let outside = Pose::Spatial { position: outside };
        prop_assert!(!spec.holds(&anchor, &outside));
    }

    #[test]
    fn reach_is_a_disc_whatever_the_heading(
        anchor in planar_anchor(),
        angle in -PI..PI,
        fraction in 0.0f32..1.0,
        extra in 0.0f32..10.0,
        heading in -10.0f32..10.0,
    ) {
        let spec = SymbolSpec::Reach(ReachSpec { distance: siams_spec::REACH_DISTANCE });
        let a = Anchor::Planar(anchor);
        let near = anchor.position + unit2(angle) * (fraction * (siams_spec::REACH_DISTANCE - MARGIN));
        let near = Pose::Planar { position: near, heading };
        prop_assert!(spec.holds(&a, &near));
        let far = anchor.position + unit2(angle) * (siams_spec::REACH_DISTANCE + MARGIN + extra);
        let far = Pose::Planar { position: far, heading };
        prop_assert!(!spec.holds(&a, &far));
    }

    /// Two letters checked twice each and a box: turning the whole planar world by any angle
    /// about z and shifting it leaves E_c unchanged.
    #[test]
    fn planar_mapping_is_invariant_under_rotation_and_translation(
        letters in prop::array::uniform2(planar_anchor()),
        specs in prop::array::uniform4(area_spec()),
        boxes in point2(),
        which in 0usize..5,
        angle in -PI..PI,
        fraction in 0.0f32..1.6,
        heading_off in -0.7f32..0.7,
        any_heading in -PI..PI,
        alpha in -PI..PI,
        shift in (-100.0f32..100.0, -100.0f32..100.0),
    ) {
        let p = props(5);
        let reach = SymbolSpec::Reach(ReachSpec { distance: siams_spec::REACH_DISTANCE });
        let box_anchor = PlanarAnchor { position: boxes, normal: Vec2::ZERO };
        let world = |rot: f32, t: Vec2| {
            let move_anchor = |a: &PlanarAnchor| PlanarAnchor {
                position: rotate2(a.position, rot) + t,
                normal: rotate2(a.normal, rot),
            };
            let mut bindings: Vec<Binding> = (0..4)
                .map(|i| Binding {
                    prop: p[i],
                    anchor: Anchor::Planar(move_anchor(&letters[i / 2])),
                    spec: SymbolSpec::Area(specs[i]),
                })
                .collect();
            bindings.push(Binding {
                prop: p[4],
                anchor: Anchor::Planar(move_anchor(&box_anchor)),
                spec: reach,
            });
            SpecMapping::new(bindings, &SpecRanges::default())
        };
        let original = world(0.0, Vec2::ZERO).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let moved = world(alpha, Vec2::new(shift.0, shift.1))
            .map_err(|e| TestCaseError::fail(e.to_string()))?;

        // A pose near binding `which`'s region: inside or out, facing about right or anywhere.
        let (position, heading) = match original.targets()[which] {
            Target::Planar { centre, radius, heading } => (
                centre + unit2(angle) * (fraction * radius),
                heading.map_or(any_heading, |h| h + heading_off),
            ),
            Target::Spatial { .. } => return Err(TestCaseError::fail("planar world")),
        };
        let pose = Pose::Planar { position, heading };
        let moved_pose = Pose::Planar {
            position: rotate2(position, alpha) + Vec2::new(shift.0, shift.1),
            heading: heading + alpha,
        };
        prop_assume!(!near_a_boundary(&original, &pose));
        prop_assume!(!near_a_boundary(&moved, &moved_pose));
        prop_assert_eq!(original.evaluate(&pose), moved.evaluate(&moved_pose));
        // evaluate agrees with ψ binding by binding.
        let sigma = original.evaluate(&pose);
        for b in original.bindings() {
            prop_assert_eq!(sigma.contains(b.prop), b.spec.holds(&b.anchor, &pose));
        }
    }

    /// Three inspection objects: any rotation of 3D space plus a translation leaves E_c
    /// unchanged.
    #[test]
    fn spatial_mapping_is_invariant_under_rotation_and_translation(
        objects in prop::array::uniform3(spatial_anchor()),
        specs in prop::array::uniform3(cone_spec()),
        which in 0usize..3,
        direction in direction3(),
        fraction in 0.0f32..1.6,
        rotation_axis in direction3(),
        rotation_angle in -PI..PI,
        shift in point3(),
    ) {
        let p = props(3);
        let rotation = Quat::from_axis_angle(rotation_axis, rotation_angle);
        let t = shift * 10.0;
        let world = |moved: bool| {
            let bindings = (0..3)
                .map(|i| {
                    let a = objects[i];
                    let anchor = if moved {
                        SpatialAnchor {
                            centre: rotation * a.centre + t,
                            axis: rotation * a.axis,
                            reference: rotation * a.reference,
                        }
                    } else {
                        a
                    };
                    Binding { prop: p[i], anchor: Anchor::Spatial(anchor), spec: SymbolSpec::Cone(specs[i]) }
                })
                .collect();
            SpecMapping::new(bindings, &SpecRanges::default())
        };
        let original = world(false).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let moved = world(true).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let position = match original.targets()[which] {
            Target::Spatial { centre, radius } => centre + direction * (fraction * radius),
            Target::Planar { .. } => return Err(TestCaseError::fail("spatial world")),
        };
        let pose = Pose::Spatial { position };
        let moved_pose = Pose::Spatial { position: rotation * position + t };
        prop_assume!(!near_a_boundary(&original, &pose));
        prop_assume!(!near_a_boundary(&moved, &moved_pose));
        prop_assert_eq!(original.evaluate(&pose), moved.evaluate(&moved_pose));
        let sigma = original.evaluate(&pose);
        for b in original.bindings() {
            prop_assert_eq!(sigma.contains(b.prop), b.spec.holds(&b.anchor, &pose));
        }
    }
}

proptest! {
    #![proptest_config(config(256))]

    /// Sampled specs are valid, clamping them changes nothing, and their vectors lie in [-1, 1].
    #[test]
    fn sampled_specs_are_valid_and_normalise_into_the_unit_box(seed in any::<u64>()) {
        let ranges = SpecRanges::default();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for kind in SpecKind::ALL {
            let spec = ranges.sample(kind, &mut rng);
            prop_assert_eq!(spec.validate(&ranges), Ok(()));
            prop_assert_eq!(ranges.clamp(&spec), spec);
            let v = spec.to_vector(&ranges);
            prop_assert_eq!(v.len(), SPEC_DIM);
            prop_assert!(v.iter().all(|x| (-1.0..=1.0).contains(x)), "{:?}", v);
        }
    }

    /// Clamping any values (NaN and infinities included) gives a valid spec of the same kind.
    #[test]
    fn clamp_always_validates(
        a in prop_oneof![any::<f32>(), Just(f32::NAN), Just(f32::INFINITY)],
        b in any::<f32>(),
        c in any::<f32>(),
        d in any::<f32>(),
    ) {
        let ranges = SpecRanges::default();
        for spec in [
            SymbolSpec::Area(AreaSpec { d: a, theta_deg: b, r_d: c }),
            SymbolSpec::Cone(ConeSpec { d: a, r_c: b, theta_deg: c, r_d: d }),
            SymbolSpec::Reach(ReachSpec { distance: a }),
        ] {
            let clamped = ranges.clamp(&spec);
            prop_assert_eq!(clamped.kind(), spec.kind());
            prop_assert_eq!(clamped.validate(&ranges), Ok(()));
        }
    }

    /// The wrapped angle difference lies in [-π, π] and differs from a − b by whole turns.
    #[test]
    fn angle_difference_wraps(a in -50.0f32..50.0, b in -50.0f32..50.0) {
        let d = angle_difference(a, b);
        prop_assert!(d.abs() <= PI + 1e-6);
        let turns = (a - b - d) / core::f32::consts::TAU;
        prop_assert!((turns - libm::roundf(turns)).abs() < 1e-4);
    }
}
