//! Each figure writes a PNG of the requested size and an SVG with its title; bad input writes
//! nothing.

use super::test_util::{TempDir, assert_png, assert_svg};
use super::*;
use crate::colour::hue_brightness;

fn heatmap() -> Heatmap {
    let level = |level: usize, tasks: usize, columns: Vec<u64>| HeatmapLevel {
        level,
        tasks: (0..tasks).map(|t| format!("F task{level}_{t}")).collect(),
        cells: (0..tasks)
            .map(|t| {
                (0..columns.len())
                    .map(|c| (c > 0).then(|| ((t + c) % 5) as f64 / 4.0))
                    .collect()
            })
            .collect(),
        columns,
    };
    Heatmap {
        title: "Curriculum heatmap".into(),
        levels: vec![
            level(1, 3, vec![100_000, 200_000, 300_000]),
            level(2, 5, vec![300_000, 400_000, 500_000, 700_000]),
        ],
    }
}

fn curves() -> Curves {
    let series = |label: &str, slope: f64| Series {
        label: label.into(),
        points: (0..6)
            .map(|i| {
                let m = (slope * i as f64 / 5.0).min(1.0);
                CurvePoint {
                    x: i as f64 * 2e5,
                    mean: m,
                    low: (m - 0.1).max(0.0),
                    high: (m + 0.1).min(1.0),
                }
            })
            .collect(),
    };
    Curves {
        title: "Learning curves".into(),
        x_label: "environment steps".into(),
        y_label: "success".into(),
        series: vec![series("SIAMS", 1.0), series("Naive", 0.5)],
    }
}

fn scatter() -> Scatter3 {
    let xyz: Vec<[f32; 3]> = (0..60)
        .map(|i| {
            let t = i as f32 * 0.3;
            [t.cos() * 2.0, t.sin(), (i % 3) as f32 * 0.5]
        })
        .collect();
    let labels: Vec<String> = (0..60).map(|i| format!("class {}", i % 3)).collect();
    Scatter3::categorical("Embedding scatter", &xyz, &labels).unwrap()
}

fn check_writes<F: Figure>(fig: &F, name: &str, title: &str) {
    let dir = TempDir::new(name);
    let size = (320, 240);
    let [png, svg] = fig.write(dir.0.join(name), Some(size)).unwrap();
    assert_png(&png, size);
    assert_svg(&svg, title);
    assert_eq!(
        dir.files(),
        vec![format!("{name}.png"), format!("{name}.svg")]
    );
    // Determinism: a second write gives the same bytes.
    let png_bytes = std::fs::read(&png).unwrap();
    let svg_bytes = std::fs::read(&svg).unwrap();
    fig.write(dir.0.join(name), Some(size)).unwrap();
    assert_eq!(std::fs::read(&png).unwrap(), png_bytes);
    assert_eq!(std::fs::read(&svg).unwrap(), svg_bytes);
}

fn check_rejects<F: Figure>(fig: &F, name: &str) -> ReportError {
    let dir = TempDir::new(name);
    let err = fig.write(dir.0.join("fig"), Some((320, 240))).unwrap_err();
    assert!(fig.validate().is_err());
    assert!(dir.files().is_empty(), "{name}: wrote {:?}", dir.files());
    err
}

#[test]
fn heatmap_writes_png_and_svg() {
    let h = heatmap();
    check_writes(&h, "heatmap", "Curriculum heatmap");
    let dir = TempDir::new("heatmap-labels");
    let path = dir.0.join("h.svg");
    h.write_svg(&path, h.default_size()).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("F task2_4") && text.contains("level 2"));
    assert!(text.contains("00k\n"), "step labels are formatted");
}

#[test]
fn heatmap_with_many_tasks_omits_labels_and_stays_bounded() {
    let tasks = 720;
    let columns: Vec<u64> = (1..=20).map(|c| c * 250_000).collect();
    let h = Heatmap {
        title: "Scenario 2".into(),
        levels: vec![HeatmapLevel {
            level: 3,
            tasks: (0..tasks).map(|t| format!("row{t}")).collect(),
            cells: (0..tasks)
                .map(|t| {
                    (0..20)
                        .map(|c| Some(((t * 7 + c) % 3) as f64 / 2.0))
                        .collect()
                })
                .collect(),
            columns,
        }],
    };
    let (w, height) = h.default_size();
    assert!(height <= 2400 && w <= 1000, "{w}×{height}");
    let dir = TempDir::new("heatmap-big");
    let [png, svg] = h.write(dir.0.join("big"), Some((480, 360))).unwrap();
    assert_png(&png, (480, 360));
    assert_svg(&svg, "Scenario 2");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(!text.contains("row7"), "labels omitted for 720 rows");
    assert!(text.contains("720 tasks"));
    assert!(text.contains("M\n"), "step labels are formatted");
}

#[test]
fn heatmap_rejects_bad_input() {
    let mut h = heatmap();
    h.levels[0].cells[1].pop();
    let err = check_rejects(&h, "hm-ragged");
    assert!(matches!(err, ReportError::LengthMismatch { .. }), "{err}");
    assert!(err.to_string().contains("row 1"), "{err}");

    let mut h = heatmap();
    h.levels[1].cells.pop();
    check_rejects(&h, "hm-rows");

    let mut h = heatmap();
    h.levels[0].cells[0][1] = Some(f64::NAN);
    assert!(matches!(
        check_rejects(&h, "hm-nan"),
        ReportError::NonFinite { .. }
    ));

    let mut h = heatmap();
    h.levels[0].cells[0][1] = Some(1.5);
    check_rejects(&h, "hm-range");

    let mut h = heatmap();
    h.levels[0].columns[2] = 100_000;
    check_rejects(&h, "hm-order");

    let mut h = heatmap();
    h.levels.clear();
    assert!(matches!(
        check_rejects(&h, "hm-empty"),
        ReportError::Empty { .. }
    ));

    let mut h = heatmap();
    h.levels[0].tasks.clear();
    h.levels[0].cells.clear();
    check_rejects(&h, "hm-no-tasks");
}

#[test]
fn curves_write_png_and_svg() {
    let c = curves();
    check_writes(&c, "curves", "Learning curves");
    let dir = TempDir::new("curves-legend");
    let path = dir.0.join("c.svg");
    c.write_svg(&path, (640, 400)).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("SIAMS") && text.contains("Naive") && text.contains("1M"));

    // Values outside [0, 1] and a single-point series still draw.
    let mut wide = curves();
    wide.series[0].points[2].high = 3.0;
    wide.series[1].points.truncate(1);
    check_writes(&wide, "curves-wide", "Learning curves");
}

#[test]
fn curves_reject_bad_input() {
    let mut c = curves();
    c.series.clear();
    check_rejects(&c, "cv-none");

    let mut c = curves();
    c.series[1].points.clear();
    let err = check_rejects(&c, "cv-empty");
    assert!(err.to_string().contains("Naive"), "{err}");

    let mut c = curves();
    c.series[0].points[3].mean = f64::INFINITY;
    assert!(matches!(
        check_rejects(&c, "cv-inf"),
        ReportError::NonFinite { index: 3, .. }
    ));

    let mut c = curves();
    c.series[0].points[3].low = 0.9;
    c.series[0].points[3].mean = 0.5;
    check_rejects(&c, "cv-band");

    let mut c = curves();
    c.series[0].points.swap(1, 4);
    check_rejects(&c, "cv-order");
}

#[test]
fn scatter_writes_3d_and_plane() {
    let s = scatter();
    assert_eq!(s.legend.len(), 3);
    assert_eq!(s.legend[2], ("class 2".to_string(), palette(2)));
    check_writes(&s, "scatter", "Embedding scatter");
    check_writes(&s.plane(), "plane", "Embedding scatter");
    let dir = TempDir::new("scatter-legend");
    let path = dir.0.join("s.svg");
    s.write_svg(&path, (500, 400)).unwrap();
    assert!(std::fs::read_to_string(&path).unwrap().contains("class 1"));

    // Continuous colouring without a legend; all points in one place.
    let flat = Scatter3 {
        title: "Hue".into(),
        points: (0..10)
            .map(|i| ScatterPoint {
                xyz: [1.0, 1.0, 1.0],
                colour: PointColour::Rgb(hue_brightness(i as f64 / 10.0, 0.5).unwrap()),
            })
            .collect(),
        legend: vec![],
    };
    check_writes(&flat, "scatter-flat", "Hue");
}

#[test]
fn scatter_rejects_bad_input() {
    let mut s = scatter();
    s.points[5].xyz[1] = f32::NAN;
    let err = check_rejects(&s, "sc-nan");
    assert!(
        matches!(err, ReportError::NonFinite { index: 5, .. }),
        "{err}"
    );
    check_rejects(&s.plane(), "sc-plane-nan");

    let mut s = scatter();
    s.points.clear();
    check_rejects(&s, "sc-empty");

    let err = Scatter3::categorical("x", &[[0.0; 3]; 3], &["a", "b"]).unwrap_err();
    assert!(matches!(
        err,
        ReportError::LengthMismatch {
            expected: 3,
            found: 2,
            ..
        }
    ));
}

#[test]
fn bad_size_writes_nothing() {
    let dir = TempDir::new("size");
    assert!(curves().write(dir.0.join("c"), Some((10, 10))).is_err());
    assert!(dir.files().is_empty());
}

#[test]
fn categorical_colours() {
    let (colours, legend) = categorical(&["b", "a", "b", "c"]);
    assert_eq!(
        colours,
        vec![
            PointColour::Palette(0),
            PointColour::Palette(1),
            PointColour::Palette(0),
            PointColour::Palette(2)
        ]
    );
    let names: Vec<&str> = legend.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["b", "a", "c"]);
    assert_eq!(PointColour::Palette(12).rgb(), palette(2));
}

#[test]
fn smallest_size_draws_without_panicking() {
    let dir = TempDir::new("tiny");
    let mut many = heatmap();
    for level in 3..12 {
        let mut l = many.levels[1].clone();
        l.level = level;
        many.levels.push(l);
    }
    let tiny = (*SIZE_RANGE.start(), *SIZE_RANGE.start());
    for (i, result) in [
        many.write(dir.0.join("h"), Some(tiny)).map(|_| ()),
        curves().write(dir.0.join("c"), Some(tiny)).map(|_| ()),
        scatter().write(dir.0.join("s"), Some(tiny)).map(|_| ()),
        scatter()
            .plane()
            .write(dir.0.join("p"), Some(tiny))
            .map(|_| ()),
    ]
    .into_iter()
    .enumerate()
    {
        // Drawing may fail at this size, but as an error, not a panic, and leaves no temp file.
        if let Err(e) = result {
            eprintln!("figure {i} at {tiny:?}: {e}");
        }
    }
    assert!(
        dir.files().iter().all(|f| !f.starts_with('.')),
        "{:?}",
        dir.files()
    );
}
