//! The scene description: quads with flat colours or textures, boxes made of quads.

use glam::{Vec2, Vec3};

use crate::{RenderError, Rgb, Texture};

/// How far (metres) to lift a decal, such as a letter sign, off the surface it sits on so that
/// the z-buffer separates the two; coplanar quads otherwise fight over the same pixels.
pub const DECAL_OFFSET: f32 = 0.01;

/// A handle to a texture held by a [`Scene`], returned by [`Scene::add_texture`].
///
/// An id is only meaningful for the scene that made it; rendering another scene with it fails
/// with [`RenderError::BadTextureId`] when that scene has fewer textures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct TextureId(pub(crate) u32);

impl TextureId {
    /// The texture's index in [`Scene::textures`].
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What a quad is painted with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Surface {
    /// One colour, flat-shaded.
    Flat(Rgb),
    /// A texture of the scene, flat-shaded, nearest-neighbour lookup.
    Textured(TextureId),
}

/// A planar convex quadrilateral, visible from the side where its corners run
/// counter-clockwise.
///
/// Texture coordinates `(u, v)` are `(0, 1), (1, 1), (1, 0), (0, 0)` at corners `0..3`, with
/// texture row 0 at `v = 0`: corner 0 is the bottom-left, corner 2 the top-right of the image as
/// seen from the front, so text reads left to right, upright. Texture coordinates are affine over
/// the quad's plane, spanned by the edges `0→1` (u) and `0→3` (v): exact for parallelograms, the
/// only quads this crate builds. Shading and depth use the plane through corner 0 with normal
/// `(c2 − c0) × (c3 − c1)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quad {
    /// Corners, counter-clockwise seen from the visible side.
    pub corners: [Vec3; 4],
    /// Colour or texture.
    pub surface: Surface,
}

impl Quad {
    /// A quad from its corners (counter-clockwise seen from the visible side).
    pub fn new(corners: [Vec3; 4], surface: Surface) -> Quad {
        Quad { corners, surface }
    }

    /// A vertical rectangle standing on the floor line `start → end`, from height `z_bottom`
    /// to `z_top`. It is visible from the side where a viewer facing it has `start` on their
    /// left, i.e. to the right of the direction `start → end`; a texture reads from `start` to
    /// `end`.
    pub fn vertical(start: Vec2, end: Vec2, z_bottom: f32, z_top: f32, surface: Surface) -> Quad {
        Quad {
            corners: [
                start.extend(z_bottom),
                end.extend(z_bottom),
                end.extend(z_top),
                start.extend(z_top),
            ],
            surface,
        }
    }

    /// A horizontal rectangle over `min..max` at height `z`, visible from above when
    /// `facing_up` (a floor) or from below otherwise (a ceiling). Seen from above a facing-up
    /// texture has its top row at `max.y`.
    pub fn horizontal(min: Vec2, max: Vec2, z: f32, facing_up: bool, surface: Surface) -> Quad {
        let a = Vec3::new(min.x, min.y, z);
        let b = Vec3::new(max.x, min.y, z);
        let c = Vec3::new(max.x, max.y, z);
        let d = Vec3::new(min.x, max.y, z);
        let corners = if facing_up {
            [a, b, c, d]
        } else {
            [d, c, b, a]
        };
        Quad { corners, surface }
    }

    /// The unit normal of the visible side, `(c2 − c0) × (c3 − c1)` normalised, or `None` for
    /// a degenerate quad.
    pub fn normal(&self) -> Option<Vec3> {
        let [c0, c1, c2, c3] = self.corners;
        let n = cross(c2 - c0, c3 - c1);
        let len2 = dot(n, n);
        if !(len2 > 1e-20 && len2.is_finite()) {
            return None;
        }
        Some(n / libm::sqrtf(len2))
    }
}

/// Everything a view draws: a background colour, textures and quads, in insertion order.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    background: Rgb,
    textures: Vec<Texture>,
    quads: Vec<Quad>,
}

impl Scene {
    /// An empty scene whose uncovered pixels (sky, clear colour) are `background`.
    pub fn new(background: Rgb) -> Self {
        Scene {
            background,
            textures: Vec::new(),
            quads: Vec::new(),
        }
    }

    /// The background colour.
    pub fn background(&self) -> Rgb {
        self.background
    }

    /// Changes the background colour.
    pub fn set_background(&mut self, background: Rgb) {
        self.background = background;
    }

    /// Stores a texture and returns its id (ids count up from 0).
    pub fn add_texture(&mut self, t: Texture) -> TextureId {
        let id = TextureId(self.textures.len() as u32);
        self.textures.push(t);
        id
    }

    /// The texture behind `id`, if this scene has it.
    pub fn texture(&self, id: TextureId) -> Option<&Texture> {
        self.textures.get(id.index())
    }

    /// All textures, indexed by [`TextureId::index`].
    pub fn textures(&self) -> &[Texture] {
        &self.textures
    }

    /// Appends a quad (drawn after those already there; on exactly equal depth the earlier wins).
    pub fn add_quad(&mut self, q: Quad) {
        self.quads.push(q);
    }

    /// Appends a box of six outward-facing flat quads: centred at `centre`, `half_extents`
    /// along its local axes, turned by `yaw` radians counter-clockwise about +z.
    /// Order: +x, −x, +y, −y, +z (top), −z (bottom) faces of the unrotated box.
    pub fn add_box(&mut self, centre: Vec3, half_extents: Vec3, yaw: f32, colour: Rgb) {
        let (s, c) = (libm::sinf(yaw), libm::cosf(yaw));
        let h = half_extents;
        let p = |sx: f32, sy: f32, sz: f32| {
            let lx = sx * h.x;
            let ly = sy * h.y;
            Vec3::new(
                centre.x + (c * lx - s * ly),
                centre.y + (s * lx + c * ly),
                centre.z + sz * h.z,
            )
        };
        let faces: [[(f32, f32, f32); 4]; 6] = [
            [(1., -1., -1.), (1., 1., -1.), (1., 1., 1.), (1., -1., 1.)],
            [
                (-1., 1., -1.),
                (-1., -1., -1.),
                (-1., -1., 1.),
                (-1., 1., 1.),
            ],
            [(1., 1., -1.), (-1., 1., -1.), (-1., 1., 1.), (1., 1., 1.)],
            [
                (-1., -1., -1.),
                (1., -1., -1.),
                (1., -1., 1.),
                (-1., -1., 1.),
            ],
            [(-1., -1., 1.), (1., -1., 1.), (1., 1., 1.), (-1., 1., 1.)],
            [
                (-1., -1., -1.),
                (-1., 1., -1.),
                (1., 1., -1.),
                (1., -1., -1.),
            ],
        ];
        for f in faces {
            self.quads.push(Quad {
                corners: f.map(|(x, y, z)| p(x, y, z)),
                surface: Surface::Flat(colour),
            });
        }
    }

    /// How many quads the scene holds.
    pub fn quad_count(&self) -> usize {
        self.quads.len()
    }

    /// Drops every quad after the first `quad_count` (no-op when there are fewer), so a caller
    /// can push dynamic geometry for one frame and pop it again. Textures stay.
    pub fn truncate(&mut self, quad_count: usize) {
        self.quads.truncate(quad_count);
    }

    /// The quads in drawing order.
    pub fn quads(&self) -> &[Quad] {
        &self.quads
    }

    /// Mutable access to the quads, e.g. to move dynamic geometry in place.
    pub fn quads_mut(&mut self) -> &mut [Quad] {
        &mut self.quads
    }

    /// Checks what rendering relies on: finite corners, texture ids this scene holds, and
    /// texel counts that match texture sizes. The rasterizer calls this before drawing.
    pub fn validate(&self) -> Result<(), RenderError> {
        for (i, t) in self.textures.iter().enumerate() {
            t.check(i as u32)?;
        }
        for (quad, q) in self.quads.iter().enumerate() {
            for corner in q.corners {
                if !corner.is_finite() {
                    return Err(RenderError::NonFiniteGeometry {
                        quad,
                        corner: corner.to_array(),
                    });
                }
            }
            if let Surface::Textured(id) = q.surface
                && id.index() >= self.textures.len()
            {
                return Err(RenderError::BadTextureId {
                    quad,
                    id: id.0,
                    count: self.textures.len(),
                });
            }
        }
        Ok(())
    }
}

/// `a · b` in a fixed order.
pub(crate) fn dot(a: Vec3, b: Vec3) -> f32 {
    a.x * b.x + a.y * b.y + a.z * b.z
}

/// `a × b` in a fixed order.
pub(crate) fn cross(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(
        a.y * b.z - a.z * b.y,
        a.z * b.x - a.x * b.z,
        a.x * b.y - a.y * b.x,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_faces_point_outwards() {
        let mut s = Scene::new([0; 3]);
        let centre = Vec3::new(1.0, 2.0, 0.5);
        s.add_box(centre, Vec3::new(0.4, 0.3, 0.5), 0.7, [255, 0, 0]);
        assert_eq!(s.quad_count(), 6);
        for q in s.quads() {
            let n = q.normal().unwrap();
            let mid = (q.corners[0] + q.corners[1] + q.corners[2] + q.corners[3]) / 4.0;
            assert!(dot(n, mid - centre) > 0.0, "{q:?}");
            // Planar: every corner on the plane through corner 0.
            for c in q.corners {
                assert!(dot(n, c - q.corners[0]).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn vertical_and_horizontal_quads_face_the_documented_side() {
        let w = Quad::vertical(
            Vec2::new(0.0, 0.0),
            Vec2::new(0.0, 10.0),
            0.0,
            2.5,
            Surface::Flat([1; 3]),
        );
        let n = w.normal().unwrap();
        assert!((n - Vec3::X).length() < 1e-6, "{n}");
        let f = Quad::horizontal(Vec2::ZERO, Vec2::ONE, 0.0, true, Surface::Flat([1; 3]));
        assert!((f.normal().unwrap() - Vec3::Z).length() < 1e-6);
        let c = Quad::horizontal(Vec2::ZERO, Vec2::ONE, 2.0, false, Surface::Flat([1; 3]));
        assert!((c.normal().unwrap() + Vec3::Z).length() < 1e-6);
        let flat = Quad::new([Vec3::ZERO; 4], Surface::Flat([0; 3]));
        assert_eq!(flat.normal(), None);
    }

    #[test]
    fn truncate_pops_dynamic_geometry() {
        let mut s = Scene::new([0; 3]);
        s.add_box(Vec3::ZERO, Vec3::ONE, 0.0, [1; 3]);
        let n = s.quad_count();
        s.add_quad(Quad::horizontal(
            Vec2::ZERO,
            Vec2::ONE,
            3.0,
            true,
            Surface::Flat([9; 3]),
        ));
        assert_eq!(s.quad_count(), n + 1);
        s.truncate(n);
        assert_eq!(s.quad_count(), n);
        s.truncate(100);
        assert_eq!(s.quad_count(), n);
    }

    #[test]
    fn validate_reports_bad_ids_textures_and_geometry() {
        let mut s = Scene::new([0; 3]);
        let mut other = Scene::new([0; 3]);
        other.add_texture(Texture::text("A", [0; 3], [255; 3], 1).unwrap());
        let foreign = other.add_texture(Texture::text("B", [0; 3], [255; 3], 1).unwrap());
        s.add_quad(Quad::horizontal(
            Vec2::ZERO,
            Vec2::ONE,
            0.0,
            true,
            Surface::Textured(foreign),
        ));
        assert!(matches!(
            s.validate(),
            Err(RenderError::BadTextureId {
                quad: 0,
                id: 1,
                count: 0
            })
        ));
        s.truncate(0);
        s.add_texture(Texture {
            width: 3,
            height: 3,
            texels: vec![[0; 3]; 2],
        });
        assert!(matches!(
            s.validate(),
            Err(RenderError::BadTexture { id: 0, .. })
        ));
        let mut s = Scene::new([0; 3]);
        s.add_quad(Quad::new(
            [Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 0.0, 0.0), Vec3::Y],
            Surface::Flat([0; 3]),
        ));
        assert!(matches!(
            s.validate(),
            Err(RenderError::NonFiniteGeometry { quad: 0, .. })
        ));
    }
}
