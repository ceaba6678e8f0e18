//! The view's orbit camera: a target point, yaw, pitch and distance, looking at the target.
//!
//! ```text
//!            z ▲
//!              │      ● eye = target + distance·(cos p·cos y, cos p·sin y, sin p)
//!              │    ╱ ·
//!              │  ╱   · pitch p (up from the floor plane)
//!              │╱     ·
//!       target ●───────────► x        yaw y: counter-clockwise from +x about +z
//! ```
//!
//! Matrices are right-handed with z up; the projection maps depth to `0..1` (wgpu's
//! convention, glam's `perspective_rh`). Pixel coordinates run from the image's top-left
//! corner, x right and y down; the image centre is `(width / 2, height / 2)`.

use glam::camera::rh::{proj::directx, view::look_at_mat4};
use glam::{Mat4, Vec2, Vec3, Vec4Swizzles};
use siams_render::Scene;

/// The closest the camera may orbit to its target (m).
pub const MIN_DISTANCE: f32 = 0.3;
/// The farthest the camera may orbit from its target (m).
pub const MAX_DISTANCE: f32 = 30.0;
/// The largest pitch either way (radians, 85°): the camera never looks straight down, where
/// the z-up `look_at` would be undefined.
pub const MAX_PITCH: f32 = 85.0 * core::f32::consts::PI / 180.0;
/// The vertical field of view of [`OrbitCamera::arm`] (degrees).
pub const DEFAULT_FOV_Y_DEG: f32 = 50.0;
/// The near clipping plane (m).
pub const NEAR: f32 = 0.02;
/// The far clipping plane (m).
pub const FAR: f32 = 100.0;

/// A camera orbiting a target point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// The point looked at (m).
    pub target: Vec3,
    /// The eye's direction from the target, radians counter-clockwise from +x about +z.
    pub yaw: f32,
    /// The eye's elevation above the target, radians (positive: looking down at it).
    pub pitch: f32,
    /// The eye's distance from the target (m).
    pub distance: f32,
    /// The vertical field of view, degrees.
    pub fov_y_deg: f32,
}

impl Default for OrbitCamera {
    /// [`OrbitCamera::arm`].
    fn default() -> Self {
        Self::arm()
    }
}

impl OrbitCamera {
    /// The arm workspace seen from behind and to the left of the robot, a little from above:
    /// the three objects, their cones and the end-effector all in view.
    pub fn arm() -> Self {
        OrbitCamera {
            target: Vec3::new(0.0, 0.45, 0.45),
            yaw: (-115.0f32).to_radians(),
            pitch: 25.0f32.to_radians(),
            distance: 2.1,
            fov_y_deg: DEFAULT_FOV_Y_DEG,
        }
    }

    /// A camera framing the whole of `scene` (its quads' bounding box) from the same side as
    /// [`OrbitCamera::arm`]; the arm camera for an empty scene.
    pub fn framing(scene: &Scene) -> Self {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for corner in scene.quads().iter().flat_map(|q| q.corners) {
            if corner.is_finite() {
                lo = lo.min(corner);
                hi = hi.max(corner);
            }
        }
        let mut camera = Self::arm();
        if lo.cmple(hi).all() {
            camera.target = (lo + hi) / 2.0;
            camera.distance = ((hi - lo).length() * 1.1).clamp(MIN_DISTANCE, MAX_DISTANCE);
        }
        camera
    }

    /// The eye's position.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + Vec3::new(cp * cy, cp * sy, sp) * self.distance
    }

    /// The world → view matrix (right-handed, z up).
    pub fn view(&self) -> Mat4 {
        look_at_mat4(self.eye(), self.target, Vec3::Z)
    }

    /// The view → clip matrix for an image of `aspect = width / height` (depth `0..1`, y up in
    /// normalised device coordinates: wgpu's convention).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        directx::perspective(self.fov_radians(), aspect, NEAR, FAR)
    }

    /// The vertical field of view in radians, held within 1°..170°.
    fn fov_radians(&self) -> f32 {
        if self.fov_y_deg.is_finite() {
            self.fov_y_deg.clamp(1.0, 170.0).to_radians()
        } else {
            DEFAULT_FOV_Y_DEG.to_radians()
        }
    }

    /// `projection · view`, what the shaders multiply positions by.
    pub fn view_projection(&self, width: f32, height: f32) -> Mat4 {
        self.projection(width / height) * self.view()
    }

    /// Where `point` appears in a `width × height` image (pixels from the top-left), or
    /// `None` when it is behind the camera.
    pub fn project(&self, point: Vec3, width: f32, height: f32) -> Option<Vec2> {
        let clip = self.view_projection(width, height) * point.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.xy() / clip.w;
        Some(Vec2::new(
            (ndc.x + 1.0) / 2.0 * width,
            (1.0 - ndc.y) / 2.0 * height,
        ))
    }

    /// The ray from the eye through pixel position `(x, y)` of a `width × height` image:
    /// `(origin, unit direction)`. Picking and dragging intersect it with the scene.
    pub fn ray(&self, x: f32, y: f32, width: f32, height: f32) -> (Vec3, Vec3) {
        let eye = self.eye();
        let forward = (self.target - eye).normalize_or(Vec3::Y);
        let right = forward.cross(Vec3::Z).normalize_or(Vec3::X);
        let up = right.cross(forward);
        let (width, height) = (width.max(1.0), height.max(1.0));
        let half_h = (self.fov_radians() / 2.0).tan();
        let half_w = half_h * width / height;
        let nx = 2.0 * x / width - 1.0;
        let ny = 1.0 - 2.0 * y / height;
        let dir = (forward + right * (nx * half_w) + up * (ny * half_h)).normalize_or(forward);
        (eye, dir)
    }

    /// Turns the eye about the target by `d_yaw` and `d_pitch` radians (pitch held within
    /// ±[`MAX_PITCH`]). Non-finite amounts change nothing.
    pub fn orbit(&mut self, d_yaw: f32, d_pitch: f32) {
        if d_yaw.is_finite() {
            self.yaw = (self.yaw + d_yaw).rem_euclid(core::f32::consts::TAU);
        }
        if d_pitch.is_finite() {
            self.pitch = (self.pitch + d_pitch).clamp(-MAX_PITCH, MAX_PITCH);
        }
    }

    /// Multiplies the distance by `factor` (held within [`MIN_DISTANCE`]..[`MAX_DISTANCE`]);
    /// a factor that is not a positive finite number changes nothing.
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).clamp(MIN_DISTANCE, MAX_DISTANCE);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const W: f32 = 800.0;
    const H: f32 = 600.0;

    #[test]
    fn the_target_projects_to_the_image_centre() {
        let camera = OrbitCamera::arm();
        let p = camera.project(camera.target, W, H).unwrap();
        assert!((p - Vec2::new(W / 2.0, H / 2.0)).length() < 1e-3, "{p}");
        // Behind the eye: nothing.
        let behind = camera.eye() + (camera.eye() - camera.target);
        assert_eq!(camera.project(behind, W, H), None);
    }

    #[test]
    fn the_centre_ray_points_at_the_target() {
        let mut camera = OrbitCamera::arm();
        camera.orbit(0.7, -0.2);
        let (origin, dir) = camera.ray(W / 2.0, H / 2.0, W, H);
        assert!((origin - camera.eye()).length() < 1e-6);
        let to_target = (camera.target - origin).normalize();
        assert!(dir.dot(to_target) > 1.0 - 1e-6, "{dir} vs {to_target}");
        assert!((dir.length() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn rays_and_projection_agree_off_centre() {
        let camera = OrbitCamera::arm();
        for (x, y) in [(10.0, 20.0), (700.0, 550.0), (400.0, 5.0)] {
            let (origin, dir) = camera.ray(x, y, W, H);
            let p = camera.project(origin + dir * 1.5, W, H).unwrap();
            assert!((p - Vec2::new(x, y)).length() < 0.05, "{p} vs ({x}, {y})");
        }
    }

    #[test]
    fn orbit_and_zoom_stay_in_bounds() {
        let mut camera = OrbitCamera::arm();
        camera.orbit(0.0, 10.0);
        assert_eq!(camera.pitch, MAX_PITCH);
        camera.orbit(f32::NAN, f32::INFINITY);
        assert_eq!(camera.pitch, MAX_PITCH);
        camera.zoom(1e-6);
        assert_eq!(camera.distance, MIN_DISTANCE);
        camera.zoom(-2.0);
        assert_eq!(camera.distance, MIN_DISTANCE);
        camera.zoom(1e9);
        assert_eq!(camera.distance, MAX_DISTANCE);
        assert!(camera.view().is_finite());
    }
}
