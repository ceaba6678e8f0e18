//! A value map: a scalar per cell of a grid over a floor, coloured by [`value_ramp`] from the
//! lowest value to the highest, with an optional arrow per cell (what the agent does there),
//! the landmarks as rectangles
//! and the detectable areas as outlined discs (`siams value-map`, beside Fig. 5).

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::{FONT, Figure, draw_colour_bar_on, draw_err, sealed};
use crate::colour::{value_colour, value_ramp};
use crate::error::{ReportError, check_finite};

/// The colour of a cell without a value (where the agent cannot be).
const EMPTY: RGBColor = RGBColor(200, 200, 200);

/// The value map's data.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValueField {
    /// Figure title.
    pub title: String,
    /// The lower-left corner of the floor the grid covers (x, y).
    pub min: [f64; 2],
    /// Its upper-right corner.
    pub max: [f64; 2],
    /// Cells from left to right.
    pub columns: usize,
    /// Cells from bottom to top.
    pub rows: usize,
    /// Each cell's value, row by row from the bottom; `None` for a cell without one.
    pub values: Vec<Option<f64>>,
    /// Each cell's arrow, if it has one: a floor vector at most 1 long (1 spans most of the
    /// cell), drawn from the cell's centre.
    pub arrows: Vec<Option<[f64; 2]>>,
    /// Rectangles drawn over the cells (the world's objects).
    pub landmarks: Vec<FieldLandmark>,
    /// Discs outlined over the cells (the detectable areas).
    pub discs: Vec<FieldDisc>,
}

/// A rectangle of a [`ValueField`] (axis-aligned before `yaw_deg` turns it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FieldLandmark {
    /// Its label.
    pub label: String,
    /// Its centre (x, y).
    pub centre: [f64; 2],
    /// Half its width and height.
    pub half_extents: [f64; 2],
    /// Its rotation, degrees counter-clockwise.
    pub yaw_deg: f64,
    /// Its fill colour.
    pub colour: [u8; 3],
}

/// A disc of a [`ValueField`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FieldDisc {
    /// Its label (the proposition).
    pub label: String,
    /// Its centre (x, y).
    pub centre: [f64; 2],
    /// Its radius.
    pub radius: f64,
    /// Drawn thick and white: the next symbol's area, which the values are about.
    pub highlighted: bool,
}

impl ValueField {
    /// The lowest and highest value (`None` when no cell has one).
    fn range(&self) -> Option<(f64, f64)> {
        let mut values = self.values.iter().flatten().copied();
        let first = values.next()?;
        Some(values.fold((first, first), |(lo, hi), v| (lo.min(v), hi.max(v))))
    }
}

impl Figure for ValueField {
    fn validate(&self) -> Result<(), ReportError> {
        if self.columns == 0 || self.rows == 0 {
            return Err(ReportError::empty("value map: columns and rows"));
        }
        let cells = self.columns * self.rows;
        for (what, len) in [("values", self.values.len()), ("arrows", self.arrows.len())] {
            if len != cells {
                return Err(ReportError::LengthMismatch {
                    what: format!("value map: {what} (one per cell)"),
                    expected: cells,
                    found: len,
                });
            }
        }
        check_finite(
            || "value map: corners".into(),
            self.min.into_iter().chain(self.max),
        )?;
        if self.min[0] >= self.max[0] || self.min[1] >= self.max[1] {
            return Err(ReportError::invalid(format!(
                "value map: the corner {:?} is not below and left of {:?}",
                self.min, self.max
            )));
        }
        check_finite(
            || "value map: values".into(),
            self.values.iter().flatten().copied(),
        )?;
        check_finite(
            || "value map: arrows".into(),
            self.arrows.iter().flatten().flatten().copied(),
        )?;
        for l in &self.landmarks {
            check_finite(
                || format!("value map: landmark {}", l.label),
                l.centre
                    .into_iter()
                    .chain(l.half_extents)
                    .chain([l.yaw_deg]),
            )?;
        }
        for d in &self.discs {
            check_finite(
                || format!("value map: disc {}", d.label),
                d.centre.into_iter().chain([d.radius]),
            )?;
        }
        Ok(())
    }

    fn default_size(&self) -> (u32, u32) {
        let aspect = (self.max[1] - self.min[1]) / (self.max[0] - self.min[0]);
        (700, (540.0 * aspect + 60.0).clamp(240.0, 1600.0) as u32)
    }
}

impl sealed::Draw for ValueField {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), ReportError> {
        let body = root.titled(&self.title, (FONT, 16)).map_err(draw_err)?;
        let (w, _) = body.dim_in_pixel();
        let (plot, bar) = body.split_horizontally(w.saturating_sub(110));
        let [x0, y0] = self.min;
        let [x1, y1] = self.max;
        let mut chart = ChartBuilder::on(&plot)
            .margin(6)
            .x_label_area_size(28)
            .y_label_area_size(36)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .label_style((FONT, 11))
            .draw()
            .map_err(draw_err)?;
        let range = self.range();
        let colour = |v: Option<f64>| -> Result<RGBColor, ReportError> {
            match (v, range) {
                (Some(v), Some((lo, hi))) => {
                    let c = value_colour(v, lo, hi)?;
                    Ok(RGBColor(c.0, c.1, c.2))
                }
                _ => Ok(EMPTY),
            }
        };
        let (dx, dy) = (
            (x1 - x0) / self.columns as f64,
            (y1 - y0) / self.rows as f64,
        );
        let mut rects = Vec::with_capacity(self.values.len());
        for (i, v) in self.values.iter().enumerate() {
            let (c, r) = ((i % self.columns) as f64, (i / self.columns) as f64);
            let (l, b) = (x0 + c * dx, y0 + r * dy);
            rects.push(Rectangle::new(
                [(l, b), (l + dx, b + dy)],
                colour(*v)?.filled(),
            ));
        }
        chart.draw_series(rects).map_err(draw_err)?;
        for l in &self.landmarks {
            let (s, c) = l.yaw_deg.to_radians().sin_cos();
            let [hx, hy] = l.half_extents;
            let corner =
                |a: f64, b: f64| (l.centre[0] + a * c - b * s, l.centre[1] + a * s + b * c);
            let outline = vec![
                corner(-hx, -hy),
                corner(hx, -hy),
                corner(hx, hy),
                corner(-hx, hy),
            ];
            let fill = RGBColor(l.colour[0], l.colour[1], l.colour[2]);
            chart
                .draw_series([Polygon::new(outline.clone(), fill.filled())])
                .map_err(draw_err)?;
            let mut closed = outline;
            closed.push(closed[0]);
            chart
                .draw_series([PathElement::new(closed, BLACK.stroke_width(1))])
                .map_err(draw_err)?;
        }
        let reach = 0.8 * dx.min(dy);
        let arrows: Vec<_> = self
            .values
            .iter()
            .zip(&self.arrows)
            .enumerate()
            .filter_map(|(i, (v, a))| Some((i, (*v)?, (*a)?)))
            .filter(|(_, _, [ax, ay])| ax.hypot(*ay) > 1e-6)
            .map(|(i, _, [ax, ay])| {
                let (c, r) = ((i % self.columns) as f64, (i / self.columns) as f64);
                let length = ax.hypot(ay).min(1.0);
                let (co, s) = (ax / ax.hypot(ay), ay / ax.hypot(ay));
                let centre = (x0 + (c + 0.5) * dx, y0 + (r + 0.5) * dy);
                let half = 0.5 * reach * length;
                let tip = (centre.0 + half * co, centre.1 + half * s);
                let back = (centre.0 - half * co, centre.1 - half * s);
                let head = |turn: f64| {
                    let (s2, c2) = (s.atan2(co) + turn).sin_cos();
                    (tip.0 - 0.25 * reach * c2, tip.1 - 0.25 * reach * s2)
                };
                PathElement::new(
                    vec![back, tip, head(0.5), tip, head(-0.5)],
                    WHITE.stroke_width(1),
                )
            })
            .collect();
        chart.draw_series(arrows).map_err(draw_err)?;
        for d in &self.discs {
            let points: Vec<(f64, f64)> = (0..=64)
                .map(|k| {
                    let t = k as f64 / 64.0 * std::f64::consts::TAU;
                    (
                        d.centre[0] + d.radius * t.cos(),
                        d.centre[1] + d.radius * t.sin(),
                    )
                })
                .collect();
            let style = if d.highlighted {
                WHITE.stroke_width(3)
            } else {
                RGBColor(240, 240, 240).stroke_width(1)
            };
            chart
                .draw_series([PathElement::new(points, style)])
                .map_err(draw_err)?;
            chart
                .draw_series([Text::new(
                    d.label.clone(),
                    (d.centre[0], d.centre[1] - d.radius - 0.02 * (y1 - y0)),
                    (FONT, 11).into_font().color(&BLACK),
                )])
                .map_err(draw_err)?;
        }
        draw_value_bar(&bar, range)
    }
}

/// The colour bar from the lowest value (bottom) to the highest (top).
fn draw_value_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    range: Option<(f64, f64)>,
) -> Result<(), ReportError> {
    let (lo, hi) = range.unwrap_or((0.0, 1.0));
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, hi + 0.5)
    };
    let (_, h) = area.dim_in_pixel();
    let (top, _) = area.split_vertically(h.saturating_sub(40));
    draw_colour_bar_on(&top, "value", (lo, hi), |t| {
        let c = value_ramp(t)?;
        Ok(RGBColor(c.0, c.1, c.2))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::test_util::{TempDir, assert_png, assert_svg};

    fn field() -> ValueField {
        ValueField {
            title: "value map".into(),
            min: [0.0, 0.0],
            max: [10.0, 10.0],
            columns: 3,
            rows: 2,
            values: vec![Some(0.1), Some(0.5), None, Some(0.9), Some(-0.2), Some(0.3)],
            arrows: vec![
                Some([1.0, 0.0]),
                Some([0.0, 0.5]),
                None,
                None,
                Some([0.5, -0.5]),
                Some([0.0, 0.0]),
            ],
            landmarks: vec![FieldLandmark {
                label: "box".into(),
                centre: [8.0, 2.0],
                half_extents: [0.5, 0.5],
                yaw_deg: 30.0,
                colour: [200, 40, 40],
            }],
            discs: vec![FieldDisc {
                label: "check_letter_left".into(),
                centre: [2.0, 5.0],
                radius: 1.0,
                highlighted: true,
            }],
        }
    }

    #[test]
    fn a_value_map_draws_as_png_and_svg() {
        let dir = TempDir::new("value-field");
        let [png, svg] = field().write(dir.0.join("map"), None).unwrap();
        assert_png(&png, field().default_size());
        assert_svg(&svg, "value map");
    }

    #[test]
    fn bad_value_maps_write_nothing() {
        let dir = TempDir::new("value-field-bad");
        let short = ValueField {
            values: vec![Some(1.0)],
            ..field()
        };
        assert!(matches!(
            short.validate(),
            Err(ReportError::LengthMismatch { .. })
        ));
        let nan = ValueField {
            values: vec![Some(f64::NAN), None, None, None, None, None],
            ..field()
        };
        assert!(matches!(nan.validate(), Err(ReportError::NonFinite { .. })));
        let flat = ValueField {
            max: [0.0, 10.0],
            ..field()
        };
        assert!(flat.validate().is_err());
        assert!(short.write(dir.0.join("map"), None).is_err());
        assert!(dir.files().is_empty(), "{:?}", dir.files());
    }
}
