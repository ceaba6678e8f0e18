//! The deterministic CPU rasterizer.
//!
//! Pipeline per quad, in scene order: validate, shade (flat, per face), cull back faces, map the
//! four corners to homogeneous image coordinates `(X, Y, W)`, clip against the near plane
//! (`W ≥ NEAR`, perspective only) and a one-pixel guard band around the image
//! (Sutherland–Hodgman into stack arrays), divide, and fill the convex polygon row by row.
//! A pixel is covered when its centre lies inside or on the polygon's boundary. Depth, `1/W` and
//! the texture coordinates divided by `W` are linear functions of the image position computed
//! from the quad's plane (not from the clipped vertices), so clipping never shifts textures.

// `!(a > b)` is deliberate throughout: a NaN must fail the test and skip the work.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use glam::{Vec2, Vec3};

use crate::camera::{NEAR, TopMapping};
use crate::scene::dot;
use crate::{Camera, Quad, RenderError, Rgb, Scene, Surface, Texture, TopView};

/// Ambient term of the flat shading.
pub const AMBIENT: f32 = 0.55;
/// Diffuse term of the flat shading.
pub const DIFFUSE: f32 = 0.45;
/// Unit direction towards the light (fixed, from above and from +x/+y): walls facing +x, +y
/// and the floor get different brightness, walls facing −x and −y get the ambient term only.
pub const LIGHT_DIRECTION: Vec3 = Vec3::new(0.3, 0.5, 0.812_404_2);

/// Clip guard band around the image, in pixels.
const GUARD: f32 = 1.0;
/// Room for a clipped polygon: 4 corners + 1 per clip plane (5 planes), with margin.
const MAX_VERTS: usize = 16;

/// Brightness factor of a face with unit normal `normal`:
/// `AMBIENT + DIFFUSE · max(0, normal · LIGHT_DIRECTION)`.
pub fn shade_factor(normal: Vec3) -> f32 {
    let l = dot(normal, LIGHT_DIRECTION);
    AMBIENT + DIFFUSE * if l > 0.0 { l } else { 0.0 }
}

/// The factor as a 16.16 fixed-point multiplier in `0..=65536`.
fn shade_fixed(normal: Vec3) -> u32 {
    let s = shade_factor(normal) * 65536.0 + 0.5;
    (if s > 65536.0 { 65536.0 } else { s }) as u32
}

fn apply(c: Rgb, s: u32) -> Rgb {
    c.map(|v| ((u32::from(v) * s + 32768) >> 16) as u8)
}

/// `colour` as drawn on a face with unit normal `normal`: every channel times
/// [`shade_factor`], rounded to the nearest integer (computed in 16.16 fixed point, exactly
/// what the rasterizer writes).
pub fn shade(colour: Rgb, normal: Vec3) -> Rgb {
    apply(colour, shade_fixed(normal))
}

/// A linear function `c + x·X + y·Y` of the continuous image position.
#[derive(Clone, Copy, Debug, Default)]
struct Lin {
    c: f32,
    x: f32,
    y: f32,
}

impl Lin {
    fn scaled_plus(self, s: f32, other: Lin) -> Lin {
        Lin {
            c: self.c * s + other.c,
            x: self.x * s + other.x,
            y: self.y * s + other.y,
        }
    }
}

enum Paint<'a> {
    Flat(Rgb),
    Textured {
        texture: &'a Texture,
        shade: u32,
        /// `u / W`, `v / W` and `1 / W` as functions of the image position.
        uw: Lin,
        vw: Lin,
        iw: Lin,
    },
}

/// Texture coordinate gradients of a quad: `u(p) = gu · (p − c0)`, `v(p) = 1 − gt · (p − c0)`.
fn uv_gradients(q: &Quad) -> Option<(Vec3, Vec3)> {
    let [c0, c1, _, c3] = q.corners;
    let eu = c1 - c0;
    let ev = c3 - c0;
    let a = dot(eu, eu);
    let b = dot(eu, ev);
    let c = dot(ev, ev);
    let det = a * c - b * b;
    if !(det > 1e-12 * a * c) || !(det > 0.0) {
        return None;
    }
    let gu = (eu * c - ev * b) / det;
    let gt = (ev * a - eu * b) / det;
    Some((gu, gt))
}

/// How quad `q` (normal `n`) is painted: its flat colour shaded, or its texture with the
/// `(u/W, v/W, 1/W)` that `coords` derives from the texture gradients `(gu, gt)` (see
/// [`uv_gradients`]). `None` when the texture is missing or the quad degenerate: skip it.
fn paint_of<'s>(
    scene: &'s Scene,
    q: &Quad,
    n: Vec3,
    coords: impl FnOnce(Vec3, Vec3) -> (Lin, Lin, Lin),
) -> Option<Paint<'s>> {
    Some(match q.surface {
        Surface::Flat(c) => Paint::Flat(shade(c, n)),
        Surface::Textured(id) => {
            let texture = scene.texture(id)?;
            let (gu, gt) = uv_gradients(q)?;
            let (uw, vw, iw) = coords(gu, gt);
            Paint::Textured {
                texture,
                shade: shade_fixed(n),
                uw,
                vw,
                iw,
            }
        }
    })
}

#[derive(Clone, Copy)]
struct Edge {
    /// x of the edge line at the row centre is `x0 + slope · (yc − y0)`.
    x0: f32,
    y0: f32,
    slope: f32,
    /// +1: upper bound on x; −1: lower bound; 0: horizontal, test `hx · (yc − y0) ≥ 0`.
    kind: i8,
    hx: f32,
}

const NO_EDGE: Edge = Edge {
    x0: 0.0,
    y0: 0.0,
    slope: 0.0,
    kind: 0,
    hx: 0.0,
};

/// Renders [`Scene`]s into RGB8 buffers of a fixed size; owns the depth buffer.
///
/// `render` and `render_top` do not allocate. Back faces (corners clockwise as seen from the
/// camera) are skipped in the perspective view unless
/// [`set_backface_culling`](Self::set_backface_culling) turns that off; the top view always
/// draws only surfaces facing up, so a ceiling never hides the room and walls (seen edge-on) do
/// not show.
#[derive(Clone, Debug)]
pub struct Rasterizer {
    width: u32,
    height: u32,
    depth: Vec<f32>,
    cull: bool,
}

impl Rasterizer {
    /// A rasterizer for `width` × `height` images (allocates the depth buffer once).
    pub fn new(width: u32, height: u32) -> Self {
        Rasterizer {
            width,
            height,
            depth: vec![0.0; width as usize * height as usize],
            cull: true,
        }
    }

    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Bytes of one image: `width * height * 3`.
    pub fn buffer_len(&self) -> usize {
        self.depth.len() * 3
    }

    /// Whether the perspective view skips back faces (default `true`).
    pub fn backface_culling(&self) -> bool {
        self.cull
    }

    /// Turns back-face culling of the perspective view on or off; off draws quads from both
    /// sides (with the shading of their front side).
    pub fn set_backface_culling(&mut self, on: bool) {
        self.cull = on;
    }

    /// The perspective image of `scene` seen by `camera`, into `out` (`width * height * 3`
    /// bytes, row-major, top row first). Errors (wrong buffer size, invalid camera, invalid
    /// scene) leave `out` untouched.
    pub fn render(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        out: &mut [u8],
    ) -> Result<(), RenderError> {
        crate::error::check_rgb_len(self.width, self.height, out.len())?;
        camera.validate()?;
        scene.validate()?;
        self.clear(scene.background(), 0.0, out);

        let (w, h) = (self.width as f32, self.height as f32);
        let focal = camera.focal_px(self.height);
        let (cx, cy) = (w * 0.5, h * 0.5);
        let (fwd, right, up) = camera.basis();
        let eye = camera.position;
        // The viewing ray through image point (X, Y), scaled to unit forward depth.
        let ray0 = fwd - right * (cx / focal) + up * (cy / focal);
        let ray_x = right / focal;
        let ray_y = -up / focal;
        let planes = [
            [0.0, 0.0, 1.0, -NEAR],
            [1.0, 0.0, GUARD, 0.0],
            [-1.0, 0.0, w + GUARD, 0.0],
            [0.0, 1.0, GUARD, 0.0],
            [0.0, -1.0, h + GUARD, 0.0],
        ];

        for q in scene.quads() {
            let Some(n) = q.normal() else { continue };
            // Signed distance of the eye in front of the plane; D = n·(c0 − eye) = −side.
            let side = dot(n, eye - q.corners[0]);
            if !(side.abs() > 1e-7) || (self.cull && side < 0.0) {
                continue;
            }
            let dd = -side;
            // 1/W along the ray: n·ray / D.
            let inv_w = Lin {
                c: dot(n, ray0) / dd,
                x: dot(n, ray_x) / dd,
                y: dot(n, ray_y) / dd,
            };
            let paint = paint_of(scene, q, n, |gu, gt| {
                let rel = eye - q.corners[0];
                // u/W = u(eye)·(1/W) + gu·ray, likewise for v = 1 − gt·(p − c0).
                let uw = inv_w.scaled_plus(
                    dot(gu, rel),
                    Lin {
                        c: dot(gu, ray0),
                        x: dot(gu, ray_x),
                        y: dot(gu, ray_y),
                    },
                );
                let vw = inv_w.scaled_plus(
                    1.0 - dot(gt, rel),
                    Lin {
                        c: -dot(gt, ray0),
                        x: -dot(gt, ray_x),
                        y: -dot(gt, ray_y),
                    },
                );
                (uw, vw, inv_w)
            });
            let Some(paint) = paint else { continue };
            let mut poly = [[0.0f32; 3]; MAX_VERTS];
            for (v, c) in poly.iter_mut().zip(q.corners) {
                let rel = c - eye;
                let r = dot(rel, right);
                let u = dot(rel, up);
                let f = dot(rel, fwd);
                *v = [cx * f + focal * r, cy * f - focal * u, f];
            }
            let n_verts = clip_all(&mut poly, 4, &planes);
            self.fill(&poly[..n_verts], inv_w, &paint, out);
        }
        Ok(())
    }

    /// The orthographic view from above of `view`'s rectangle, letterboxed into the image
    /// (see [`TopView`]). Only surfaces facing up are drawn, the highest wins. Errors leave
    /// `out` untouched.
    pub fn render_top(
        &mut self,
        scene: &Scene,
        view: &TopView,
        out: &mut [u8],
    ) -> Result<(), RenderError> {
        crate::error::check_rgb_len(self.width, self.height, out.len())?;
        let m: TopMapping = view.mapping(self.width, self.height)?;
        scene.validate()?;
        self.clear(scene.background(), f32::NEG_INFINITY, out);

        let (w, h) = (self.width as f32, self.height as f32);
        let k = 1.0 / m.scale;
        // World x = x0 + k·X, y = y0 − k·Y.
        let x0 = m.min.x - m.offset.x * k;
        let y0 = m.max.y + m.offset.y * k;
        // Clip to the view rectangle itself, so the letterbox bands stay background.
        let lo = m.to_image(Vec2::new(m.min.x, m.max.y));
        let hi = m.to_image(Vec2::new(m.max.x, m.min.y));
        let planes = [
            [1.0, 0.0, 0.0, -lo.x.max(-GUARD)],
            [-1.0, 0.0, 0.0, hi.x.min(w + GUARD)],
            [0.0, 1.0, 0.0, -lo.y.max(-GUARD)],
            [0.0, -1.0, 0.0, hi.y.min(h + GUARD)],
        ];
        let one = Lin {
            c: 1.0,
            x: 0.0,
            y: 0.0,
        };
        for q in scene.quads() {
            let Some(n) = q.normal() else { continue };
            if !(n.z > 1e-6) {
                continue;
            }
            let c0 = q.corners[0];
            let d = dot(n, c0);
            // Height of the plane: z = (d − nx·x − ny·y) / nz.
            let z = Lin {
                c: (d - n.x * x0 - n.y * y0) / n.z,
                x: -(n.x * k) / n.z,
                y: (n.y * k) / n.z,
            };
            let paint = paint_of(scene, q, n, |gu, gt| {
                // g·(p − c0) with p = (x0 + kX, y0 − kY, z(X, Y)).
                let lin = |g: Vec3| Lin {
                    c: g.x * (x0 - c0.x) + g.y * (y0 - c0.y) + g.z * (z.c - c0.z),
                    x: g.x * k + g.z * z.x,
                    y: -(g.y * k) + g.z * z.y,
                };
                let st = lin(gt);
                let vw = Lin {
                    c: 1.0 - st.c,
                    x: -st.x,
                    y: -st.y,
                };
                (lin(gu), vw, one)
            });
            let Some(paint) = paint else { continue };
            let mut poly = [[0.0f32; 3]; MAX_VERTS];
            for (v, c) in poly.iter_mut().zip(q.corners) {
                let p = m.to_image(c.truncate());
                *v = [p.x, p.y, 1.0];
            }
            let n_verts = clip_all(&mut poly, 4, &planes);
            self.fill(&poly[..n_verts], z, &paint, out);
        }
        Ok(())
    }

    fn clear(&mut self, background: Rgb, depth: f32, out: &mut [u8]) {
        for px in out.chunks_exact_mut(3) {
            px.copy_from_slice(&background);
        }
        self.depth.fill(depth);
    }

    /// Fills the convex polygon `verts` (homogeneous image coordinates, `W > 0`), keeping a
    /// pixel where `key` (larger is nearer) beats the depth buffer.
    fn fill(&mut self, verts: &[[f32; 3]], key: Lin, paint: &Paint, out: &mut [u8]) {
        let n = verts.len();
        if n < 3 {
            return;
        }
        let mut pts = [[0.0f32; 2]; MAX_VERTS];
        let (mut ymin, mut ymax) = (f32::INFINITY, f32::NEG_INFINITY);
        for (p, v) in pts.iter_mut().zip(verts) {
            *p = [v[0] / v[2], v[1] / v[2]];
            ymin = ymin.min(p[1]);
            ymax = ymax.max(p[1]);
        }
        let mut area2 = 0.0f32;
        for i in 0..n {
            let (p, q) = (pts[i], pts[(i + 1) % n]);
            area2 += p[0] * q[1] - q[0] * p[1];
        }
        if !(area2.abs() > 1e-9) {
            return;
        }
        let s = if area2 > 0.0 { 1.0f32 } else { -1.0 };
        let mut edges = [NO_EDGE; MAX_VERTS];
        for i in 0..n {
            let (p, q) = (pts[i], pts[(i + 1) % n]);
            let dx = q[0] - p[0];
            let dy = q[1] - p[1];
            // Inside: s·(dx·(y − py) − dy·(x − px)) ≥ 0.
            edges[i] = if dy == 0.0 {
                Edge {
                    y0: p[1],
                    hx: s * dx,
                    ..NO_EDGE
                }
            } else {
                Edge {
                    x0: p[0],
                    y0: p[1],
                    slope: dx / dy,
                    kind: if s * dy > 0.0 { 1 } else { -1 },
                    hx: 0.0,
                }
            };
        }
        let edges = &edges[..n];

        let width = self.width as usize;
        let wmax = self.width as f32 - 1.0;
        let hmax = self.height as f32 - 1.0;
        let row_lo = libm::ceilf(ymin - 0.5).max(0.0);
        let row_hi = libm::floorf(ymax - 0.5).min(hmax);
        if !(row_lo <= row_hi) {
            return;
        }
        for row in row_lo as usize..=row_hi as usize {
            let yc = row as f32 + 0.5;
            let (mut xlo, mut xhi) = (f32::NEG_INFINITY, f32::INFINITY);
            let mut empty = false;
            for e in edges {
                match e.kind {
                    1 => xhi = xhi.min(e.x0 + e.slope * (yc - e.y0)),
                    -1 => xlo = xlo.max(e.x0 + e.slope * (yc - e.y0)),
                    _ => empty |= e.hx * (yc - e.y0) < 0.0,
                }
            }
            if empty {
                continue;
            }
            let lo = libm::ceilf(xlo - 0.5).max(0.0);
            let hi = libm::floorf(xhi - 0.5).min(wmax);
            if !(lo <= hi) {
                continue;
            }
            let (lo, hi) = (lo as usize, hi as usize);
            let base = row * width;
            let depth = &mut self.depth[base + lo..=base + hi];
            let pixels = &mut out[(base + lo) * 3..(base + hi + 1) * 3];
            let krow = key.c + key.y * yc;
            match paint {
                Paint::Flat(colour) => {
                    for (i, (z, px)) in depth.iter_mut().zip(pixels.chunks_exact_mut(3)).enumerate()
                    {
                        let xc = (lo + i) as f32 + 0.5;
                        let kk = krow + key.x * xc;
                        if kk > *z {
                            *z = kk;
                            px.copy_from_slice(colour);
                        }
                    }
                }
                Paint::Textured {
                    texture,
                    shade,
                    uw,
                    vw,
                    iw,
                } => {
                    let (tw, th) = (texture.width as f32, texture.height as f32);
                    let (twi, thi) = (texture.width as i32 - 1, texture.height as i32 - 1);
                    let urow = uw.c + uw.y * yc;
                    let vrow = vw.c + vw.y * yc;
                    let irow = iw.c + iw.y * yc;
                    for (i, (z, px)) in depth.iter_mut().zip(pixels.chunks_exact_mut(3)).enumerate()
                    {
                        let xc = (lo + i) as f32 + 0.5;
                        let kk = krow + key.x * xc;
                        if kk > *z {
                            *z = kk;
                            let inv = irow + iw.x * xc;
                            let u = (urow + uw.x * xc) / inv;
                            let v = (vrow + vw.x * xc) / inv;
                            let tx = ((u * tw) as i32).clamp(0, twi);
                            let ty = ((v * th) as i32).clamp(0, thi);
                            let t =
                                texture.texels[ty as usize * texture.width as usize + tx as usize];
                            px.copy_from_slice(&apply(t, *shade));
                        }
                    }
                }
            }
        }
    }
}

/// Clips the polygon `poly[..n]` against every plane `a·X + b·Y + c·W + d ≥ 0` in turn
/// (Sutherland–Hodgman) and returns the new vertex count; the result is in `poly`.
fn clip_all(poly: &mut [[f32; 3]; MAX_VERTS], mut n: usize, planes: &[[f32; 4]]) -> usize {
    let mut tmp = [[0.0f32; 3]; MAX_VERTS];
    for pl in planes {
        if n < 3 {
            return 0;
        }
        let dist = |v: &[f32; 3]| pl[0] * v[0] + pl[1] * v[1] + pl[2] * v[2] + pl[3];
        let mut m = 0;
        let mut push = |v: [f32; 3], m: &mut usize| {
            if *m < MAX_VERTS {
                tmp[*m] = v;
                *m += 1;
            }
        };
        let mut prev = poly[n - 1];
        let mut dp = dist(&prev);
        for &cur in poly.iter().take(n) {
            let dc = dist(&cur);
            if (dc >= 0.0) != (dp >= 0.0) {
                let t = dp / (dp - dc);
                push(
                    [
                        prev[0] + t * (cur[0] - prev[0]),
                        prev[1] + t * (cur[1] - prev[1]),
                        prev[2] + t * (cur[2] - prev[2]),
                    ],
                    &mut m,
                );
            }
            if dc >= 0.0 {
                push(cur, &mut m);
            }
            prev = cur;
            dp = dc;
        }
        poly[..m].copy_from_slice(&tmp[..m]);
        n = m;
    }
    if n < 3 { 0 } else { n }
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3};

    use super::*;
    use crate::{DECAL_OFFSET, OBS_HEIGHT, OBS_WIDTH, TextureId};

    const SKY: Rgb = [135, 206, 235];
    const RED: Rgb = [220, 30, 30];
    const BLUE: Rgb = [30, 40, 220];
    const WALL: Rgb = [200, 180, 120];

    fn obs() -> (Rasterizer, Vec<u8>) {
        let r = Rasterizer::new(OBS_WIDTH, OBS_HEIGHT);
        let buf = vec![0u8; r.buffer_len()];
        (r, buf)
    }

    fn px(buf: &[u8], width: u32, x: u32, y: u32) -> Rgb {
        let i = ((y * width + x) * 3) as usize;
        [buf[i], buf[i + 1], buf[i + 2]]
    }

    fn level(position: Vec3, yaw: f32) -> Camera {
        Camera::new(position, yaw, 0.0)
    }

    #[test]
    fn shading_formula() {
        assert_eq!(shade_factor(-Vec3::X), AMBIENT);
        let up = shade_factor(Vec3::Z);
        assert!((up - (AMBIENT + DIFFUSE * LIGHT_DIRECTION.z)).abs() < 1e-6);
        assert!((LIGHT_DIRECTION.length() - 1.0).abs() < 1e-6);
        assert_eq!(shade([255; 3], LIGHT_DIRECTION), [255; 3]);
        assert_eq!(shade([0; 3], Vec3::Z), [0; 3]);
        // 200 · 0.55 = 110.
        assert_eq!(shade([200, 100, 0], -Vec3::X), [110, 55, 0]);
        // 100 · 0.9156 = 91.56 → 92.
        assert_eq!(shade([100; 3], Vec3::Z), [92; 3]);
    }

    #[test]
    fn box_straight_ahead_fills_the_centre_with_its_shaded_colour() {
        let mut s = Scene::new(SKY);
        s.add_box(Vec3::new(3.0, 0.0, 1.5), Vec3::splat(0.4), 0.0, RED);
        let (mut r, mut buf) = obs();
        r.render(&s, &level(Vec3::new(0.0, 0.0, 1.5), 0.0), &mut buf)
            .unwrap();
        let face = shade(RED, -Vec3::X);
        // The −x face, 2.6 m away, spans about ±0.4/2.6·52 ≈ ±8 px around the centre.
        for (x, y) in [(40, 30), (39, 29), (34, 25), (45, 35)] {
            assert_eq!(px(&buf, OBS_WIDTH, x, y), face, "({x}, {y})");
        }
        for (x, y) in [(0, 0), (79, 59), (40, 15), (55, 30), (25, 30)] {
            assert_eq!(px(&buf, OBS_WIDTH, x, y), SKY, "({x}, {y})");
        }
        // Symmetric about the centre column: 40 columns each side.
        let count = |x0: u32, x1: u32| {
            (0..OBS_HEIGHT)
                .flat_map(|y| (x0..x1).map(move |x| (x, y)))
                .filter(|&(x, y)| px(&buf, OBS_WIDTH, x, y) != SKY)
                .count()
        };
        assert_eq!(count(0, 40), count(40, 80));
        assert!(count(0, 80) > 100);
    }

    #[test]
    fn things_behind_the_camera_are_invisible() {
        let mut s = Scene::new(SKY);
        s.add_box(Vec3::new(-3.0, 0.0, 1.5), Vec3::splat(0.4), 0.0, RED);
        s.add_box(Vec3::new(0.0, 0.0, 1.5), Vec3::splat(0.01), 0.0, RED); // straddles the eye
        let (mut r, mut buf) = obs();
        r.render(&s, &level(Vec3::new(0.0, 0.0, 1.5), 0.0), &mut buf)
            .unwrap();
        assert!(buf.chunks(3).all(|p| p == SKY));
    }

    fn room() -> Scene {
        let mut s = Scene::new(SKY);
        let c = |x, y| Vec2::new(x, y);
        let walls = [
            (c(10.0, 0.0), c(0.0, 0.0), [200, 60, 60]),
            (c(0.0, 10.0), c(10.0, 10.0), [60, 200, 60]),
            (c(0.0, 0.0), c(0.0, 10.0), [60, 60, 200]),
            (c(10.0, 10.0), c(10.0, 0.0), [200, 200, 60]),
        ];
        for (a, b, col) in walls {
            s.add_quad(Quad::vertical(a, b, 0.0, 2.5, Surface::Flat(col)));
        }
        s.add_quad(Quad::horizontal(
            Vec2::ZERO,
            Vec2::splat(10.0),
            0.0,
            true,
            Surface::Flat([128; 3]),
        ));
        s
    }

    #[test]
    fn near_plane_crossings_give_only_background_or_surface_colours() {
        let s = room();
        let mut allowed = vec![SKY];
        for q in s.quads() {
            if let Surface::Flat(c) = q.surface {
                allowed.push(shade(c, q.normal().unwrap()));
            }
        }
        let (mut r, mut buf) = obs();
        // A small deterministic LCG over poses, many right against a wall or in a corner.
        let mut state: u32 = 12345;
        let mut next = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1u32 << 24) as f32
        };
        let mut wall_pixels = 0;
        for i in 0..300 {
            let edge = |t: f32| {
                if t < 0.5 {
                    0.06 + t * 0.2
                } else {
                    9.94 - (t - 0.5) * 0.2
                }
            };
            let (a, b) = (next(), next());
            let pos = match i % 3 {
                0 => Vec3::new(edge(a), b * 10.0, 1.5),
                1 => Vec3::new(a * 10.0, edge(b), 1.5),
                _ => Vec3::new(edge(a), edge(b), 0.06 + next() * 2.3),
            };
            let cam = Camera::new(pos, next() * 6.3, (next() - 0.5) * 3.0);
            r.render(&s, &cam, &mut buf).unwrap();
            for p in buf.chunks(3) {
                assert!(allowed.iter().any(|a| a == p), "pose {cam:?}: colour {p:?}");
                wall_pixels += usize::from(p != SKY);
            }
        }
        assert!(wall_pixels > 300 * 2000, "{wall_pixels}");
        // Inside the room with a ceiling there is no sky at all.
        let mut s = s;
        s.add_quad(Quad::horizontal(
            Vec2::ZERO,
            Vec2::splat(10.0),
            2.5,
            false,
            Surface::Flat([250; 3]),
        ));
        r.render(&s, &level(Vec3::new(0.1, 5.0, 1.5), 1.2), &mut buf)
            .unwrap();
        assert!(buf.chunks(3).all(|p| p != SKY));
    }

    #[test]
    fn nearer_surfaces_occlude_farther_ones_in_either_order() {
        for red_first in [true, false] {
            let mut s = Scene::new(SKY);
            let near =
                |s: &mut Scene| s.add_box(Vec3::new(3.0, 0.0, 1.5), Vec3::splat(0.3), 0.0, RED);
            let far =
                |s: &mut Scene| s.add_box(Vec3::new(6.0, 0.0, 1.5), Vec3::splat(1.0), 0.0, BLUE);
            if red_first {
                near(&mut s);
                far(&mut s);
            } else {
                far(&mut s);
                near(&mut s);
            }
            let (mut r, mut buf) = obs();
            r.render(&s, &level(Vec3::new(0.0, 0.0, 1.5), 0.0), &mut buf)
                .unwrap();
            assert_eq!(px(&buf, OBS_WIDTH, 40, 30), shade(RED, -Vec3::X));
            // The blue box is wider: its rim shows around the red one.
            assert_eq!(px(&buf, OBS_WIDTH, 40, 30 - 8), shade(BLUE, -Vec3::X));
            assert_eq!(px(&buf, OBS_WIDTH, 40 + 8, 30), shade(BLUE, -Vec3::X));
        }
    }

    fn letter_scene(text: &str) -> (Scene, Rgb) {
        let mut s = Scene::new(SKY);
        s.add_quad(Quad::vertical(
            Vec2::new(0.0, 0.0),
            Vec2::new(0.0, 10.0),
            0.0,
            2.5,
            Surface::Flat(WALL),
        ));
        let fg = [0, 0, 0];
        let id = s.add_texture(Texture::text(text, fg, [255; 3], 1).unwrap());
        s.add_quad(Quad::vertical(
            Vec2::new(DECAL_OFFSET, 4.2),
            Vec2::new(DECAL_OFFSET, 5.8),
            1.1,
            1.9,
            Surface::Textured(id),
        ));
        (s, fg)
    }

    #[test]
    fn text_on_a_wall_reads_left_to_right_and_upright() {
        let (s, fg) = letter_scene("LE");
        let (mut r, mut buf) = obs();
        let cam = level(Vec3::new(1.5, 5.0, 1.5), core::f32::consts::PI);
        r.render(&s, &cam, &mut buf).unwrap();
        let ink: Vec<(u32, u32)> = (0..OBS_HEIGHT)
            .flat_map(|y| (0..OBS_WIDTH).map(move |x| (x, y)))
            .filter(|&(x, y)| px(&buf, OBS_WIDTH, x, y) == fg)
            .collect();
        assert!(ink.len() > 100, "{}", ink.len());
        let (x0, x1) = (
            ink.iter().map(|p| p.0).min().unwrap(),
            ink.iter().map(|p| p.0).max().unwrap(),
        );
        let (y0, y1) = (
            ink.iter().map(|p| p.1).min().unwrap(),
            ink.iter().map(|p| p.1).max().unwrap(),
        );
        let mid = (x0 + x1) / 2;
        let width_of = |xs: &mut dyn Iterator<Item = u32>| {
            let v: Vec<u32> = xs.collect();
            (*v.iter().min().unwrap(), *v.iter().max().unwrap())
        };
        // Left half: an L — narrow stem at the top, at the left; a wide bar at the bottom.
        let top_l = width_of(&mut ink.iter().filter(|p| p.0 <= mid && p.1 == y0).map(|p| p.0));
        let bot_l = width_of(&mut ink.iter().filter(|p| p.0 <= mid && p.1 == y1).map(|p| p.0));
        assert!(top_l.1 - top_l.0 < 6, "{top_l:?}");
        assert_eq!(top_l.0, x0);
        assert!(bot_l.1 - bot_l.0 > 12, "{bot_l:?}");
        // Right half: an E — wide bars at top and bottom.
        let top_e = width_of(&mut ink.iter().filter(|p| p.0 > mid && p.1 == y0).map(|p| p.0));
        assert!(top_e.1 - top_e.0 > 12, "{top_e:?}");
        // The sign is centred on the view (y = 5 is straight ahead).
        assert!((x0 + x1).abs_diff(OBS_WIDTH) <= 3, "{x0}..{x1}");
        // Texels are shaded like flat surfaces: white background of the sign.
        assert_eq!(px(&buf, OBS_WIDTH, 40, 30), shade([255; 3], Vec3::X));
    }

    #[test]
    fn textures_are_perspective_correct() {
        // A checker floor seen at a grazing angle: every covered pixel shows the texel that the
        // pixel centre's ray hits (up to texel-boundary rounding).
        let mut s = Scene::new(SKY);
        let n = 8u32;
        let texels = (0..n * n)
            .map(|i| {
                if (i % n + i / n).is_multiple_of(2) {
                    [255; 3]
                } else {
                    [0; 3]
                }
            })
            .collect();
        let id = s.add_texture(Texture::new(n, n, texels).unwrap());
        s.add_quad(Quad::horizontal(
            Vec2::new(-4.0, 0.0),
            Vec2::new(4.0, 8.0),
            0.0,
            true,
            Surface::Textured(id),
        ));
        let cam = Camera::new(Vec3::new(0.3, -0.5, 1.2), 1.4, -0.35);
        let mut r = Rasterizer::new(160, 120);
        let mut buf = vec![0u8; r.buffer_len()];
        r.render(&s, &cam, &mut buf).unwrap();
        let (f, rt, up) = cam.basis();
        let focal = cam.focal_px(120);
        let (mut ok, mut total) = (0, 0);
        for y in 0..120 {
            for x in 0..160 {
                let a = (x as f32 + 0.5 - 80.0) / focal;
                let b = (60.0 - (y as f32 + 0.5)) / focal;
                let dir = f + rt * a + up * b;
                if dir.z >= 0.0 {
                    continue;
                }
                let t = -cam.position.z / dir.z;
                let hit = cam.position + dir * t;
                if !(hit.x > -3.9 && hit.x < 3.9 && hit.y > 0.1 && hit.y < 7.9) {
                    continue;
                }
                let (tu, tv) = ((hit.x + 4.0) / 8.0, 1.0 - hit.y / 8.0);
                let (tx, ty) = ((tu * 8.0) as u32, (tv * 8.0) as u32);
                let want = shade(
                    if (tx + ty).is_multiple_of(2) {
                        [255; 3]
                    } else {
                        [0; 3]
                    },
                    Vec3::Z,
                );
                total += 1;
                ok += usize::from(px(&buf, 160, x, y) == want);
            }
        }
        assert!(total > 3000, "{total}");
        assert!(ok * 100 >= total * 98, "{ok} of {total}");
    }

    #[test]
    fn top_view_puts_a_box_at_its_pixels_and_higher_surfaces_win() {
        let mut s = room();
        // A ceiling (facing down) must not hide anything from above.
        s.add_quad(Quad::horizontal(
            Vec2::ZERO,
            Vec2::splat(10.0),
            2.5,
            false,
            Surface::Flat([0; 3]),
        ));
        s.add_box(Vec3::new(3.0, 8.5, 0.4), Vec3::splat(0.4), 0.0, RED);
        // A second floor drawn after the box, below its top.
        s.add_quad(Quad::horizontal(
            Vec2::ZERO,
            Vec2::splat(10.0),
            0.001,
            true,
            Surface::Flat([100; 3]),
        ));
        let mut r = Rasterizer::new(200, 200);
        let mut buf = vec![0u8; r.buffer_len()];
        let view = TopView::new(Vec2::ZERO, Vec2::splat(10.0));
        r.render_top(&s, &view, &mut buf).unwrap();
        let top = shade(RED, Vec3::Z);
        // 20 px per metre: x 2.6..3.4 → columns 52..=67, y 8.1..8.9 → rows 22..=37.
        for y in 0..200 {
            for x in 0..200 {
                let inside = (52..=67).contains(&x) && (22..=37).contains(&y);
                let p = px(&buf, 200, x, y);
                if inside {
                    assert_eq!(p, top, "({x}, {y})");
                } else {
                    assert_eq!(p, shade([100; 3], Vec3::Z), "({x}, {y})");
                }
            }
        }
        // Letterboxing: a wide view leaves background bands above and below.
        let wide = TopView::new(Vec2::ZERO, Vec2::new(10.0, 5.0));
        r.render_top(&s, &wide, &mut buf).unwrap();
        assert_eq!(px(&buf, 200, 100, 10), SKY);
        assert_eq!(px(&buf, 200, 100, 190), SKY);
        assert_ne!(px(&buf, 200, 100, 100), SKY);
    }

    #[test]
    fn top_view_textures_read_upright_from_above() {
        let mut s = Scene::new(SKY);
        let fg = [0, 0, 0];
        let id = s.add_texture(Texture::text("L", fg, [255; 3], 1).unwrap());
        s.add_quad(Quad::horizontal(
            Vec2::ZERO,
            Vec2::new(7.0, 9.0),
            0.0,
            true,
            Surface::Textured(id),
        ));
        let mut r = Rasterizer::new(70, 90);
        let mut buf = vec![0u8; r.buffer_len()];
        r.render_top(&s, &TopView::new(Vec2::ZERO, Vec2::new(7.0, 9.0)), &mut buf)
            .unwrap();
        // 10 px per texel: the L's stem is texel column 1, rows 1..=7; its bar row 7.
        assert_eq!(px(&buf, 70, 15, 15), fg);
        assert_eq!(px(&buf, 70, 55, 75), fg);
        assert_eq!(px(&buf, 70, 55, 15), shade([255; 3], Vec3::Z));
    }

    #[test]
    fn backface_culling_can_be_turned_off() {
        let mut s = Scene::new(SKY);
        // Faces +x: its back is towards a camera on the −x side looking +x.
        s.add_quad(Quad::vertical(
            Vec2::new(3.0, -1.0),
            Vec2::new(3.0, 1.0),
            0.5,
            2.5,
            Surface::Flat(RED),
        ));
        let (mut r, mut buf) = obs();
        let cam = level(Vec3::new(0.0, 0.0, 1.5), 0.0);
        assert!(r.backface_culling());
        r.render(&s, &cam, &mut buf).unwrap();
        assert!(buf.chunks(3).all(|p| p == SKY));
        r.set_backface_culling(false);
        r.render(&s, &cam, &mut buf).unwrap();
        assert_eq!(px(&buf, OBS_WIDTH, 40, 30), shade(RED, Vec3::X));
    }

    #[test]
    fn bad_input_is_an_error_and_leaves_the_buffer_alone() {
        let s = room();
        let (mut r, _) = obs();
        let cam = level(Vec3::new(5.0, 5.0, 1.5), 0.0);
        for len in [
            0,
            OBS_WIDTH as usize * OBS_HEIGHT as usize * 3 - 1,
            80 * 60 * 4,
        ] {
            let mut buf = vec![7u8; len];
            let e = r.render(&s, &cam, &mut buf).unwrap_err();
            assert!(
                matches!(
                    e,
                    RenderError::BufferSize {
                        expected: 14400,
                        ..
                    }
                ),
                "{e}"
            );
            assert!(e.to_string().contains("14400"), "{e}");
            let view = TopView::new(Vec2::ZERO, Vec2::ONE);
            assert!(matches!(
                r.render_top(&s, &view, &mut buf),
                Err(RenderError::BufferSize { .. })
            ));
            assert!(buf.iter().all(|b| *b == 7));
        }
        let mut buf = vec![7u8; r.buffer_len()];
        let mut bad = s.clone();
        bad.add_quad(Quad::horizontal(
            Vec2::ZERO,
            Vec2::ONE,
            1.0,
            true,
            Surface::Textured(TextureId(3)),
        ));
        assert!(matches!(
            r.render(&bad, &cam, &mut buf),
            Err(RenderError::BadTextureId { id: 3, .. })
        ));
        let mut cam2 = cam;
        cam2.fov_y_deg = 0.0;
        assert!(matches!(
            r.render(&s, &cam2, &mut buf),
            Err(RenderError::InvalidCamera(_))
        ));
        let view = TopView::new(Vec2::ONE, Vec2::ZERO);
        assert!(matches!(
            r.render_top(&s, &view, &mut buf),
            Err(RenderError::InvalidView(_))
        ));
        assert!(buf.iter().all(|b| *b == 7));
    }

    #[test]
    fn odd_sizes_and_degenerate_quads_do_not_panic() {
        let mut s = room();
        s.add_quad(Quad::new([Vec3::ONE; 4], Surface::Flat(RED)));
        s.add_quad(Quad::new(
            [Vec3::ZERO, Vec3::X, Vec3::X, Vec3::ZERO],
            Surface::Flat(RED),
        ));
        let cam = level(Vec3::new(5.0, 5.0, 1.5), 0.3);
        for (w, h) in [(0, 0), (1, 1), (0, 5), (7, 0), (3, 200)] {
            let mut r = Rasterizer::new(w, h);
            let mut buf = vec![0u8; r.buffer_len()];
            r.render(&s, &cam, &mut buf).unwrap();
            r.render_top(&s, &TopView::new(Vec2::ZERO, Vec2::splat(10.0)), &mut buf)
                .unwrap();
        }
    }

    #[test]
    fn rendering_is_repeatable_with_a_reused_depth_buffer() {
        let s = room();
        let (mut r, mut a) = obs();
        let mut b = a.clone();
        let cam = level(Vec3::new(5.0, 5.0, 1.5), 0.3);
        r.render(&s, &cam, &mut a).unwrap();
        r.render(&s, &level(Vec3::new(2.0, 2.0, 1.5), 2.0), &mut b)
            .unwrap();
        r.render(&s, &cam, &mut b).unwrap();
        assert_eq!(a, b);
    }
}
