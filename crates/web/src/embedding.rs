//! The page's Fig. 6: the embeddings of a policy's own rollouts (`siams_train::EmbedRollouts`,
//! the same collection as `siams embed`), projected to 3-D by PCA (`siams_report::Pca`), each
//! point coloured by its next symbol (the map's area colour) and by its spec (`hue_ramp`: θ as
//! hue from red to violet, d as brightness; the CLI's fig6b code). The page collects an
//! episode per call so it stays responsive, then asks for the figure.

use serde::Serialize;
use siams_report::{Pca, hue_ramp};
use siams_train::{Agent, EmbedRollouts, now_or_never, spec_units};

use crate::WebError;
use crate::presentation::{area_colour, spec_text};

/// The most episodes the page collects for one figure.
pub const MAX_EPISODES: usize = 200;

/// How far a collection has come.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EmbedProgress {
    /// Episodes run.
    pub episodes: usize,
    /// Episodes asked for.
    pub of: usize,
    /// Points collected.
    pub points: usize,
}

/// One point of the figure.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FigurePoint {
    /// The first three principal components.
    pub xyz: [f32; 3],
    /// Its next symbol: an index into [`EmbedFigure::legend`].
    pub symbol: usize,
    /// Its colour when coloured by next symbol (`#rrggbb`).
    pub symbol_colour: String,
    /// Its colour when coloured by spec, or `null` for a reach spec (which has no θ or d).
    pub spec_colour: Option<String>,
    /// What it is, for the hover readout: episode, step, next symbol and its spec.
    pub label: String,
}

/// A legend entry: a symbol, its colour and how many points it has.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LegendEntry {
    /// The proposition.
    pub symbol: String,
    /// Its colour (`#rrggbb`), the map's area colour.
    pub colour: String,
    /// Its points.
    pub points: usize,
}

/// Fig. 6 for the page.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EmbedFigure {
    /// The points, in collection order.
    pub points: Vec<FigurePoint>,
    /// Every proposition of the scenario, in scenario order.
    pub legend: Vec<LegendEntry>,
    /// The share of the variance each of the three components explains.
    pub explained_variance_ratio: Vec<f32>,
    /// The embedding's width (state and task embeddings together).
    pub embedding_dim: usize,
    /// Episodes the points come from.
    pub episodes: usize,
}

/// A Fig. 6 collection for one policy.
pub struct EmbedSession {
    agent: Agent,
    rollouts: EmbedRollouts,
    episodes: usize,
}

impl EmbedSession {
    /// A collection of `episodes` (1 to [`MAX_EPISODES`]) rollouts of the policy in `policy`
    /// (a policy file or a checkpoint), starts and actions from `seed`.
    pub fn new(policy: &[u8], seed: u64, episodes: usize) -> Result<Self, WebError> {
        if !(1..=MAX_EPISODES).contains(&episodes) {
            return Err(WebError::OutOfRange {
                name: "episodes",
                max: MAX_EPISODES,
                got: episodes,
            });
        }
        let agent = Agent::from_bytes(policy, seed)?;
        let rollouts = EmbedRollouts::new(&agent, seed)?;
        Ok(EmbedSession {
            agent,
            rollouts,
            episodes,
        })
    }

    /// Runs the next episode (none once all have run).
    pub fn step(&mut self) -> Result<EmbedProgress, WebError> {
        if !self.is_done() {
            now_or_never(self.rollouts.run_episode(&mut self.agent))
                .ok_or(WebError::NotAtOnce)??;
        }
        Ok(self.progress())
    }

    /// Whether every episode asked for has run.
    pub fn is_done(&self) -> bool {
        self.rollouts.episodes() >= self.episodes
    }

    /// How far the collection has come.
    pub fn progress(&self) -> EmbedProgress {
        EmbedProgress {
            episodes: self.rollouts.episodes(),
            of: self.episodes,
            points: self.rollouts.points().len(),
        }
    }

    /// The figure of the points collected so far (at least four are needed).
    pub fn figure(&self) -> Result<EmbedFigure, WebError> {
        let points = self.rollouts.points();
        if points.len() < 4 {
            return Err(WebError::TooFewPoints(points.len()));
        }
        let width = points[0].embedding.len();
        let flat: Vec<f32> = points
            .iter()
            .flat_map(|p| p.embedding.iter().copied())
            .collect();
        let pca = Pca::fit_flat(&flat, width, 3).map_err(WebError::Pca)?;
        let props = self.rollouts.propositions();
        let mut counts = vec![0; props.len()];
        let mut figure_points = Vec::with_capacity(points.len());
        for p in points {
            let projected = pca.project(&p.embedding).map_err(WebError::Pca)?;
            let spec_colour = match spec_units(&p.spec, self.rollouts.ranges()) {
                Some((theta, d)) => Some(
                    hue_ramp(f64::from(theta), f64::from(d))
                        .map_err(WebError::Colour)?
                        .hex(),
                ),
                None => None,
            };
            counts[p.symbol] += 1;
            figure_points.push(FigurePoint {
                xyz: [projected[0], projected[1], projected[2]],
                symbol: p.symbol,
                symbol_colour: area_colour(p.symbol),
                spec_colour,
                label: format!(
                    "episode {}, step {}: next {} ({})",
                    p.episode + 1,
                    p.step,
                    props[p.symbol],
                    spec_text(&p.spec)
                ),
            });
        }
        Ok(EmbedFigure {
            points: figure_points,
            legend: props
                .iter()
                .zip(counts)
                .enumerate()
                .map(|(i, (symbol, points))| LegendEntry {
                    symbol: symbol.clone(),
                    colour: area_colour(i),
                    points,
                })
                .collect(),
            explained_variance_ratio: pca.explained_variance_ratio().to_vec(),
            embedding_dim: width,
            episodes: self.rollouts.episodes(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped navigation-scenario-1 agent: trained, so its episodes end soon.
    const NAV1: &[u8] = include_bytes!("../../../web/policies/nav1.bin");

    fn collect(seed: u64, episodes: usize) -> EmbedSession {
        let mut session = EmbedSession::new(NAV1, seed, episodes).unwrap();
        let mut last = session.progress();
        while !session.is_done() {
            let progress = session.step().unwrap();
            assert_eq!(progress.episodes, last.episodes + 1);
            assert!(progress.points >= last.points);
            last = progress;
        }
        assert_eq!(
            session.step().unwrap(),
            last,
            "a finished collection runs nothing"
        );
        session
    }

    #[test]
    fn the_figure_projects_every_point_with_both_colourings() {
        let session = collect(3, 4);
        let figure = session.figure().unwrap();
        assert_eq!(figure.episodes, 4);
        assert_eq!(figure.points.len(), session.progress().points);
        let props = [
            "reach_bluebox",
            "reach_redbox",
            "check_letter_left",
            "check_letter_right",
        ];
        let symbols: Vec<&str> = figure.legend.iter().map(|e| e.symbol.as_str()).collect();
        assert_eq!(symbols, props);
        let counted: usize = figure.legend.iter().map(|e| e.points).sum();
        assert_eq!(counted, figure.points.len());
        let ratios = &figure.explained_variance_ratio;
        assert_eq!(ratios.len(), 3);
        assert!(ratios.windows(2).all(|w| w[0] >= w[1]), "{ratios:?}");
        assert!(ratios.iter().sum::<f32>() <= 1.0 + 1e-5);
        for p in &figure.points {
            assert!(p.xyz.iter().all(|v| v.is_finite()));
            assert_eq!(p.symbol_colour, area_colour(p.symbol));
            // The boxes are reached (no θ or d); the letters' areas have both.
            assert_eq!(
                p.spec_colour.is_none(),
                props[p.symbol].starts_with("reach")
            );
            assert!(p.label.contains(props[p.symbol]), "{}", p.label);
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_figure_and_another_seed_another() {
        let figure = |seed| collect(seed, 2).figure().unwrap();
        assert_eq!(figure(5), figure(5));
        assert_ne!(figure(5).points, figure(6).points);
    }

    #[test]
    fn bad_counts_and_files_are_refused() {
        for episodes in [0, MAX_EPISODES + 1] {
            let err = EmbedSession::new(NAV1, 0, episodes).err().unwrap();
            assert!(
                matches!(err, WebError::OutOfRange { name: "episodes", got, .. } if got == episodes),
                "{err}"
            );
            assert!(err.to_string().contains("episodes must lie in"), "{err}");
        }
        assert!(matches!(
            EmbedSession::new(&NAV1[..100], 0, 1),
            Err(WebError::Train(_))
        ));
        assert!(EmbedSession::new(b"not a policy", 0, 1).is_err());
        let session = EmbedSession::new(NAV1, 0, 1).unwrap();
        let err = session.figure().unwrap_err();
        assert!(matches!(err, WebError::TooFewPoints(_)), "{err}");
        assert!(err.to_string().contains("too few to project"), "{err}");
    }
}
