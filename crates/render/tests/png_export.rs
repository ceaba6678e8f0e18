//! PNG export round-trips (feature `png`).
#![cfg(feature = "png")]

mod common;

use siams_render::{OBS_HEIGHT, OBS_WIDTH, Rasterizer, RenderError, encode_png, write_png};

#[test]
fn a_rendered_pose_round_trips_through_a_png_file() {
    let scene = common::reference_scene();
    let mut r = Rasterizer::new(OBS_WIDTH, OBS_HEIGHT);
    let mut img = vec![0u8; r.buffer_len()];
    r.render(&scene, &common::poses()[0].1, &mut img).unwrap();

    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("siams-render-png");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("pose0.png");
    write_png(&path, OBS_WIDTH, OBS_HEIGHT, &img).unwrap();

    let file = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
    let mut reader = png::Decoder::new(file).read_info().unwrap();
    let mut decoded = vec![0u8; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut decoded).unwrap();
    assert_eq!((info.width, info.height), (OBS_WIDTH, OBS_HEIGHT));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    assert_eq!(&decoded[..info.buffer_size()], &img[..]);
    assert_eq!(
        std::fs::read(&path).unwrap(),
        encode_png(OBS_WIDTH, OBS_HEIGHT, &img).unwrap()
    );
}

#[test]
fn png_export_rejects_wrong_sizes_and_unwritable_paths() {
    assert!(matches!(
        encode_png(4, 4, &[0; 47]),
        Err(RenderError::BufferSize { expected: 48, .. })
    ));
    let missing = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("no-such-dir-siams")
        .join("x.png");
    let e = write_png(&missing, 1, 1, &[0; 3]).unwrap_err();
    assert!(matches!(e, RenderError::Io { .. }), "{e}");
    assert!(e.to_string().contains("x.png"), "{e}");
}
