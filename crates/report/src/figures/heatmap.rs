//! The curriculum heatmap (the paper's Fig. 5): success per task and test, one panel per level.

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::{FONT, Figure, draw_colour_bar_on, draw_err, format_si, sealed, truncate};
use crate::error::ReportError;

/// Row labels are drawn only for levels with at most this many tasks.
pub const MAX_LABELLED_ROWS: usize = 30;

/// Row labels longer than this many characters are shortened.
const LABEL_CHARS: usize = 36;

/// The heatmap's data: one [`HeatmapLevel`] per curriculum level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Heatmap {
    /// Figure title.
    pub title: String,
    /// The levels, drawn top to bottom in this order.
    pub levels: Vec<HeatmapLevel>,
}

/// One curriculum level: success of each task at each test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeatmapLevel {
    /// The level's number, shown in the panel caption.
    pub level: usize,
    /// Row labels, top to bottom (e.g. the tasks' formulas).
    pub tasks: Vec<String>,
    /// Environment steps at which each test ran, strictly increasing.
    pub columns: Vec<u64>,
    /// `cells[task][column]`: success rate in [0, 1], `None` when not tested.
    pub cells: Vec<Vec<Option<f64>>>,
}

impl HeatmapLevel {
    /// The x extent of column `j`: halfway to its neighbours (half a gap past the ends).
    fn column_span(&self, j: usize) -> (f64, f64) {
        let c: Vec<f64> = self.columns.iter().map(|&s| s as f64).collect();
        let half_gap = |a: usize, b: usize| (c[b] - c[a]) / 2.0;
        if c.len() == 1 {
            let d = if c[0] > 0.0 { c[0] / 2.0 } else { 0.5 };
            return (c[0] - d, c[0] + d);
        }
        let left = if j == 0 {
            half_gap(0, 1)
        } else {
            half_gap(j - 1, j)
        };
        let right = if j + 1 == c.len() {
            half_gap(j - 1, j)
        } else {
            half_gap(j, j + 1)
        };
        (c[j] - left, c[j] + right)
    }

    /// Weight of this level's panel in the figure's height.
    fn weight(&self) -> u32 {
        70 + 14 * self.tasks.len().clamp(3, MAX_LABELLED_ROWS) as u32
    }
}

/// A cell's colour (the figure's data is validated: its rates are finite).
fn cell_colour(v: Option<f64>) -> RGBColor {
    crate::colour::success_colour(v)
        .unwrap_or(crate::colour::UNTESTED)
        .to_plotters()
}

impl Figure for Heatmap {
    fn validate(&self) -> Result<(), ReportError> {
        if self.levels.is_empty() {
            return Err(ReportError::empty(format!("heatmap {:?}", self.title)));
        }
        for (li, level) in self.levels.iter().enumerate() {
            let name = format!("heatmap level {} (index {li})", level.level);
            if level.tasks.is_empty() {
                return Err(ReportError::empty(format!("{name}: tasks")));
            }
            if level.columns.is_empty() {
                return Err(ReportError::empty(format!("{name}: columns")));
            }
            if let Some(j) = level.columns.windows(2).position(|w| w[0] >= w[1]) {
                return Err(ReportError::invalid(format!(
                    "{name}: columns must increase strictly, but column {} is {} after {}",
                    j + 1,
                    level.columns[j + 1],
                    level.columns[j]
                )));
            }
            if level.cells.len() != level.tasks.len() {
                return Err(ReportError::LengthMismatch {
                    what: format!("{name}: cells (one row per task)"),
                    expected: level.tasks.len(),
                    found: level.cells.len(),
                });
            }
            for (r, row) in level.cells.iter().enumerate() {
                if row.len() != level.columns.len() {
                    return Err(ReportError::LengthMismatch {
                        what: format!("{name}: cells row {r} (one cell per column)"),
                        expected: level.columns.len(),
                        found: row.len(),
                    });
                }
                for (c, v) in row.iter().enumerate() {
                    if let Some(v) = *v {
                        if !v.is_finite() {
                            return Err(ReportError::NonFinite {
                                what: format!("{name}: cells row {r}"),
                                index: c,
                                value: v,
                            });
                        }
                        if !(0.0..=1.0).contains(&v) {
                            return Err(ReportError::invalid(format!(
                                "{name}: cell ({r}, {c}) = {v} is not a success rate in [0, 1]"
                            )));
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn default_size(&self) -> (u32, u32) {
        let panels: u32 = self.levels.iter().map(HeatmapLevel::weight).sum();
        (900, (40 + panels).clamp(240, 2400))
    }
}

impl sealed::Draw for Heatmap {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), ReportError> {
        let body = root.titled(&self.title, (FONT, 20)).map_err(draw_err)?;
        let (w, h) = body.dim_in_pixel();
        let (panels, bar) = body.split_horizontally(w.saturating_sub(100));

        // Shared x range, so the levels' test steps line up.
        let mut x0 = f64::INFINITY;
        let mut x1 = f64::NEG_INFINITY;
        for level in &self.levels {
            x0 = x0.min(level.column_span(0).0);
            x1 = x1.max(level.column_span(level.columns.len() - 1).1);
        }

        // Panel heights in proportion to their weights.
        let total: u32 = self.levels.iter().map(HeatmapLevel::weight).sum();
        let mut acc = 0u32;
        let breaks: Vec<u32> = self.levels[..self.levels.len() - 1]
            .iter()
            .map(|l| {
                acc += l.weight();
                (u64::from(acc) * u64::from(h) / u64::from(total)) as u32
            })
            .collect();
        let areas = panels.split_by_breakpoints(Vec::<u32>::new(), breaks);
        let labelled = self
            .levels
            .iter()
            .filter(|l| l.tasks.len() <= MAX_LABELLED_ROWS)
            .flat_map(|l| {
                l.tasks
                    .iter()
                    .map(|t| truncate(t, LABEL_CHARS).chars().count())
            })
            .max();
        let y_area = match labelled {
            Some(chars) => (chars as u32 * 7 + 16).max(60).min(w / 3),
            None => 60,
        };

        for (i, (level, area)) in self.levels.iter().zip(&areas).enumerate() {
            let last = i + 1 == self.levels.len();
            self.draw_level(level, area, (x0, x1), y_area, last)?;
        }
        draw_colour_bar(&bar)
    }
}

impl Heatmap {
    fn draw_level<DB: DrawingBackend>(
        &self,
        level: &HeatmapLevel,
        area: &DrawingArea<DB, Shift>,
        (x0, x1): (f64, f64),
        y_area: u32,
        last: bool,
    ) -> Result<(), ReportError> {
        let n = level.tasks.len();
        let mut chart = ChartBuilder::on(area)
            .caption(format!("level {} ({} tasks)", level.level, n), (FONT, 14))
            .margin(4)
            .x_label_area_size(if last { 36 } else { 22 })
            .y_label_area_size(y_area)
            .build_cartesian_2d(x0..x1, -0.5..(n as f64 - 0.5))
            .map_err(draw_err)?;

        // Row r (task r) is drawn at y = n − 1 − r, so the first task is at the top.
        let labels = n <= MAX_LABELLED_ROWS;
        let y_label = |y: &f64| -> String {
            let r = y.round();
            if !labels || (y - r).abs() > 1e-6 || r < 0.0 || r >= n as f64 {
                return String::new();
            }
            truncate(&level.tasks[n - 1 - r as usize], LABEL_CHARS)
        };
        let x_label = |x: &f64| format_si(*x);
        let (pw, _) = area.dim_in_pixel();
        let mut mesh = chart.configure_mesh();
        mesh.disable_mesh()
            .x_labels((pw / 110).max(2) as usize)
            .y_labels(if labels { n } else { 0 })
            .x_label_formatter(&x_label)
            .y_label_formatter(&y_label)
            .label_style((FONT, 11));
        if last {
            mesh.x_desc("environment steps");
        }
        if !labels {
            mesh.y_desc(format!("{n} tasks"));
        }
        mesh.draw().map_err(draw_err)?;

        // One rectangle per run of equal colours down each column keeps big levels small.
        let mut rects = Vec::new();
        for j in 0..level.columns.len() {
            let (l, r) = level.column_span(j);
            let mut start = 0;
            while start < n {
                let colour = cell_colour(level.cells[start][j]);
                let mut end = start + 1;
                while end < n && cell_colour(level.cells[end][j]) == colour {
                    end += 1;
                }
                // Tasks start..end occupy y from n − end − 0.5 to n − start − 0.5.
                let top = n as f64 - start as f64 - 0.5;
                let bottom = n as f64 - end as f64 - 0.5;
                rects.push(Rectangle::new([(l, bottom), (r, top)], colour.filled()));
                start = end;
            }
        }
        chart.draw_series(rects).map_err(draw_err)?;
        Ok(())
    }
}

/// The 0..1 colour bar and the "not tested" swatch, in the strip right of the panels.
fn draw_colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> Result<(), ReportError> {
    let (_, h) = area.dim_in_pixel();
    let (top, rest) = area.split_vertically(h.saturating_sub(40).min(360));
    draw_colour_bar_on(&top, "success", (0.0, 1.0), |t| Ok(cell_colour(Some(t))))?;
    rest.draw(&Rectangle::new(
        [(8, 6), (22, 20)],
        crate::colour::UNTESTED.to_plotters().filled(),
    ))
    .map_err(draw_err)?;
    rest.draw(&Text::new("not tested", (26, 7), (FONT, 11)))
        .map_err(draw_err)?;
    Ok(())
}
