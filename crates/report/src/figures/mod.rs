//! The paper's figures as PNG and SVG files: the curriculum heatmap ([`Heatmap`], Fig. 5),
//! learning curves ([`Curves`]), the embedding scatter ([`Scatter3`], Fig. 6) and the value
//! map ([`ValueField`]).
//!
//! Every figure implements [`Figure`]: [`Figure::validate`] checks the data, and
//! [`Figure::write_png`], [`Figure::write_svg`] and [`Figure::write`] (both, from one path stem)
//! draw it. Input is validated before anything is drawn, and each file is written under a
//! temporary name and renamed, so bad input writes no file. The same input gives the same bytes.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::colour::{Rgb, palette};
use crate::error::ReportError;

mod curves;
mod heatmap;
mod scatter;
mod value_field;

pub use curves::{CurvePoint, Curves, Series};
pub use heatmap::{Heatmap, HeatmapLevel, MAX_LABELLED_ROWS};
pub use scatter::{PITCH, PointColour, Scatter3, ScatterPlane, ScatterPoint, YAW, categorical};
pub use value_field::{FieldDisc, FieldLandmark, ValueField};

/// The smallest and largest width or height, in pixels, a figure may be drawn at.
pub const SIZE_RANGE: std::ops::RangeInclusive<u32> = 120..=10_000;

/// The font family every figure uses (DejaVu Sans, embedded).
const FONT: &str = "sans-serif";

impl Rgb {
    fn to_plotters(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// Formats a number compactly with an SI suffix, for step axes: `1200000 → "1.2M"`,
/// `500000 → "500k"`, `0.25 → "0.25"` (at most two decimals).
pub fn format_si(v: f64) -> String {
    let a = v.abs();
    let (scaled, suffix) = if a >= 1e9 {
        (v / 1e9, "G")
    } else if a >= 1e6 {
        (v / 1e6, "M")
    } else if a >= 1e3 {
        (v / 1e3, "k")
    } else {
        (v, "")
    };
    let mut s = format!("{scaled:.2}");
    if s.contains('.') {
        let trimmed = s.trim_end_matches('0').trim_end_matches('.').len();
        s.truncate(trimmed);
    }
    if s == "-0" {
        s = "0".into();
    }
    s + suffix
}

/// A figure that can be written as PNG and SVG.
pub trait Figure: sealed::Draw {
    /// Checks the data; every write calls this first and writes nothing when it fails.
    fn validate(&self) -> Result<(), ReportError>;

    /// A size (width, height) in pixels that suits the data.
    fn default_size(&self) -> (u32, u32);

    /// Draws the figure into a PNG file of `size` pixels at `path` (creating its folder).
    fn write_png(&self, path: impl AsRef<Path>, size: (u32, u32)) -> Result<(), ReportError> {
        self.validate()?;
        check_size(size)?;
        ensure_font()?;
        let path = path.as_ref();
        // plotters picks the encoder from the extension, so the temporary name ends in ".png".
        let tmp = temp_sibling(path, "png")?;
        let drawn = (|| {
            let root = BitMapBackend::new(&tmp, size).into_drawing_area();
            root.fill(&WHITE).map_err(draw_err)?;
            self.draw(&root)?;
            root.present().map_err(draw_err)
        })();
        finish(drawn, &tmp, path)
    }

    /// Draws the figure into an SVG file of `size` pixels at `path` (creating its folder).
    fn write_svg(&self, path: impl AsRef<Path>, size: (u32, u32)) -> Result<(), ReportError> {
        self.validate()?;
        check_size(size)?;
        ensure_font()?;
        let path = path.as_ref();
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            root.fill(&WHITE).map_err(draw_err)?;
            self.draw(&root)?;
            root.present().map_err(draw_err)?;
        }
        let tmp = temp_sibling(path, "svg")?;
        let written = std::fs::write(&tmp, svg).map_err(|source| ReportError::Io {
            path: tmp.clone(),
            source,
        });
        finish(written, &tmp, path)
    }

    /// Writes `stem.png` and `stem.svg` at `size` (or [`Figure::default_size`]) and returns
    /// their paths.
    fn write(
        &self,
        stem: impl AsRef<Path>,
        size: Option<(u32, u32)>,
    ) -> Result<[PathBuf; 2], ReportError> {
        let stem = stem.as_ref();
        let size = size.unwrap_or_else(|| self.default_size());
        let with_ext = |ext: &str| {
            let mut name = stem.as_os_str().to_owned();
            name.push(".");
            name.push(ext);
            PathBuf::from(name)
        };
        let (png, svg) = (with_ext("png"), with_ext("svg"));
        self.write_png(&png, size)?;
        self.write_svg(&svg, size)?;
        Ok([png, svg])
    }
}

pub(crate) mod sealed {
    use super::*;

    /// How a figure draws itself; private so `Figure` cannot be implemented elsewhere.
    pub trait Draw {
        /// Draws onto `root` (already filled white); the data has been validated.
        fn draw<DB: DrawingBackend>(
            &self,
            root: &DrawingArea<DB, Shift>,
        ) -> Result<(), ReportError>;
    }
}

fn check_size((w, h): (u32, u32)) -> Result<(), ReportError> {
    if SIZE_RANGE.contains(&w) && SIZE_RANGE.contains(&h) {
        Ok(())
    } else {
        Err(ReportError::invalid(format!(
            "figure size {w}×{h} outside {}..={} pixels",
            SIZE_RANGE.start(),
            SIZE_RANGE.end()
        )))
    }
}

/// Registers DejaVu Sans with plotters, once (text cannot be drawn before).
fn ensure_font() -> Result<(), ReportError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if ok { Ok(()) } else { Err(ReportError::Font) }
}

/// A temporary file next to `path` (same folder, so the rename is atomic), creating the folder.
fn temp_sibling(path: &Path, ext: &str) -> Result<PathBuf, ReportError> {
    let name = path
        .file_name()
        .ok_or_else(|| ReportError::invalid(format!("{} has no file name", path.display())))?;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(dir) = dir {
        std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    tmp_name.push(format!(".{}-{n}.tmp.{ext}", std::process::id()));
    Ok(match dir {
        Some(dir) => dir.join(tmp_name),
        None => PathBuf::from(tmp_name),
    })
}

/// Renames `tmp` to `path` when `result` is Ok, and removes `tmp` otherwise.
fn finish(result: Result<(), ReportError>, tmp: &Path, path: &Path) -> Result<(), ReportError> {
    match result {
        Ok(()) => std::fs::rename(tmp, path).map_err(|source| {
            let _ = std::fs::remove_file(tmp);
            ReportError::Io {
                path: path.to_path_buf(),
                source,
            }
        }),
        Err(e) => {
            let _ = std::fs::remove_file(tmp);
            Err(e)
        }
    }
}

/// A vertical colour bar on `area`: `caption` above, the axis `lo..hi` on its left with five
/// labels, and 64 bands coloured by `colour(t)` for `t` from 0 (bottom) to 1 (top).
fn draw_colour_bar_on<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    (lo, hi): (f64, f64),
    colour: impl Fn(f64) -> Result<RGBColor, ReportError>,
) -> Result<(), ReportError> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(10)
        .margin_bottom(10)
        .margin_right(30)
        .y_label_area_size(44)
        .caption(caption, (FONT, 12))
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(5)
        .y_label_formatter(&|v| format!("{v:.2}"))
        .label_style((FONT, 11))
        .draw()
        .map_err(draw_err)?;
    const BANDS: u32 = 64;
    let mut bands = Vec::with_capacity(BANDS as usize);
    for i in 0..BANDS {
        let (a, b) = (
            f64::from(i) / f64::from(BANDS),
            f64::from(i + 1) / f64::from(BANDS),
        );
        bands.push(Rectangle::new(
            [(0.0, lo + a * (hi - lo)), (1.0, lo + b * (hi - lo))],
            colour((a + b) / 2.0)?.filled(),
        ));
    }
    chart.draw_series(bands).map_err(draw_err)?;
    Ok(())
}

/// A chart of `x × y` on `area`, with the figures' margin, its label areas (`x_labels`,
/// `y_labels` pixels) and `caption` over it when there is one.
fn xy_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: Option<&str>,
    (x, y): (std::ops::Range<f64>, std::ops::Range<f64>),
    (x_labels, y_labels): (u32, u32),
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, ReportError> {
    let mut builder = ChartBuilder::on(area);
    if let Some(caption) = caption {
        builder.caption(caption, (FONT, 20));
    }
    builder
        .margin(12)
        .x_label_area_size(x_labels)
        .y_label_area_size(y_labels)
        .build_cartesian_2d(x, y)
        .map_err(draw_err)
}

/// `chart`'s mesh with the figures' grid lines and tick labels; the caller adds its axis
/// descriptions and draws it.
fn grid_mesh<'a, 'b, DB: DrawingBackend>(
    chart: &'b mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
) -> MeshStyle<'a, 'b, RangedCoordf64, RangedCoordf64, DB> {
    let mut mesh = chart.configure_mesh();
    mesh.light_line_style(BLACK.mix(0.06))
        .bold_line_style(BLACK.mix(0.15))
        .label_style((FONT, 12));
    mesh
}

fn draw_err<E: std::fmt::Display>(e: E) -> ReportError {
    ReportError::Draw(e.to_string())
}

/// Pads a range that may be empty, so plotters gets a non-degenerate axis.
fn padded(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    let span = hi - lo;
    if span > 0.0 {
        (lo - span * frac, hi + span * frac)
    } else {
        let d = if lo.abs() > 0.0 { lo.abs() * 0.05 } else { 0.5 };
        (lo - d, hi + d)
    }
}

/// Shortens `s` to at most `max` characters, ending in "…" when cut.
fn truncate(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(max.saturating_sub(1)).collect();
        t.push('…');
        t
    }
}

#[cfg(test)]
pub(crate) mod test_util {
    use std::path::{Path, PathBuf};
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh folder under the system's temp dir, removed on drop.
    pub struct TempDir(pub PathBuf);

    impl TempDir {
        pub fn new(name: &str) -> Self {
            static N: AtomicUsize = AtomicUsize::new(0);
            let n = N.fetch_add(1, Ordering::Relaxed);
            let dir = std::env::temp_dir().join(format!(
                "siams-report-test-{name}-{}-{n}",
                std::process::id()
            ));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            Self(dir)
        }

        pub fn files(&self) -> Vec<String> {
            let mut names: Vec<String> = std::fs::read_dir(&self.0)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            names
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// Checks the PNG signature and the IHDR's width and height.
    pub fn assert_png(path: &Path, size: (u32, u32)) {
        let bytes = std::fs::read(path).unwrap();
        assert!(
            bytes.len() > 100,
            "{} is {} bytes",
            path.display(),
            bytes.len()
        );
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&bytes[12..16], b"IHDR");
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((w, h), size);
    }

    /// Checks the SVG is an SVG and shows `title`.
    pub fn assert_svg(path: &Path, title: &str) {
        let text = std::fs::read_to_string(path).unwrap();
        assert!(text.contains("<svg"), "{} is not an SVG", path.display());
        assert!(
            text.contains(title),
            "{} lacks the title {title:?}",
            path.display()
        );
    }
}

#[cfg(test)]
mod figure_tests;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_steps() {
        assert_eq!(format_si(1_200_000.0), "1.2M");
        assert_eq!(format_si(500_000.0), "500k");
        assert_eq!(format_si(1_500.0), "1.5k");
        assert_eq!(format_si(2.5e9), "2.5G");
        assert_eq!(format_si(0.0), "0");
        assert_eq!(format_si(0.25), "0.25");
        assert_eq!(format_si(-0.001), "0");
        assert_eq!(format_si(12.0), "12");
    }

    #[test]
    fn truncates_labels() {
        assert_eq!(truncate("abc", 5), "abc");
        assert_eq!(truncate("abcdef", 4), "abc…");
    }

    #[test]
    fn rejects_bad_sizes() {
        assert!(check_size((100, 500)).is_err());
        assert!(check_size((500, 20_000)).is_err());
        assert!(check_size((640, 480)).is_ok());
    }
}
