//! Golden checksums: the reference scene must render to exactly these bytes, natively and in
//! wasm32. If a deliberate change of the renderer moves them, re-pin from the failure message.

mod common;

use common::{poses, reference_scene, room_view};
use siams_render::{OBS_HEIGHT, OBS_WIDTH, Rasterizer, checksum};

/// FNV-1a 64 of the 80×60 observation of each pose in `common::poses()`.
const POSE_CHECKSUMS: [u64; 4] = [
    0xcff4bcf8e33b727b,
    0x71a7b17066272297,
    0x91fe7158ec103376,
    0x7a026636c3fa7bfc,
];
/// FNV-1a 64 of the 200×200 top view of the room.
const TOP_CHECKSUM: u64 = 0xc86a3fd048761d65;

fn distinct_colours(img: &[u8]) -> usize {
    let mut c: Vec<&[u8]> = img.chunks(3).collect();
    c.sort_unstable();
    c.dedup();
    c.len()
}

#[test]
fn observations_of_the_reference_scene_are_pinned() {
    let scene = reference_scene();
    let mut r = Rasterizer::new(OBS_WIDTH, OBS_HEIGHT);
    let mut img = vec![0u8; r.buffer_len()];
    let mut got = [0u64; 4];
    for (i, (name, cam)) in poses().iter().enumerate() {
        r.render(&scene, cam, &mut img).unwrap();
        let n = distinct_colours(&img);
        assert!(n >= 3, "pose {i} ({name}) shows only {n} colour(s)");
        got[i] = checksum(&img);
    }
    assert_eq!(
        got,
        POSE_CHECKSUMS,
        "pose checksums changed; to re-pin: const POSE_CHECKSUMS: [u64; 4] = [{}];",
        got.map(|c| format!("0x{c:016x}")).join(", ")
    );
}

#[test]
fn top_view_of_the_reference_scene_is_pinned() {
    let scene = reference_scene();
    let mut r = Rasterizer::new(200, 200);
    let mut img = vec![0u8; r.buffer_len()];
    r.render_top(&scene, &room_view(), &mut img).unwrap();
    assert!(distinct_colours(&img) >= 3);
    let got = checksum(&img);
    assert_eq!(
        got, TOP_CHECKSUM,
        "top view checksum changed; to re-pin: const TOP_CHECKSUM: u64 = 0x{got:016x};"
    );
}
