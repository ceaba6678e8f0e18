//! `siams-report` owns the numbers and pictures of the paper's experiments, and nothing else:
//! it knows no part of siams. Plain data goes in; statistics, projections and PNG/SVG files
//! come out.
//!
//! - [`stats`]: [`Summary`] (n, mean, sample std) over seeds, two tests of a difference in
//!   success ([`welch_t_test`] over per-seed values, [`pooled_episode_test`] over pooled 0/1
//!   episode outcomes given as [`SuccessCounts`]; the paper does not say which test its stars
//!   come from) and [`stars`] at the paper's thresholds.
//! - [`pca`]: [`Pca`], principal components of embeddings by SVD, with a deterministic sign.
//! - [`colour`]: the categorical [`palette`] and the scatters' continuous codes
//!   ([`hue_brightness`], [`hue_ramp`]).
//! - [`figures`] (feature `figures`, on by default): the curriculum [`Heatmap`] (Fig. 5), learning [`Curves`] and the embedding
//!   scatter [`Scatter3`] (Fig. 6), each written as PNG and SVG through [`Figure`].
//!
//! Bad input (empty series, NaN, mismatched lengths) is an error naming the problem, never a
//! panic, and writes no file. The same input gives the same bytes.
//!
//! ```
//! use siams_report::{Curves, CurvePoint, Figure, Pca, Series, Summary, stars, welch_t_test};
//!
//! // Success rates over three seeds for two methods.
//! let siams = [0.92, 0.88, 0.95];
//! let naive = [0.71, 0.80, 0.64];
//! let s = Summary::of(&siams)?;
//! let test = welch_t_test(&siams, &naive)?;
//! println!("{:.2} ± {:.2} {}", s.mean, s.std, stars(test.p_two_sided));
//! assert_eq!(stars(test.p_two_sided), "*");
//!
//! // Points on the line y = 2x have one principal direction, (1, 2)/√5.
//! let rows: Vec<Vec<f32>> = (0..4).map(|i| vec![i as f32, 2.0 * i as f32]).collect();
//! let pca = Pca::fit(&rows, 1)?;
//! assert!((pca.components()[0][1] - 2.0 / 5f32.sqrt()).abs() < 1e-5);
//!
//! // A learning curve, written as curve.png and curve.svg.
//! let points = (0..5)
//!     .map(|i| {
//!         let m = i as f64 / 5.0;
//!         CurvePoint { x: i as f64 * 1e5, mean: m, low: m * 0.9, high: m * 1.1 }
//!     })
//!     .collect();
//! let curves = Curves {
//!     title: "nav scenario 1".into(),
//!     x_label: "environment steps".into(),
//!     y_label: "success".into(),
//!     series: vec![Series { label: "SIAMS".into(), points }],
//! };
//! let dir = std::env::temp_dir().join(format!("siams-report-doc-{}", std::process::id()));
//! let [png, svg] = curves.write(dir.join("curve"), Some((400, 300)))?;
//! assert!(png.exists() && svg.exists());
//! std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod colour;
mod error;
#[cfg(feature = "figures")]
pub mod figures;
pub mod pca;
pub mod stats;

pub use colour::{
    PALETTE, Rgb, UNTESTED, hue_brightness, hue_ramp, palette, success_colour, value_colour,
    value_ramp,
};
pub use error::ReportError;
#[cfg(feature = "figures")]
pub use figures::{
    CurvePoint, Curves, FieldDisc, FieldLandmark, Figure, Heatmap, HeatmapLevel, PointColour,
    Scatter3, ScatterPlane, ScatterPoint, Series, ValueField, categorical,
};
pub use pca::Pca;
pub use stats::{SuccessCounts, Summary, WelchTest, pooled_episode_test, stars, welch_t_test};
