//! Cameras: the agent's perspective camera and the orthographic top view.

use glam::{Vec2, Vec3};

use crate::RenderError;

/// Default vertical field of view in degrees (Miniworld's).
pub const DEFAULT_FOV_Y_DEG: f32 = 60.0;

/// Distance of the near clipping plane in metres; nothing closer to the camera is drawn.
pub const NEAR: f32 = 0.05;

/// A pinhole camera with square pixels.
///
/// `yaw` is radians counter-clockwise from +x about +z; `pitch` radians, positive looks up.
/// The image's horizontal field of view follows from the vertical one and the aspect ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position in world coordinates (z up).
    pub position: Vec3,
    /// Heading: radians counter-clockwise from +x about +z.
    pub yaw: f32,
    /// Elevation: radians, positive looks up.
    pub pitch: f32,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y_deg: f32,
}

impl Camera {
    /// A camera at `position` looking along `yaw` and `pitch`, with the default 60° field of view.
    pub fn new(position: Vec3, yaw: f32, pitch: f32) -> Camera {
        Camera {
            position,
            yaw,
            pitch,
            fov_y_deg: DEFAULT_FOV_Y_DEG,
        }
    }

    /// A camera at `position` looking at `target`, with no roll. When `target == position`
    /// it looks along +x.
    ///
    /// ```
    /// use glam::Vec3;
    /// use siams_render::Camera;
    /// let c = Camera::look_at(Vec3::new(1.0, 1.0, 1.5), Vec3::new(1.0, 5.0, 1.5), 60.0);
    /// assert!((c.yaw - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
    /// assert_eq!(c.pitch, 0.0);
    /// ```
    pub fn look_at(position: Vec3, target: Vec3, fov_y_deg: f32) -> Camera {
        let d = target - position;
        let horizontal = libm::sqrtf(d.x * d.x + d.y * d.y);
        let yaw = if d.x == 0.0 && d.y == 0.0 {
            0.0
        } else {
            libm::atan2f(d.y, d.x)
        };
        let pitch = if horizontal == 0.0 && d.z == 0.0 {
            0.0
        } else {
            libm::atan2f(d.z, horizontal)
        };
        Camera {
            position,
            yaw,
            pitch,
            fov_y_deg,
        }
    }

    /// Unit vectors `(forward, right, up)` of the camera in world coordinates.
    pub fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let (sy, cy) = (libm::sinf(self.yaw), libm::cosf(self.yaw));
        let (sp, cp) = (libm::sinf(self.pitch), libm::cosf(self.pitch));
        let forward = Vec3::new(cp * cy, cp * sy, sp);
        let right = Vec3::new(sy, -cy, 0.0);
        let up = Vec3::new(-sp * cy, -sp * sy, cp);
        (forward, right, up)
    }

    /// The viewing direction (unit length).
    pub fn forward(&self) -> Vec3 {
        self.basis().0
    }

    /// Checks that the pose is finite and the field of view lies in (0°, 180°).
    pub fn validate(&self) -> Result<(), RenderError> {
        if !self.position.is_finite() || !self.yaw.is_finite() || !self.pitch.is_finite() {
            return Err(RenderError::InvalidCamera(format!(
                "position {}, yaw {} and pitch {} must be finite",
                self.position, self.yaw, self.pitch
            )));
        }
        if !(self.fov_y_deg > 0.0 && self.fov_y_deg < 180.0) {
            return Err(RenderError::InvalidCamera(format!(
                "vertical field of view {}° must lie strictly between 0° and 180°",
                self.fov_y_deg
            )));
        }
        Ok(())
    }

    /// Focal length in pixels for an image `height` pixels tall: `(height / 2) / tan(fov_y / 2)`.
    pub fn focal_px(&self, height: u32) -> f32 {
        let half = self.fov_y_deg * (core::f32::consts::PI / 360.0);
        (height as f32 * 0.5) / libm::tanf(half)
    }
}

/// An orthographic view from above of the world rectangle `min..max` (x right, +y up in the
/// image). The rectangle keeps its aspect ratio: it is scaled to fit the image and centred;
/// nothing outside the rectangle is drawn, so the letterbox bands show the background colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TopView {
    /// World (x, y) of the rectangle's lower-left corner.
    pub min: Vec2,
    /// World (x, y) of the rectangle's upper-right corner.
    pub max: Vec2,
}

/// Where a [`TopView`] puts the world in an image: pixel `X = offset.x + (x − min.x)·scale`,
/// `Y = offset.y + (max.y − y)·scale` (continuous coordinates, pixel `i` spans `[i, i + 1)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TopMapping {
    /// Pixels per metre, the same on both axes.
    pub scale: f32,
    /// Image position of the rectangle's top-left corner `(min.x, max.y)`.
    pub offset: Vec2,
    /// The view's `min`.
    pub min: Vec2,
    /// The view's `max`.
    pub max: Vec2,
}

impl TopMapping {
    /// The continuous image position of world `(x, y)`.
    pub fn to_image(&self, p: Vec2) -> Vec2 {
        Vec2::new(
            self.offset.x + (p.x - self.min.x) * self.scale,
            self.offset.y + (self.max.y - p.y) * self.scale,
        )
    }

    /// The world `(x, y)` at continuous image position `q`.
    pub fn to_world(&self, q: Vec2) -> Vec2 {
        Vec2::new(
            self.min.x + (q.x - self.offset.x) / self.scale,
            self.max.y - (q.y - self.offset.y) / self.scale,
        )
    }
}

impl TopView {
    /// A view of `min..max`.
    pub fn new(min: Vec2, max: Vec2) -> TopView {
        TopView { min, max }
    }

    /// The letterboxed mapping of this view onto a `width` × `height` image, or an error when
    /// the rectangle is empty or not finite.
    pub fn mapping(&self, width: u32, height: u32) -> Result<TopMapping, RenderError> {
        let size = self.max - self.min;
        if !(self.min.is_finite() && self.max.is_finite() && size.x > 0.0 && size.y > 0.0) {
            return Err(RenderError::InvalidView(format!(
                "rectangle {}..{} must be finite with max > min on both axes",
                self.min, self.max
            )));
        }
        let (w, h) = (width as f32, height as f32);
        let scale = (w / size.x).min(h / size.y);
        if !(scale.is_finite()) {
            return Err(RenderError::InvalidView(format!(
                "rectangle {}..{} is too small to show",
                self.min, self.max
            )));
        }
        let offset = Vec2::new((w - size.x * scale) * 0.5, (h - size.y * scale) * 0.5);
        Ok(TopMapping {
            scale,
            offset,
            min: self.min,
            max: self.max,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    #[test]
    fn look_at_gives_yaw_and_pitch() {
        let p = Vec3::new(5.0, 5.0, 1.5);
        let cases = [
            (Vec3::new(6.0, 5.0, 1.5), 0.0, 0.0),
            (Vec3::new(5.0, 6.0, 1.5), FRAC_PI_2, 0.0),
            (Vec3::new(4.0, 5.0, 1.5), PI, 0.0),
            (Vec3::new(5.0, 4.0, 1.5), -FRAC_PI_2, 0.0),
            (Vec3::new(6.0, 6.0, 1.5), FRAC_PI_4, 0.0),
            (Vec3::new(6.0, 5.0, 2.5), 0.0, FRAC_PI_4),
            (Vec3::new(5.0, 6.0, 0.5), FRAC_PI_2, -FRAC_PI_4),
            (Vec3::new(5.0, 5.0, 0.0), 0.0, -FRAC_PI_2),
            (p, 0.0, 0.0),
        ];
        for (target, yaw, pitch) in cases {
            let c = Camera::look_at(p, target, 45.0);
            assert!((c.yaw - yaw).abs() < 1e-6, "{target}: yaw {}", c.yaw);
            assert!(
                (c.pitch - pitch).abs() < 1e-6,
                "{target}: pitch {}",
                c.pitch
            );
            assert_eq!(c.fov_y_deg, 45.0);
            assert_eq!(c.position, p);
            if target != p {
                let dir = (target - p).normalize();
                assert!((c.forward() - dir).length() < 1e-6, "{target}");
            }
        }
    }

    #[test]
    fn basis_is_orthonormal_and_right_handed() {
        let c = Camera::new(Vec3::ZERO, 0.3, -0.4);
        let (f, r, u) = c.basis();
        for v in [f, r, u] {
            assert!((v.length() - 1.0).abs() < 1e-6);
        }
        assert!(f.dot(r).abs() < 1e-6 && f.dot(u).abs() < 1e-6 && r.dot(u).abs() < 1e-6);
        // right × forward = up (z up, right-handed world).
        assert!((r.cross(f) - u).length() < 1e-6);
        let level = Camera::new(Vec3::ZERO, 0.0, 0.0).basis();
        assert_eq!(level, (Vec3::X, Vec3::new(0.0, -1.0, 0.0), Vec3::Z));
    }

    #[test]
    fn invalid_cameras_and_views_are_errors() {
        let mut c = Camera::new(Vec3::ZERO, 0.0, 0.0);
        assert!(c.validate().is_ok());
        c.fov_y_deg = 180.0;
        assert!(c.validate().is_err());
        c.fov_y_deg = f32::NAN;
        assert!(c.validate().is_err());
        let c = Camera::new(Vec3::new(f32::INFINITY, 0.0, 0.0), 0.0, 0.0);
        assert!(c.validate().is_err());
        assert!(TopView::new(Vec2::ONE, Vec2::ONE).mapping(10, 10).is_err());
        assert!(
            TopView::new(Vec2::ZERO, Vec2::new(f32::NAN, 1.0))
                .mapping(10, 10)
                .is_err()
        );
    }

    #[test]
    fn top_mapping_letterboxes() {
        let v = TopView::new(Vec2::ZERO, Vec2::new(10.0, 5.0));
        let m = v.mapping(200, 200).unwrap();
        assert_eq!(m.scale, 20.0);
        assert_eq!(m.offset, Vec2::new(0.0, 50.0));
        assert_eq!(m.to_image(Vec2::new(0.0, 5.0)), Vec2::new(0.0, 50.0));
        assert_eq!(m.to_image(Vec2::new(10.0, 0.0)), Vec2::new(200.0, 150.0));
        assert_eq!(m.to_world(Vec2::new(100.0, 100.0)), Vec2::new(5.0, 2.5));
    }
}
