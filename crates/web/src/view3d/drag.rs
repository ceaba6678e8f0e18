//! Picking a detectable sphere under the cursor, and dragging it to a new cone spec.
//!
//! Both cast the cursor's ray ([`OrbitCamera::ray`]) into the world. Dragging intersects it
//! with one of two planes of the cone's frame (axis a, reference r, binormal b = a × r):
//!
//! ```text
//!   DragMode::Around                          DragMode::Along
//!   the plane ⟂ a through the sphere          the plane that holds the axis and faces
//!   (the cone's base plane), seen along a:    the eye as much as possible, seen edge-on:
//!
//!              b (θ = 90°)                              a
//!              ▲     ○ hit                              ▲   ○ hit
//!              │   ╱                                    │   ┆
//!              │ ╱ r_c                                  │ r_c (distance from the axis)
//!              │╱ θ                                   d ┤┈┈┘ (hit's projection on a)
//!   base ──────●──────► r (θ = 0)                       │
//!   centre                                       apex   ●───────► plane normal = the eye's
//!                                                             direction ⟂ a
//!   θ = atan2(hit·b, hit·r), r_c = |hit|;      d = (hit − apex)·a,
//!   d unchanged                                r_c = |(hit − apex) − d·a|; θ unchanged
//! ```
//!
//! The result is clamped to the environment's ranges ([`siams_spec::SpecRanges::clamp`]); a ray
//! parallel to the plane, or meeting it behind the eye, gives `None`.

use glam::Vec3;
use siams_env::TaskEnv;
use siams_spec::{Anchor, ConeSpec, SymbolSpec};

use super::camera::OrbitCamera;
use super::mesh::frame;

/// Below this |cos| between the ray and the plane's normal the ray counts as parallel to the
/// plane: the hit would fly off to infinity.
pub const MIN_PLANE_COS: f32 = 1e-3;

/// How a drag moves a detectable sphere.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DragMode {
    /// Around the axis, in the cone's base plane: sets θ and r_c, keeps d.
    Around,
    /// Along the axis, in the plane holding the axis that faces the eye: sets d and r_c,
    /// keeps θ.
    Along,
}

/// The nearest point along a ray `(origin, unit dir)` where it enters the ball, if it does
/// in front of the origin (an origin inside the ball hits at 0).
pub fn ray_sphere(origin: Vec3, dir: Vec3, centre: Vec3, radius: f32) -> Option<f32> {
    let oc = origin - centre;
    let b = oc.dot(dir);
    let c = oc.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    let (near, far) = (-b - root, -b + root);
    if far < 0.0 { None } else { Some(near.max(0.0)) }
}

/// Where the ray meets the plane through `point` with normal `normal`, if in front of it and
/// not (nearly) parallel to it.
pub fn ray_plane(origin: Vec3, dir: Vec3, point: Vec3, normal: Vec3) -> Option<Vec3> {
    let normal = normal.try_normalize()?;
    let denom = dir.dot(normal);
    if denom.is_nan() || denom.abs() < MIN_PLANE_COS {
        return None;
    }
    let t = (point - origin).dot(normal) / denom;
    (t >= 0.0 && t.is_finite()).then(|| origin + dir * t)
}

/// The cone binding `index` of `env` (into [`TaskEnv::bindings`]), with its anchor, if it is
/// one.
fn cone_binding(env: &TaskEnv, index: usize) -> Option<(siams_spec::SpatialAnchor, ConeSpec)> {
    match env.bindings().get(index) {
        Some(binding) => match (&binding.anchor, &binding.spec) {
            (Anchor::Spatial(anchor), SymbolSpec::Cone(spec)) => Some((*anchor, *spec)),
            _ => None,
        },
        None => None,
    }
}

/// The binding (index into [`TaskEnv::bindings`], which is scenario order, the same as
/// [`TaskEnv::propositions`]) whose detectable sphere the ray through pixel `(x, y)` of a
/// `width × height` image hits first; `None` when it hits none.
pub fn pick(
    env: &TaskEnv,
    camera: &OrbitCamera,
    x: f32,
    y: f32,
    width: f32,
    height: f32,
) -> Option<usize> {
    let (origin, dir) = camera.ray(x, y, width, height);
    let mut best: Option<(f32, usize)> = None;
    for index in 0..env.bindings().len() {
        let Some((anchor, spec)) = cone_binding(env, index) else {
            continue;
        };
        let Some(t) = ray_sphere(origin, dir, spec.centre(&anchor), spec.r_d) else {
            continue;
        };
        if best.is_none_or(|(nearest, _)| t < nearest) {
            best = Some((t, index));
        }
    }
    best.map(|(_, index)| index)
}

/// The spec binding `index` gets when its sphere is dragged to pixel `(x, y)` (see the module
/// docs for the geometry), clamped to `env`'s ranges; `None` when the binding is not a cone,
/// its anchor is degenerate, or the ray misses the drag plane.
#[allow(clippy::too_many_arguments)]
pub fn drag_spec(
    env: &TaskEnv,
    index: usize,
    camera: &OrbitCamera,
    x: f32,
    y: f32,
    width: f32,
    height: f32,
    mode: DragMode,
) -> Option<ConeSpec> {
    let (anchor, spec) = cone_binding(env, index)?;
    let (axis, reference, binormal) = frame(&anchor)?;
    let (origin, dir) = camera.ray(x, y, width, height);
    let dragged = match mode {
        DragMode::Around => {
            let base = anchor.centre + axis * spec.d;
            let hit = ray_plane(origin, dir, spec.centre(&anchor), axis)? - base;
            let (u, v) = (hit.dot(reference), hit.dot(binormal));
            ConeSpec {
                theta_deg: v.atan2(u).to_degrees(),
                r_c: (u * u + v * v).sqrt(),
                ..spec
            }
        }
        DragMode::Along => {
            let to_eye = camera.eye() - anchor.centre;
            let normal = to_eye - axis * axis.dot(to_eye);
            let hit = ray_plane(origin, dir, anchor.centre, normal)? - anchor.centre;
            let d = hit.dot(axis);
            ConeSpec {
                d,
                r_c: (hit - axis * d).length(),
                ..spec
            }
        }
    };
    match env.ranges().clamp(&SymbolSpec::Cone(dragged)) {
        SymbolSpec::Cone(clamped) => Some(clamped),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view3d::tests::arm_env;

    const W: f32 = 800.0;
    const H: f32 = 600.0;

    /// A camera on the binding's axis beyond the base, looking at the base centre, so the
    /// base plane faces it.
    fn camera_along_axis(env: &TaskEnv, index: usize) -> OrbitCamera {
        let (anchor, spec) = cone_binding(env, index).unwrap();
        let (axis, _, _) = frame(&anchor).unwrap();
        let base = anchor.centre + axis * spec.d;
        // Slightly off the axis: exactly on it, look_at would still work (axis is horizontal).
        let eye_dir = (axis + Vec3::Z * 0.3).normalize();
        OrbitCamera {
            target: base,
            yaw: eye_dir.y.atan2(eye_dir.x),
            pitch: eye_dir.z.asin(),
            distance: 1.5,
            fov_y_deg: 50.0,
        }
    }

    fn pixel_of(camera: &OrbitCamera, point: Vec3) -> (f32, f32) {
        let p = camera.project(point, W, H).expect("in front of the camera");
        (p.x, p.y)
    }

    #[test]
    fn a_ray_at_a_spheres_centre_picks_it_and_a_far_one_none() {
        let env = arm_env();
        let camera = OrbitCamera::arm();
        for (index, binding) in env.bindings().iter().enumerate() {
            let (Anchor::Spatial(anchor), SymbolSpec::Cone(spec)) = (binding.anchor, binding.spec)
            else {
                panic!("arm bindings are cones");
            };
            let (x, y) = pixel_of(&camera, spec.centre(&anchor));
            assert_eq!(pick(&env, &camera, x, y, W, H), Some(index));
        }
        // Straight up into the sky: nothing.
        assert_eq!(pick(&env, &camera, W / 2.0, -5000.0, W, H), None);
        assert_eq!(pick(&env, &camera, 2.0, 2.0, W, H), None);
    }

    #[test]
    fn the_nearest_sphere_wins() {
        let env = arm_env();
        let (anchor, spec) = cone_binding(&env, 0).unwrap();
        let centre = spec.centre(&anchor);
        // Look at sphere 0 from right in front of it.
        let camera = OrbitCamera {
            target: centre,
            yaw: (-90.0f32).to_radians(),
            pitch: 0.0,
            distance: 0.5,
            fov_y_deg: 50.0,
        };
        assert_eq!(pick(&env, &camera, W / 2.0, H / 2.0, W, H), Some(0));
    }

    #[test]
    fn dragging_around_to_90_degrees_gives_theta_90() {
        let env = arm_env();
        for index in 0..env.bindings().len() {
            let (anchor, spec) = cone_binding(&env, index).unwrap();
            let (axis, _, binormal) = frame(&anchor).unwrap();
            let base = anchor.centre + axis * spec.d;
            let camera = camera_along_axis(&env, index);
            // θ = 90°: along axis × reference, at the current r_c.
            let point = base + binormal * spec.r_c;
            let (x, y) = pixel_of(&camera, point);
            let dragged = drag_spec(&env, index, &camera, x, y, W, H, DragMode::Around).unwrap();
            assert!((dragged.theta_deg - 90.0).abs() < 0.05, "{dragged:?}");
            assert!((dragged.r_c - spec.r_c).abs() < 1e-3, "{dragged:?}");
            assert_eq!(dragged.d, spec.d);
            assert_eq!(dragged.r_d, spec.r_d);
            // And the sphere's centre is where it was dragged to.
            assert!((dragged.centre(&anchor) - point).length() < 1e-3);
        }
    }

    #[test]
    fn dragging_around_at_minus_90_and_180() {
        let env = arm_env();
        let (anchor, spec) = cone_binding(&env, 1).unwrap();
        let (axis, reference, binormal) = frame(&anchor).unwrap();
        let base = anchor.centre + axis * spec.d;
        let camera = camera_along_axis(&env, 1);
        for (point, theta) in [
            (base - binormal * 0.1, -90.0),
            (base - reference * 0.2 + binormal * 1e-4, 180.0),
        ] {
            let (x, y) = pixel_of(&camera, point);
            let dragged = drag_spec(&env, 1, &camera, x, y, W, H, DragMode::Around).unwrap();
            assert!((dragged.theta_deg - theta).abs() < 0.1, "{dragged:?}");
        }
    }

    #[test]
    fn dragging_along_sets_d_and_r_c_and_clamps_to_the_range() {
        let env = arm_env();
        let max_d = env.ranges().cone.d.max;
        let max_r_c = env.ranges().cone.r_c.max;
        for index in 0..env.bindings().len() {
            let (anchor, spec) = cone_binding(&env, index).unwrap();
            let (axis, _, _) = frame(&anchor).unwrap();
            let camera = OrbitCamera::arm();
            let to_eye = camera.eye() - anchor.centre;
            let side = (to_eye - axis * axis.dot(to_eye)).normalize().cross(axis);
            // A point in the axis plane, 0.35 along the axis, 0.1 off it.
            let point = anchor.centre + axis * 0.35 + side * 0.1;
            let (x, y) = pixel_of(&camera, point);
            let dragged = drag_spec(&env, index, &camera, x, y, W, H, DragMode::Along).unwrap();
            assert!((dragged.d - 0.35).abs() < 1e-3, "{dragged:?}");
            assert!((dragged.r_c - 0.1).abs() < 1e-3, "{dragged:?}");
            assert_eq!(dragged.theta_deg, spec.theta_deg);
            // Far beyond the range: d and r_c clamp to their maxima.
            let far = anchor.centre + axis * 1.2 + side * 0.8;
            let (x, y) = pixel_of(&camera, far);
            let dragged = drag_spec(&env, index, &camera, x, y, W, H, DragMode::Along).unwrap();
            assert_eq!(dragged.d, max_d, "{dragged:?}");
            assert_eq!(dragged.r_c, max_r_c, "{dragged:?}");
            assert!(
                SymbolSpec::Cone(dragged).validate(env.ranges()).is_ok(),
                "{dragged:?}"
            );
        }
    }

    #[test]
    fn rays_that_miss_the_plane_or_a_binding_give_none() {
        let env = arm_env();
        let camera = OrbitCamera::arm();
        assert_eq!(
            drag_spec(&env, 99, &camera, 1.0, 1.0, W, H, DragMode::Around),
            None
        );
        // Behind the eye: a ray straight away from the base plane.
        assert_eq!(
            ray_plane(Vec3::ZERO, Vec3::X, Vec3::new(-1.0, 0.0, 0.0), Vec3::X),
            None
        );
        assert_eq!(ray_plane(Vec3::ZERO, Vec3::X, Vec3::Z, Vec3::Z), None);
        assert_eq!(
            ray_sphere(Vec3::ZERO, Vec3::X, Vec3::new(-3.0, 0.0, 0.0), 1.0),
            None
        );
        assert_eq!(
            ray_sphere(Vec3::ZERO, Vec3::X, Vec3::new(3.0, 0.0, 0.0), 1.0),
            Some(2.0)
        );
        assert_eq!(ray_sphere(Vec3::ZERO, Vec3::X, Vec3::ZERO, 1.0), Some(0.0));
    }
}
