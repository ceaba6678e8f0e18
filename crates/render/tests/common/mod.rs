//! The reference scene of the golden tests.

#![allow(dead_code)]

use glam::{Vec2, Vec3};
use siams_render::{Camera, DECAL_OFFSET, Quad, Scene, Surface, Texture, TopView};

pub const SKY: [u8; 3] = [135, 206, 235];
pub const RED: [u8; 3] = [200, 30, 30];
pub const BLUE: [u8; 3] = [30, 50, 200];

/// A 10 m × 10 m room: four 2.5 m walls of distinct colours, a grey floor, no ceiling, a red box
/// at (3, 8.5) and a blue one at (7, 8.5) (half size 0.4), "LE" on the left wall x = 0 and "RI"
/// on the right wall x = 10, both centred at y = 5, 1.6 m × 0.8 m at heights 1.1–1.9 m.
pub fn reference_scene() -> Scene {
    let mut s = Scene::new(SKY);
    let c = Vec2::new;
    let walls = [
        (c(10.0, 0.0), c(0.0, 0.0), [170, 150, 120]), // south, y = 0
        (c(0.0, 10.0), c(10.0, 10.0), [120, 170, 140]), // north, y = 10
        (c(0.0, 0.0), c(0.0, 10.0), [150, 140, 190]), // west (left), x = 0
        (c(10.0, 10.0), c(10.0, 0.0), [190, 180, 100]), // east (right), x = 10
    ];
    for (a, b, col) in walls {
        s.add_quad(Quad::vertical(a, b, 0.0, 2.5, Surface::Flat(col)));
    }
    s.add_quad(Quad::horizontal(
        Vec2::ZERO,
        Vec2::splat(10.0),
        0.0,
        true,
        Surface::Flat([128, 128, 128]),
    ));
    s.add_box(Vec3::new(3.0, 8.5, 0.4), Vec3::splat(0.4), 0.0, RED);
    s.add_box(Vec3::new(7.0, 8.5, 0.4), Vec3::splat(0.4), 0.0, BLUE);
    let le = s.add_texture(Texture::text("LE", [20, 20, 20], [240, 240, 240], 2).unwrap());
    let ri = s.add_texture(Texture::text("RI", [20, 20, 20], [240, 240, 240], 2).unwrap());
    let (x_left, x_right) = (DECAL_OFFSET, 10.0 - DECAL_OFFSET);
    s.add_quad(Quad::vertical(
        c(x_left, 4.2),
        c(x_left, 5.8),
        1.1,
        1.9,
        Surface::Textured(le),
    ));
    s.add_quad(Quad::vertical(
        c(x_right, 5.8),
        c(x_right, 4.2),
        1.1,
        1.9,
        Surface::Textured(ri),
    ));
    s
}

/// The four golden poses, camera height 1.5 m.
pub fn poses() -> [(&'static str, Camera); 4] {
    use core::f32::consts::{FRAC_PI_2, PI};
    let at = |x: f32, y: f32| Vec3::new(x, y, 1.5);
    [
        (
            "start facing the boxes",
            Camera::new(at(5.0, 1.5), FRAC_PI_2, 0.0),
        ),
        ("centre facing LE", Camera::new(at(5.0, 5.0), PI, 0.0)),
        ("centre facing RI", Camera::new(at(5.0, 5.0), 0.0, 0.0)),
        (
            "corner, close to the walls, looking down",
            Camera::new(at(9.5, 9.4), 200.0_f32.to_radians(), -0.15),
        ),
    ]
}

pub fn room_view() -> TopView {
    TopView::new(Vec2::ZERO, Vec2::splat(10.0))
}
