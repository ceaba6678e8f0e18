//! The navigation camera shows the letter signs (paper §VI-B: "LE" on the left wall, "RI" on the
//! right), upright and reading from left to right, from every pose that checks them.
//!
//! Regression: the signs were built with their corners clockwise as seen from the room, so the
//! rasteriser culled them as back faces and no frame ever showed a letter. Here, for poses inside
//! each letter's detectable area and facing it (specs across the paper's ranges), every pixel
//! whose ray meets the sign must show exactly the texel of the sign's text that the ray hits,
//! with the text's first column on the viewer's left: a mirrored or missing sign fails.

use glam::Vec2;
use siams_env::World;
use siams_env::nav::{
    LETTER_BOTTOM, LETTER_INK, LETTER_INSET, LETTER_LEFT, LETTER_PAPER, LETTER_RIGHT, LETTER_SIZE,
    NavWorld,
};
use siams_render::{OBS_HEIGHT, OBS_WIDTH, Rasterizer, Texture, shade};
use siams_spec::{Anchor, AreaSpec, Pose};

/// How far inside the sign's edges a hit must be to be checked (m): pixels that straddle an edge
/// may show either side.
const EDGE_MARGIN: f32 = 0.03;

/// One letter sign as the test sees it: its text, where it hangs, and the direction it faces.
struct Sign {
    text: &'static str,
    symbol: usize,
    centre: Vec2,
    normal: Vec2,
}

const SIGNS: [Sign; 2] = [
    Sign {
        text: "LE",
        symbol: 2,
        centre: LETTER_LEFT,
        normal: Vec2::X,
    },
    Sign {
        text: "RI",
        symbol: 3,
        centre: LETTER_RIGHT,
        normal: Vec2::NEG_X,
    },
];

/// How a rendered frame agrees with the sign's text, over the pixels whose ray meets the sign.
#[derive(Debug, Default)]
struct Agreement {
    /// Pixels whose ray meets the sign inside its margins.
    on_sign: usize,
    /// Of those, pixels showing the texel the ray hits.
    matching: usize,
    /// Pixels where the text has ink.
    ink_expected: usize,
    /// Of those, pixels showing ink.
    ink_shown: usize,
}

/// The sign's text as the world draws it.
fn sign_texture(sign: &Sign) -> Texture {
    Texture::text(sign.text, LETTER_INK, LETTER_PAPER, 4).unwrap()
}

/// `texture` mirrored left to right: what a sign whose text ran from the viewer's right would
/// show.
fn mirrored(texture: &Texture) -> Texture {
    let texels = (0..texture.height)
        .flat_map(|y| (0..texture.width).map(move |x| (x, y)))
        .map(|(x, y)| texture.texel(texture.width - 1 - x, y).unwrap())
        .collect();
    Texture::new(texture.width, texture.height, texels).unwrap()
}

/// Compares `frame` (rendered from `world`'s camera) with `texture` stretched over the sign and
/// read left to right by a viewer in the room, pixel by pixel, as a ray caster would draw it.
fn agreement(world: &NavWorld, sign: &Sign, texture: &Texture, frame: &[u8]) -> Agreement {
    let normal = sign.normal.extend(0.0);
    let (ink, paper) = (shade(LETTER_INK, normal), shade(LETTER_PAPER, normal));
    // The viewer faces −normal; their right is that turned clockwise.
    let right = Vec2::new(-sign.normal.y, sign.normal.x).extend(0.0);
    let camera = world.camera(None);
    let (forward, cam_right, up) = camera.basis();
    let focal = camera.focal_px(OBS_HEIGHT);
    let plane_point = (sign.centre + sign.normal * LETTER_INSET).extend(0.0);
    let mut a = Agreement::default();
    for y in 0..OBS_HEIGHT {
        for x in 0..OBS_WIDTH {
            let dx = (x as f32 + 0.5 - OBS_WIDTH as f32 / 2.0) / focal;
            let dy = (OBS_HEIGHT as f32 / 2.0 - (y as f32 + 0.5)) / focal;
            let ray = forward + cam_right * dx + up * dy;
            let towards = ray.dot(normal);
            if towards >= 0.0 {
                continue;
            }
            let t = (plane_point - camera.position).dot(normal) / towards;
            let hit = camera.position + ray * t;
            let across = (hit - plane_point).dot(right);
            let half = LETTER_SIZE.x / 2.0;
            let (bottom, top) = (LETTER_BOTTOM, LETTER_BOTTOM + LETTER_SIZE.y);
            if across.abs() > half - EDGE_MARGIN
                || hit.z < bottom + EDGE_MARGIN
                || hit.z > top - EDGE_MARGIN
            {
                continue;
            }
            let u = (across + half) / LETTER_SIZE.x;
            let v = (top - hit.z) / LETTER_SIZE.y;
            let texel = texture
                .texel(
                    ((u * texture.width as f32) as u32).min(texture.width - 1),
                    ((v * texture.height as f32) as u32).min(texture.height - 1),
                )
                .unwrap();
            let want = if texel == LETTER_INK { ink } else { paper };
            let i = 3 * (y * OBS_WIDTH + x) as usize;
            let got = [frame[i], frame[i + 1], frame[i + 2]];
            a.on_sign += 1;
            a.matching += usize::from(got == want);
            if want == ink {
                a.ink_expected += 1;
                a.ink_shown += usize::from(got == ink);
            }
        }
    }
    a
}

/// Poses inside the letter's detectable area for `spec`, facing the letter: the disc's centre
/// and points half its radius away, each at the required heading and 15° either side of it.
fn poses_inside(sign: &Sign, spec: &AreaSpec) -> Vec<(Vec2, f32)> {
    let world = NavWorld::new();
    let Anchor::Planar(anchor) = world.anchor(sign.symbol) else {
        panic!("{}'s anchor is not on the floor", sign.text);
    };
    assert_eq!((anchor.position, anchor.normal), (sign.centre, sign.normal));
    let target = spec.target(&anchor);
    let (centre, required) = (spec.centre(&anchor), spec.required_heading(&anchor));
    let offsets = [Vec2::ZERO, Vec2::X, Vec2::NEG_X, Vec2::Y, Vec2::NEG_Y];
    let mut poses = Vec::new();
    for offset in offsets {
        for turn in [-15.0f32, 0.0, 15.0] {
            let position = centre + offset * (spec.r_d / 2.0);
            let heading = required + turn.to_radians();
            let pose = Pose::Planar { position, heading };
            if target.contains(&pose) && !world.blocked(position) {
                poses.push((position, heading));
            }
        }
    }
    poses
}

#[test]
fn from_inside_each_letters_area_the_camera_shows_its_sign_reading_left_to_right() {
    let mut raster = Rasterizer::new(OBS_WIDTH, OBS_HEIGHT);
    let mut frame = vec![0u8; raster.buffer_len()];
    for sign in &SIGNS {
        let mut checked = 0;
        for d in [1.0, 2.5, 4.0] {
            for theta_deg in [-60.0, -30.0, 0.0, 30.0, 60.0] {
                let spec = AreaSpec {
                    d,
                    theta_deg,
                    r_d: 1.0,
                };
                for (position, heading) in poses_inside(sign, &spec) {
                    let mut world = NavWorld::new();
                    assert!(world.place(position, heading));
                    raster
                        .render(world.scene(), &world.camera(None), &mut frame)
                        .unwrap();
                    let text = sign_texture(sign);
                    let a = agreement(&world, sign, &text, &frame);
                    let mirror = agreement(&world, sign, &mirrored(&text), &frame);
                    let at = format!(
                        "{} from ({:.2}, {:.2}) heading {:.0}° (d {d}, θ {theta_deg}°): {a:?}, \
                         mirrored {mirror:?}",
                        sign.text,
                        position.x,
                        position.y,
                        heading.to_degrees()
                    );
                    // The sign is in view: at 4 m it is about 21 × 10 pixels.
                    assert!(a.on_sign >= 60 && a.ink_expected >= 10, "{at}");
                    // Every pixel on it shows the texel its ray meets...
                    assert_eq!(a.matching, a.on_sign, "{at}");
                    assert_eq!(a.ink_shown, a.ink_expected, "{at}");
                    // ... which the text mirrored (read from the viewer's right) would not.
                    assert!(mirror.matching < mirror.on_sign, "{at}");
                    checked += 1;
                }
            }
        }
        assert!(checked >= 100, "{}: only {checked} poses", sign.text);
    }
}
