//! Learning curves: one line per series with a translucent band between its low and high.

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::{FONT, Figure, draw_err, format_si, grid_mesh, padded, palette, sealed, xy_chart};
use crate::error::ReportError;

/// Learning curves of several methods (e.g. success rate against environment steps).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Curves {
    /// Figure title.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The curves, coloured by [`super::palette`] in this order.
    pub series: Vec<Series>,
}

/// One curve: its legend label and points in increasing x.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Series {
    /// Legend label (an empty label gets no legend entry).
    pub label: String,
    /// Points with non-decreasing `x`.
    pub points: Vec<CurvePoint>,
}

/// One point of a curve: the mean and the band around it (e.g. min–max or ± std over seeds).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Position on the x axis.
    pub x: f64,
    /// The line's value.
    pub mean: f64,
    /// Lower edge of the band (≤ `mean`).
    pub low: f64,
    /// Upper edge of the band (≥ `mean`).
    pub high: f64,
}

impl Curves {
    fn values(&self) -> impl Iterator<Item = &CurvePoint> {
        self.series.iter().flat_map(|s| &s.points)
    }
}

impl Figure for Curves {
    fn validate(&self) -> Result<(), ReportError> {
        if self.series.is_empty() {
            return Err(ReportError::empty(format!("curves {:?}", self.title)));
        }
        for (si, s) in self.series.iter().enumerate() {
            let name = format!("series {si} ({:?})", s.label);
            if s.points.is_empty() {
                return Err(ReportError::empty(name));
            }
            for (i, p) in s.points.iter().enumerate() {
                for (field, v) in [
                    ("x", p.x),
                    ("mean", p.mean),
                    ("low", p.low),
                    ("high", p.high),
                ] {
                    if !v.is_finite() {
                        return Err(ReportError::NonFinite {
                            what: format!("{name}, field {field}"),
                            index: i,
                            value: v,
                        });
                    }
                }
                if !(p.low <= p.mean && p.mean <= p.high) {
                    return Err(ReportError::invalid(format!(
                        "{name}, point {i}: need low ≤ mean ≤ high, got {} / {} / {}",
                        p.low, p.mean, p.high
                    )));
                }
            }
            if let Some(i) = s.points.windows(2).position(|w| w[0].x > w[1].x) {
                return Err(ReportError::invalid(format!(
                    "{name}: x must not decrease, but point {} has x = {} after {}",
                    i + 1,
                    s.points[i + 1].x,
                    s.points[i].x
                )));
            }
        }
        Ok(())
    }

    fn default_size(&self) -> (u32, u32) {
        (800, 500)
    }
}

impl sealed::Draw for Curves {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), ReportError> {
        let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in self.values() {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.low);
            y1 = y1.max(p.high);
        }
        let (x0, x1) = if x1 > x0 {
            (x0, x1)
        } else {
            padded(x0, x1, 0.0)
        };
        let (y0, y1) = if y0 >= 0.0 && y1 <= 1.0 {
            (0.0, 1.0)
        } else {
            padded(y0, y1, 0.05)
        };

        let (w, _) = root.dim_in_pixel();
        let mut chart = xy_chart(root, Some(&self.title), (x0..x1, y0..y1), (42, 58))?;
        grid_mesh(&mut chart)
            .x_labels((w / 100).max(2) as usize)
            .x_label_formatter(&|x| format_si(*x))
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .axis_desc_style((FONT, 13))
            .draw()
            .map_err(draw_err)?;

        // Bands first, so no band covers another series' line.
        for (i, s) in self.series.iter().enumerate() {
            let colour = palette(i).to_plotters();
            let band: Vec<(f64, f64)> = s
                .points
                .iter()
                .map(|p| (p.x, p.high))
                .chain(s.points.iter().rev().map(|p| (p.x, p.low)))
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(
                    band,
                    colour.mix(0.2).filled(),
                )))
                .map_err(draw_err)?;
        }
        for (i, s) in self.series.iter().enumerate() {
            let colour = palette(i).to_plotters();
            let line = chart
                .draw_series(LineSeries::new(
                    s.points.iter().map(|p| (p.x, p.mean)),
                    colour.stroke_width(2),
                ))
                .map_err(draw_err)?;
            if !s.label.is_empty() {
                line.label(&s.label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            }
            if s.points.len() == 1 {
                chart
                    .draw_series(
                        s.points
                            .iter()
                            .map(|p| Circle::new((p.x, p.mean), 3, colour.filled())),
                    )
                    .map_err(draw_err)?;
            }
        }
        if self.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.4))
                .label_font((FONT, 12))
                .draw()
                .map_err(draw_err)?;
        }
        Ok(())
    }
}
