//! The critic's value over the floor, for the task and specs now: the page's value overlay
//! and `siams value-map`.
//!
//! A grid of cells covers the world's top view. At each cell's centre the agent is put facing
//! each of the world's map headings (the navigation agent's 12 turn steps; the arm's end
//! effector, which has no heading, once, at its height now) and the policy reads the
//! observation it would really have there ([`TaskEnv::with_agent_at_each`]: the `state` vector, or
//! the rendered camera frame for pixels) with the task's formula now and the next symbol's
//! spec. A cell shows the highest value over its headings, that heading, and the policy's most
//! likely action there (the action with the largest logit, or the Gaussian's mean) with the
//! arrow the world draws for it ([`TaskEnv::map_arrow`]). A cell where the agent fits at no
//! heading (a box, a wall, outside the arm's workspace) has none.

use glam::Vec2;
use serde::{Deserialize, Serialize};
use siams_env::{Action, Env, ObsMode, TaskEnv};
use siams_policy::DistParams;

use crate::batch::{HostBatch, HostObs, Pool};
use crate::rollout::read_floats;
use crate::{Agent, TrainError};

/// The most cells a value map has along either side.
pub const MAX_VALUE_CELLS: usize = 64;

/// Observations per forward pass (bounds the CNN's activations for pixel policies).
const CHUNK: usize = 256;

/// How finely a value map covers the world's top view.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ValueGrid {
    /// Cells from left to right.
    pub columns: usize,
    /// Cells from bottom to top.
    pub rows: usize,
}

impl Default for ValueGrid {
    fn default() -> Self {
        ValueGrid::square(20)
    }
}

impl ValueGrid {
    /// `n` × `n` cells.
    pub fn square(n: usize) -> Self {
        ValueGrid {
            columns: n,
            rows: n,
        }
    }

    /// Whether both sides are between 1 and [`MAX_VALUE_CELLS`] (an error saying which when not).
    pub fn check(&self) -> Result<(), TrainError> {
        for (side, n) in [("columns", self.columns), ("rows", self.rows)] {
            if !(1..=MAX_VALUE_CELLS).contains(&n) {
                return Err(TrainError::ValueMap(format!(
                    "{n} {side}: a value map has 1 to {MAX_VALUE_CELLS} cells along each side"
                )));
            }
        }
        Ok(())
    }
}

/// One cell of a [`ValueMap`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ValueCell {
    /// The cell's centre, where the agent was put (world x, y).
    pub x: f32,
    /// See `x`.
    pub y: f32,
    /// The highest value over the headings; `None` where the agent fits at none.
    pub value: Option<f32>,
    /// The heading of that value (degrees, counter-clockwise from +x, in `[-180, 180)`);
    /// `None` for the arm, which has no heading, and where there is no value.
    pub heading_deg: Option<f32>,
    /// The most likely discrete action at that heading (the navigation's action index).
    pub action: Option<usize>,
    /// The Gaussian's mean at that place (the arm's displacement per axis).
    pub mean: Option<Vec<f32>>,
    /// Where that action takes the agent on the floor, at most 1 long (see
    /// [`TaskEnv::map_arrow`]): what the page and the figure draw as the cell's arrow.
    pub arrow: Option<[f32; 2]>,
}

/// The critic's value over a grid of the floor (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ValueMap {
    /// The lower-left corner of the area the grid covers (the world's top view).
    pub min: [f32; 2],
    /// Its upper-right corner.
    pub max: [f32; 2],
    /// The grid.
    pub grid: ValueGrid,
    /// The headings tried at each cell.
    pub headings: usize,
    /// The formula the values are for (the task as progressed now).
    pub formula: String,
    /// The cells, row by row from the bottom, left to right in a row.
    pub cells: Vec<ValueCell>,
    /// The lowest value of any cell (`None` when no cell has one).
    pub lowest: Option<f32>,
    /// The highest.
    pub highest: Option<f32>,
}

/// The best heading found so far at a cell: `(value, heading index)`.
type Best = Option<(f32, usize)>;

/// The most likely action at a cell's best heading, and its arrow.
#[derive(Clone, Debug, Default)]
struct Choice {
    action: Option<usize>,
    mean: Option<Vec<f32>>,
    arrow: Option<[f32; 2]>,
}

impl Agent {
    /// The value map of `env`'s task, specs and world now over `grid` (see the module docs).
    /// `env` is left as it was. An environment of another world or scenario, or a grid out of
    /// range, is an error.
    pub async fn value_map(
        &mut self,
        env: &mut TaskEnv,
        grid: ValueGrid,
    ) -> Result<ValueMap, TrainError> {
        self.check(env)?;
        grid.check()?;
        let view = env.world().top_view();
        let headings = env.map_headings();
        let formula = self.space.shared(Pool::Test, 0, env, env.formula())?;
        let (spec, next) = (env.next_spec_vector(), env.next_symbol());
        let size = (view.max - view.min) / Vec2::new(grid.columns as f32, grid.rows as f32);
        let centre = |cell: usize| {
            let (column, row) = (cell % grid.columns, cell / grid.columns);
            view.min + size * Vec2::new(column as f32 + 0.5, row as f32 + 0.5)
        };
        let heading = |k: usize| k as f32 * std::f32::consts::TAU / headings as f32;
        let poses = grid.columns * grid.rows * headings;
        let mut best: Vec<Best> = vec![None; grid.columns * grid.rows];
        let mut choice: Vec<Choice> = vec![Choice::default(); best.len()];
        let (mut pixels, mut states, mut fitted) = (Vec::new(), Vec::new(), Vec::new());
        let obs_mode = self.config.obs;
        for start in (0..poses).step_by(CHUNK) {
            pixels.clear();
            states.clear();
            fitted.clear();
            let chunk = start..(start + CHUNK).min(poses);
            let scratch = &mut self.states;
            let placed = chunk
                .clone()
                .map(|pose| (centre(pose / headings), heading(pose % headings)));
            env.with_agent_at_each(placed, |i, e| {
                match obs_mode {
                    ObsMode::Pixels => pixels.extend_from_slice(e.camera_image()),
                    ObsMode::State => {
                        e.write_state(scratch);
                        states.extend_from_slice(scratch);
                    }
                }
                let pose = chunk.start + i;
                fitted.push((pose / headings, pose % headings));
            });
            if fitted.is_empty() {
                continue;
            }
            let n = fitted.len();
            let obs = match obs_mode {
                ObsMode::Pixels => HostObs::Pixels(&pixels),
                ObsMode::State => HostObs::State(&states, states.len() / n),
            };
            let input = self.space.input(
                &HostBatch {
                    obs,
                    specs: &vec![spec; n],
                    next: &vec![next; n],
                    formulas: &vec![formula; n],
                },
                self.model.config().max_symbols,
                &self.device,
            )?;
            let out = self.model.forward(&input)?;
            let (dist, discrete) = match out.dist {
                DistParams::Categorical { logits } => (logits, true),
                DistParams::Gaussian { mean, .. } => (mean, false),
            };
            let width = dist.dims()[1];
            let read = read_floats(vec![out.value, dist.flatten::<1>(0, 1)]).await?;
            let (values, rows) = (&read[0], &read[1]);
            for (i, &(cell, k)) in fitted.iter().enumerate() {
                let value = values[i];
                if best[cell].is_some_and(|(v, _)| v >= value) {
                    continue;
                }
                best[cell] = Some((value, k));
                let row = &rows[i * width..(i + 1) * width];
                let (action, mean, taken) = if discrete {
                    let a = argmax(row);
                    (Some(a), None, Action::Discrete(a as u32))
                } else {
                    let mut d = [0.0; 3];
                    d.iter_mut().zip(row).for_each(|(x, m)| *x = *m);
                    (
                        None,
                        Some(row.to_vec()),
                        env.action_space().clip(&Action::Continuous(d)),
                    )
                };
                let arrow = Some(env.map_arrow(heading(k), &taken).to_array());
                choice[cell] = Choice {
                    action,
                    mean,
                    arrow,
                };
            }
        }
        let cells: Vec<ValueCell> = best
            .iter()
            .zip(choice)
            .enumerate()
            .map(
                |(
                    cell,
                    (
                        best,
                        Choice {
                            action,
                            mean,
                            arrow,
                        },
                    ),
                )| {
                    let at = centre(cell);
                    ValueCell {
                        x: at.x,
                        y: at.y,
                        value: best.map(|(v, _)| v),
                        heading_deg: best
                            .filter(|_| headings > 1)
                            .map(|(_, k)| wrap_degrees(k as f32 * 360.0 / headings as f32)),
                        arrow,
                        action,
                        mean,
                    }
                },
            )
            .collect();
        let values = || cells.iter().filter_map(|c| c.value);
        Ok(ValueMap {
            min: view.min.to_array(),
            max: view.max.to_array(),
            grid,
            headings,
            formula: env.store().display(env.formula()).to_string(),
            lowest: values().reduce(f32::min),
            highest: values().reduce(f32::max),
            cells,
        })
    }
}

/// The index of the largest entry (the first of equal ones).
fn argmax(row: &[f32]) -> usize {
    let mut best = 0;
    for (i, &x) in row.iter().enumerate() {
        if x > row[best] {
            best = i;
        }
    }
    best
}

/// `degrees` in `[-180, 180)`.
fn wrap_degrees(degrees: f32) -> f32 {
    (degrees + 180.0).rem_euclid(360.0) - 180.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_out_of_range_are_refused_by_side() {
        assert!(ValueGrid::square(1).check().is_ok());
        assert!(ValueGrid::square(MAX_VALUE_CELLS).check().is_ok());
        let err = ValueGrid {
            columns: 0,
            rows: 5,
        }
        .check()
        .unwrap_err();
        assert!(err.to_string().contains("0 columns"), "{err}");
        let err = ValueGrid {
            columns: 5,
            rows: 65,
        }
        .check()
        .unwrap_err();
        assert!(err.to_string().contains("65 rows"), "{err}");
    }

    #[test]
    fn argmax_takes_the_first_of_equals_and_degrees_wrap() {
        assert_eq!(argmax(&[0.0, 2.0, 2.0, -1.0]), 1);
        assert_eq!(wrap_degrees(0.0), 0.0);
        assert_eq!(wrap_degrees(180.0), -180.0);
        assert_eq!(wrap_degrees(330.0), -30.0);
    }
}
