//! The embedding scatter (the paper's Fig. 6): points in 3-D (e.g. the first three principal
//! components), coloured by category or by a continuous hue/brightness code.

use std::collections::BTreeMap;

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::{FONT, Figure, Rgb, draw_err, grid_mesh, padded, palette, sealed, truncate, xy_chart};
use crate::error::ReportError;

/// Pitch of the fixed 3-D view, in radians (how far the view looks down on the x–z plane).
pub const PITCH: f64 = 0.45;
/// Yaw of the fixed 3-D view, in radians (rotation about the vertical y axis).
pub const YAW: f64 = 0.75;

/// A point's colour: a palette entry (see [`super::palette`]) or an explicit colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PointColour {
    /// The `i`-th palette colour (cycling after ten), as [`categorical`] assigns.
    Palette(usize),
    /// This colour, e.g. from [`crate::colour::hue_brightness`].
    Rgb(Rgb),
}

impl PointColour {
    /// The colour drawn.
    pub fn rgb(self) -> Rgb {
        match self {
            Self::Palette(i) => palette(i),
            Self::Rgb(c) => c,
        }
    }
}

/// One point of a scatter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScatterPoint {
    /// Coordinates: drawn as x (right), y (up) and z (depth).
    pub xyz: [f32; 3],
    /// Fill colour.
    pub colour: PointColour,
}

/// A 3-D scatter with an optional legend, drawn with a fixed projection ([`PITCH`], [`YAW`])
/// and the same scale on all three axes, so the shape of a PCA embedding is not distorted.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scatter3 {
    /// Figure title.
    pub title: String,
    /// The points, drawn back to front.
    pub points: Vec<ScatterPoint>,
    /// Legend entries, in order (may be empty, e.g. for a continuous colouring).
    pub legend: Vec<(String, Rgb)>,
}

/// Colours points by category: each distinct label gets the next palette index, in order of
/// first appearance. Returns the colours (one per label) and the matching legend.
pub fn categorical<S: AsRef<str>>(labels: &[S]) -> (Vec<PointColour>, Vec<(String, Rgb)>) {
    let mut index: BTreeMap<&str, usize> = BTreeMap::new();
    let mut legend = Vec::new();
    let colours = labels
        .iter()
        .map(|l| {
            let l = l.as_ref();
            let i = *index.entry(l).or_insert_with(|| {
                legend.push((l.to_string(), palette(legend.len())));
                legend.len() - 1
            });
            PointColour::Palette(i)
        })
        .collect();
    (colours, legend)
}

impl Scatter3 {
    /// A scatter of `xyz` coloured by `labels` (see [`categorical`]), with the legend.
    pub fn categorical<S: AsRef<str>>(
        title: impl Into<String>,
        xyz: &[[f32; 3]],
        labels: &[S],
    ) -> Result<Self, ReportError> {
        if xyz.len() != labels.len() {
            return Err(ReportError::LengthMismatch {
                what: "scatter labels (one per point)".into(),
                expected: xyz.len(),
                found: labels.len(),
            });
        }
        let (colours, legend) = categorical(labels);
        Ok(Self {
            title: title.into(),
            points: xyz
                .iter()
                .zip(colours)
                .map(|(&xyz, colour)| ScatterPoint { xyz, colour })
                .collect(),
            legend,
        })
    }

    /// The 2-D fallback: the same points seen along the third axis (first two coordinates,
    /// labelled PC1 and PC2).
    pub fn plane(&self) -> ScatterPlane<'_> {
        ScatterPlane(self)
    }

    fn axis_range(&self, axis: usize) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in &self.points {
            lo = lo.min(f64::from(p.xyz[axis]));
            hi = hi.max(f64::from(p.xyz[axis]));
        }
        (lo, hi)
    }

    fn radius(&self) -> i32 {
        if self.points.len() > 2000 { 2 } else { 3 }
    }

    fn validate_points(&self) -> Result<(), ReportError> {
        if self.points.is_empty() {
            return Err(ReportError::empty(format!("scatter {:?}", self.title)));
        }
        for (i, p) in self.points.iter().enumerate() {
            if let Some(&v) = p.xyz.iter().find(|v| !v.is_finite()) {
                return Err(ReportError::NonFinite {
                    what: "scatter points".into(),
                    index: i,
                    value: f64::from(v),
                });
            }
        }
        Ok(())
    }

    /// Splits off the legend strip (when there is a legend) and draws it.
    fn legend_split<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<DrawingArea<DB, Shift>, ReportError> {
        if self.legend.is_empty() {
            return Ok(area.clone());
        }
        let (w, h) = area.dim_in_pixel();
        let strip = (w / 4).clamp(80, 200);
        let (plot, side) = area.split_horizontally(w.saturating_sub(strip));
        let chars = (strip as usize - 30) / 7;
        let rows = ((h as i32 - 20) / 18).max(1) as usize;
        for (i, (label, colour)) in self.legend.iter().enumerate() {
            let y = 20 + 18 * i as i32;
            if i + 1 == rows && self.legend.len() > rows {
                side.draw(&Text::new(
                    format!("… {} more", self.legend.len() - i),
                    (8, y),
                    (FONT, 12),
                ))
                .map_err(draw_err)?;
                break;
            }
            side.draw(&Circle::new((14, y + 6), 5, colour.to_plotters().filled()))
                .map_err(draw_err)?;
            side.draw(&Text::new(truncate(label, chars), (26, y), (FONT, 12)))
                .map_err(draw_err)?;
        }
        Ok(plot)
    }
}

impl Figure for Scatter3 {
    fn validate(&self) -> Result<(), ReportError> {
        self.validate_points()
    }

    fn default_size(&self) -> (u32, u32) {
        (800, 650)
    }
}

impl sealed::Draw for Scatter3 {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), ReportError> {
        let body = root.titled(&self.title, (FONT, 20)).map_err(draw_err)?;
        let plot = self.legend_split(&body)?;

        // One half-width for all axes: equal scales.
        let ranges: Vec<(f64, f64)> = (0..3).map(|a| self.axis_range(a)).collect();
        let half = ranges
            .iter()
            .map(|(lo, hi)| (hi - lo) / 2.0)
            .fold(0.0, f64::max)
            * 1.05;
        let half = if half > 0.0 { half } else { 1.0 };
        let r = |a: usize| {
            let c = (ranges[a].0 + ranges[a].1) / 2.0;
            (c - half)..(c + half)
        };
        let mut chart = ChartBuilder::on(&plot)
            .margin(16)
            .build_cartesian_3d(r(0), r(1), r(2))
            .map_err(draw_err)?;
        chart.with_projection(|mut p| {
            p.pitch = PITCH;
            p.yaw = YAW;
            p.scale = 0.8;
            p.into_matrix()
        });
        chart
            .configure_axes()
            .light_grid_style(BLACK.mix(0.08))
            .max_light_lines(3)
            .x_labels(5)
            .y_labels(5)
            .z_labels(5)
            .label_style((FONT, 10))
            .draw()
            .map_err(draw_err)?;

        // Painter's order: farthest first (larger projected depth is farther); stable on ties.
        let coord = chart.as_coord_spec();
        let mut order: Vec<(i32, usize)> = self
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let [x, y, z] = p.xyz.map(f64::from);
                (coord.projected_depth(&x, &y, &z), i)
            })
            .collect();
        order.sort_by_key(|&(d, i)| (std::cmp::Reverse(d), i));
        let radius = self.radius();
        chart
            .draw_series(order.iter().map(|&(_, i)| {
                let p = &self.points[i];
                let [x, y, z] = p.xyz.map(f64::from);
                Circle::new((x, y, z), radius, p.colour.rgb().to_plotters().filled())
            }))
            .map_err(draw_err)?;
        Ok(())
    }
}

/// [`Scatter3`] drawn flat: first coordinate against second ([`Scatter3::plane`]).
#[derive(Clone, Copy, Debug)]
pub struct ScatterPlane<'a>(pub &'a Scatter3);

impl Figure for ScatterPlane<'_> {
    fn validate(&self) -> Result<(), ReportError> {
        self.0.validate_points()
    }

    fn default_size(&self) -> (u32, u32) {
        (800, 600)
    }
}

impl sealed::Draw for ScatterPlane<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), ReportError> {
        let s = self.0;
        let body = root.titled(&s.title, (FONT, 20)).map_err(draw_err)?;
        let plot = s.legend_split(&body)?;
        let (x0, x1) = s.axis_range(0);
        let (y0, y1) = s.axis_range(1);
        let (x0, x1) = padded(x0, x1, 0.05);
        let (y0, y1) = padded(y0, y1, 0.05);
        let mut chart = xy_chart(&plot, None, (x0..x1, y0..y1), (40, 55))?;
        grid_mesh(&mut chart)
            .x_desc("PC1")
            .y_desc("PC2")
            .draw()
            .map_err(draw_err)?;
        let radius = s.radius();
        chart
            .draw_series(s.points.iter().map(|p| {
                let (x, y) = (f64::from(p.xyz[0]), f64::from(p.xyz[1]));
                Circle::new((x, y), radius, p.colour.rgb().to_plotters().filled())
            }))
            .map_err(draw_err)?;
        Ok(())
    }
}
