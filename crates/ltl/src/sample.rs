//! Task samplers (LTL2Action's families) and the SIAMS curriculum task sets.
//!
//! # LTL2Action samplers
//!
//! Named as in LTL2Action, e.g. `Eventually_1_5_1_4`:
//!
//! * `Eventually_a_b_c_d` — a conjunction of c..d sequences, each of a..b steps shaped
//!   `F(t1 & F(t2 & … F tn))`; each step is a disjunction of two propositions with probability
//!   0.25, otherwise one proposition, never reusing the previous step's propositions.
//!   Needs at least 4 propositions.
//! * `Until_a_b_c_d` — a conjunction of c..d chains of a..b levels
//!   `!p1 U (q1 & (!p2 U q2))`…; its propositions are drawn without replacement, so it needs
//!   `2·b·d` of them.
//! * `Sequence_a_b` — one `F`-chain of a..b propositions with no immediate repeats. Needs at
//!   least 2 propositions.
//!
//! All draws use the RNG passed in, with integer ranges sampled as `u32` so the same seed gives
//! the same formulas natively and in wasm.
//!
//! # SIAMS curriculum
//!
//! A scenario (siams-env's `Scenario`, next to its world) lists its propositions; curriculum
//! level n holds every chain `F(p1 & F(p2 & … F pn))` of n distinct entries of that list, in
//! every order. In navigation scenario 2 each letter symbol appears twice with different
//! mapping specifications; the two occurrences are distinct propositions
//! (`check_letter_left_1`, `check_letter_left_2`) that the environment maps to the same symbol,
//! each with its own spec.

use std::fmt;
use std::str::FromStr;

use rand::Rng;

use crate::formula::{Formula, Prop, PropositionError, Store};

/// A sampler of LTL2Action's task families (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampler {
    /// `Eventually_a_b_c_d`.
    Eventually {
        /// Steps per sequence, inclusive range.
        levels: (usize, usize),
        /// Sequences in the conjunction, inclusive range.
        conjunctions: (usize, usize),
    },
    /// `Until_a_b_c_d`.
    Until {
        /// Levels per chain, inclusive range.
        levels: (usize, usize),
        /// Chains in the conjunction, inclusive range.
        conjunctions: (usize, usize),
    },
    /// `Sequence_a_b`.
    Sequence {
        /// Chain length, inclusive range.
        length: (usize, usize),
    },
}

/// The largest count a sampler name may ask for (levels, conjunctions, lengths).
pub const MAX_SAMPLER_COUNT: usize = 64;

/// Errors naming or using a sampler, or building a scenario.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SamplerError {
    /// The name is not one of the families or its numbers are malformed.
    #[error(
        "unknown sampler `{0}`: expected Eventually_a_b_c_d, Until_a_b_c_d or Sequence_a_b with \
         1 <= a <= b <= {MAX_SAMPLER_COUNT} (and c <= d)"
    )]
    BadName(String),
    /// Not enough propositions for the sampler.
    #[error("{sampler} needs at least {needed} propositions, got {given}")]
    TooFewPropositions {
        /// The sampler's name.
        sampler: String,
        /// How many it needs.
        needed: usize,
        /// How many were given.
        given: usize,
    },
    /// The same proposition was given twice.
    #[error("proposition `{0}` is listed twice")]
    DuplicateProposition(String),
    /// A scenario proposition the store refused.
    #[error(transparent)]
    Proposition(#[from] PropositionError),
}

impl Sampler {
    /// The three samplers `siams bench ltl` measures: LTL2Action's defaults.
    pub const LTL2ACTION_DEFAULTS: [&'static str; 3] =
        ["Eventually_1_5_1_4", "Until_1_3_1_2", "Sequence_2_4"];

    /// The fewest propositions the sampler can draw from.
    pub fn min_props(&self) -> usize {
        match *self {
            Sampler::Eventually { .. } => 4,
            Sampler::Until {
                levels,
                conjunctions,
            } => 2 * levels.1 * conjunctions.1,
            Sampler::Sequence { .. } => 2,
        }
    }

    /// Draws one formula over `props` (distinct, interned in `store`).
    ///
    /// ```
    /// use rand::SeedableRng;
    /// use siams_ltl::{sample::Sampler, Store};
    /// let mut store = Store::new();
    /// let props: Vec<_> = ["a", "b", "c", "d"].iter().map(|p| store.prop(p).unwrap()).collect();
    /// let sampler: Sampler = "Sequence_2_4".parse().unwrap();
    /// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    /// let f = sampler.sample(&mut store, &props, &mut rng).unwrap();
    /// assert!(store.display(f).to_string().starts_with("F("));
    /// ```
    pub fn sample(
        &self,
        store: &mut Store,
        props: &[Prop],
        rng: &mut impl Rng,
    ) -> Result<Formula, SamplerError> {
        let needed = self.min_props();
        if props.len() < needed {
            return Err(SamplerError::TooFewPropositions {
                sampler: self.to_string(),
                needed,
                given: props.len(),
            });
        }
        for (i, p) in props.iter().enumerate() {
            if props[..i].contains(p) {
                return Err(SamplerError::DuplicateProposition(
                    store.prop_name(*p).to_owned(),
                ));
            }
        }
        Ok(match *self {
            Sampler::Eventually {
                levels,
                conjunctions,
            } => {
                let n = uniform_inclusive(rng, conjunctions);
                let mut sequences = Vec::with_capacity(n);
                for _ in 0..n {
                    let len = uniform_inclusive(rng, levels);
                    let steps = eventually_steps(store, props, len, rng);
                    sequences.push(chain(store, &steps));
                }
                store.and(&sequences)
            }
            Sampler::Until {
                levels,
                conjunctions,
            } => {
                let drawn = draw_without_replacement(props, needed, rng);
                let n = uniform_inclusive(rng, conjunctions);
                let mut next = 0;
                let mut chains = Vec::with_capacity(n);
                for _ in 0..n {
                    let depth = uniform_inclusive(rng, levels);
                    let mut task = store.ff();
                    for level in 0..depth {
                        let p = store.atom(drawn[next]);
                        let q = store.atom(drawn[next + 1]);
                        next += 2;
                        let not_p = store.not(p);
                        let target = if level == 0 { q } else { store.and2(q, task) };
                        task = store.until(not_p, target);
                    }
                    chains.push(task);
                }
                store.and(&chains)
            }
            Sampler::Sequence { length } => {
                let len = uniform_inclusive(rng, length);
                let mut steps = Vec::with_capacity(len);
                let mut last = None;
                for _ in 0..len {
                    let mut i = uniform_below(rng, props.len() - usize::from(last.is_some()));
                    if let Some(l) = last
                        && i >= l
                    {
                        i += 1;
                    }
                    last = Some(i);
                    steps.push(store.atom(props[i]));
                }
                chain(store, &steps)
            }
        })
    }
}

/// An integer uniform in `0..n` (n ≥ 1), drawn as `u32` for portability.
fn uniform_below(rng: &mut impl Rng, n: usize) -> usize {
    rng.random_range(0..n as u32) as usize
}

fn uniform_inclusive(rng: &mut impl Rng, (lo, hi): (usize, usize)) -> usize {
    rng.random_range(lo as u32..=hi as u32) as usize
}

/// `count` distinct entries of `items`, by a partial Fisher–Yates shuffle.
fn draw_without_replacement<T: Copy>(items: &[T], count: usize, rng: &mut impl Rng) -> Vec<T> {
    let mut pool = items.to_vec();
    for i in 0..count {
        let j = i + uniform_below(rng, pool.len() - i);
        pool.swap(i, j);
    }
    pool.truncate(count);
    pool
}

/// The steps of one `Eventually` sequence: single propositions or two-way disjunctions, never
/// reusing the previous step's propositions.
fn eventually_steps(
    store: &mut Store,
    props: &[Prop],
    len: usize,
    rng: &mut impl Rng,
) -> Vec<Formula> {
    let mut steps = Vec::with_capacity(len);
    let mut last: Vec<Prop> = Vec::new();
    for _ in 0..len {
        let population: Vec<Prop> = props
            .iter()
            .copied()
            .filter(|p| !last.contains(p))
            .collect();
        let disjunction = rng.random::<f64>() < 0.25;
        let chosen = draw_without_replacement(&population, if disjunction { 2 } else { 1 }, rng);
        let atoms: Vec<Formula> = chosen.iter().map(|&p| store.atom(p)).collect();
        steps.push(store.or(&atoms));
        last = chosen;
    }
    steps
}

/// `F(t1 & F(t2 & … F tn))`.
pub fn chain(store: &mut Store, steps: &[Formula]) -> Formula {
    let Some((&last, init)) = steps.split_last() else {
        return store.tt();
    };
    let mut acc = store.eventually(last);
    for &t in init.iter().rev() {
        let both = store.and2(t, acc);
        acc = store.eventually(both);
    }
    acc
}

impl FromStr for Sampler {
    type Err = SamplerError;

    fn from_str(name: &str) -> Result<Self, Self::Err> {
        let bad = || SamplerError::BadName(name.to_owned());
        let mut parts = name.split('_');
        let family = parts.next().ok_or_else(bad)?;
        let numbers: Vec<usize> = parts
            .map(|p| p.parse::<usize>().map_err(|_| bad()))
            .collect::<Result<_, _>>()?;
        let range = |lo: usize, hi: usize| {
            if lo >= 1 && lo <= hi && hi <= MAX_SAMPLER_COUNT {
                Ok((lo, hi))
            } else {
                Err(bad())
            }
        };
        match (family, numbers.as_slice()) {
            ("Eventually", &[a, b, c, d]) => Ok(Sampler::Eventually {
                levels: range(a, b)?,
                conjunctions: range(c, d)?,
            }),
            ("Until", &[a, b, c, d]) => Ok(Sampler::Until {
                levels: range(a, b)?,
                conjunctions: range(c, d)?,
            }),
            ("Sequence", &[a, b]) => Ok(Sampler::Sequence {
                length: range(a, b)?,
            }),
            _ => Err(bad()),
        }
    }
}

impl fmt::Display for Sampler {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Sampler::Eventually {
                levels,
                conjunctions,
            } => write!(
                f,
                "Eventually_{}_{}_{}_{}",
                levels.0, levels.1, conjunctions.0, conjunctions.1
            ),
            Sampler::Until {
                levels,
                conjunctions,
            } => write!(
                f,
                "Until_{}_{}_{}_{}",
                levels.0, levels.1, conjunctions.0, conjunctions.1
            ),
            Sampler::Sequence { length } => write!(f, "Sequence_{}_{}", length.0, length.1),
        }
    }
}

/// One curriculum task: its formula and the scenario entries it chains, in order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Task {
    /// `F(p1 & F(p2 & … F pn))`.
    pub formula: Formula,
    /// Indices into the scenario's symbol list, in chain order.
    pub symbols: Vec<usize>,
}

/// The task sets of every curriculum level of a scenario.
///
/// ```
/// use siams_ltl::sample::Curriculum;
/// let mut store = siams_ltl::Store::new();
/// let props = ["reach_bluebox", "reach_redbox", "check_letter_left", "check_letter_right"];
/// let curriculum = Curriculum::new(&mut store, &props, 4).unwrap();
/// let sizes: Vec<_> = (1..=4).map(|l| curriculum.tasks(l).len()).collect();
/// assert_eq!(sizes, [4, 12, 24, 24]);
/// ```
#[derive(Clone, Debug)]
pub struct Curriculum {
    levels: Vec<Vec<Task>>,
}

impl Curriculum {
    /// Builds every level up to `max_level` (at most the number of propositions): level n
    /// holds all ordered selections of n distinct `propositions`.
    pub fn new(
        store: &mut Store,
        propositions: &[&str],
        max_level: usize,
    ) -> Result<Self, SamplerError> {
        let mut atoms = Vec::with_capacity(propositions.len());
        for name in propositions {
            let prop = store.prop(name)?;
            atoms.push(store.atom(prop));
        }
        let max_level = max_level.min(atoms.len());
        let mut levels = Vec::with_capacity(max_level);
        for level in 1..=max_level {
            let mut tasks = Vec::new();
            let mut order = Vec::with_capacity(level);
            let mut used = vec![false; atoms.len()];
            permutations(level, &mut order, &mut used, &mut |order: &[usize]| {
                let steps: Vec<Formula> = order.iter().map(|&i| atoms[i]).collect();
                tasks.push(Task {
                    formula: chain(store, &steps),
                    symbols: order.to_vec(),
                });
            });
            levels.push(tasks);
        }
        Ok(Curriculum { levels })
    }

    /// The highest level.
    pub fn max_level(&self) -> usize {
        self.levels.len()
    }

    /// The tasks of `level` (1-based; empty outside `1..=max_level`).
    pub fn tasks(&self, level: usize) -> &[Task] {
        level
            .checked_sub(1)
            .and_then(|i| self.levels.get(i))
            .map_or(&[], Vec::as_slice)
    }

    /// Every task at or below `level`.
    pub fn tasks_up_to(&self, level: usize) -> impl Iterator<Item = &Task> {
        self.levels.iter().take(level).flatten()
    }

    /// A task drawn uniformly among all tasks at or below `level` (clamped to `1..=max_level`).
    pub fn sample(&self, level: usize, rng: &mut impl Rng) -> &Task {
        let level = level.clamp(1, self.max_level());
        let count: usize = self.levels[..level].iter().map(Vec::len).sum();
        let mut i = uniform_below(rng, count);
        for tasks in &self.levels[..level] {
            if i < tasks.len() {
                return &tasks[i];
            }
            i -= tasks.len();
        }
        unreachable!("the index is below the number of tasks")
    }
}

fn permutations(
    len: usize,
    order: &mut Vec<usize>,
    used: &mut [bool],
    emit: &mut impl FnMut(&[usize]),
) {
    if order.len() == len {
        emit(order);
        return;
    }
    for i in 0..used.len() {
        if !used[i] {
            used[i] = true;
            order.push(i);
            permutations(len, order, used, emit);
            order.pop();
            used[i] = false;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PropSet;
    use crate::formula::{NaryOp, UnaryOp, View};
    use crate::progress::Status;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn letters(store: &mut Store, n: usize) -> Vec<Prop> {
        (0..n)
            .map(|i| store.prop(&((b'a' + i as u8) as char).to_string()).unwrap())
            .collect()
    }

    #[test]
    fn names_round_trip_and_bad_names_are_errors() {
        for name in Sampler::LTL2ACTION_DEFAULTS {
            let s: Sampler = name.parse().unwrap();
            assert_eq!(s.to_string(), name);
        }
        for bad in [
            "Eventually_1_5_1",
            "Until_3_1_1_1",
            "Sequence_0_2",
            "Foo_1_2",
            "",
            "Sequence_a_b",
        ] {
            assert!(bad.parse::<Sampler>().is_err(), "{bad}");
        }
    }

    #[test]
    fn samples_are_deterministic_per_seed() {
        for name in Sampler::LTL2ACTION_DEFAULTS {
            let sampler: Sampler = name.parse().unwrap();
            let run = |seed| {
                let mut store = Store::new();
                let props = letters(&mut store, 12);
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                (0..20)
                    .map(|_| {
                        let f = sampler.sample(&mut store, &props, &mut rng).unwrap();
                        store.display(f).to_string()
                    })
                    .collect::<Vec<_>>()
            };
            assert_eq!(run(7), run(7));
            assert_ne!(run(7), run(8));
        }
    }

    #[test]
    fn until_uses_distinct_propositions_and_sequence_never_repeats() {
        let mut store = Store::new();
        let props = letters(&mut store, 12);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let until: Sampler = "Until_1_3_1_2".parse().unwrap();
        for _ in 0..50 {
            let f = until.sample(&mut store, &props, &mut rng).unwrap();
            // Each proposition appears once: tree size = 3 per level-proposition pair + glue.
            let occurrences = count_atoms(&store, f);
            assert_eq!(occurrences, store.props_of(f).len(), "{}", store.display(f));
        }
        let seq: Sampler = "Sequence_2_4".parse().unwrap();
        for _ in 0..50 {
            let f = seq.sample(&mut store, &props, &mut rng).unwrap();
            let mut g = f;
            let mut previous = None;
            loop {
                let View::Unary(UnaryOp::Eventually, inner) = store.view(g) else {
                    panic!("not a chain")
                };
                let (head, rest) = match store.view(inner) {
                    View::Nary(NaryOp::And, [x, y]) => (*x, Some(*y)),
                    _ => (inner, None),
                };
                assert_ne!(Some(head), previous);
                previous = Some(head);
                match rest {
                    Some(r) => g = r,
                    None => break,
                }
            }
        }
        let too_few = until.sample(&mut store, &props[..5], &mut rng).unwrap_err();
        assert!(
            too_few
                .to_string()
                .contains("needs at least 12 propositions, got 5")
        );
    }

    fn count_atoms(store: &Store, f: Formula) -> usize {
        match store.view(f) {
            View::Atom(_) => 1,
            View::True | View::False => 0,
            View::Unary(_, a) => count_atoms(store, a),
            View::Binary(_, a, b) => count_atoms(store, a) + count_atoms(store, b),
            View::Nary(_, ops) => ops.iter().map(|&o| count_atoms(store, o)).sum(),
        }
    }

    /// Progression keeps sampled tasks small: `Eventually` and `Sequence` tasks never grow, and
    /// `Until` tasks at most double (a step that meets an inner target while the outer one is
    /// pending leaves two ways to go on, which no simplification may merge).
    #[test]
    fn sampled_formulas_stay_small_along_random_episodes() {
        let mut store = Store::new();
        let props = letters(&mut store, 12);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for name in Sampler::LTL2ACTION_DEFAULTS {
            let sampler: Sampler = name.parse().unwrap();
            let factor = if name.starts_with("Until") { 2 } else { 1 };
            for _ in 0..300 {
                let f0 = sampler.sample(&mut store, &props, &mut rng).unwrap();
                let mut f = f0;
                for _ in 0..75 {
                    let mut sigma = PropSet::EMPTY;
                    if rng.random::<bool>() {
                        sigma.insert(props[rng.random_range(0..12u32) as usize]);
                    }
                    f = store.progress(f, &sigma);
                    assert!(
                        store.size(f) <= factor * store.size(f0),
                        "{} grew to {}",
                        store.display(f0),
                        store.display(f)
                    );
                    if store.status(f) != Status::Pending {
                        break;
                    }
                }
            }
        }
    }

    #[test]
    fn curriculum_levels() {
        let mut store = Store::new();
        let nav2_props = [
            "reach_bluebox",
            "reach_redbox",
            "check_letter_left_1",
            "check_letter_left_2",
            "check_letter_right_1",
            "check_letter_right_2",
        ];
        let nav2 = Curriculum::new(&mut store, &nav2_props, 6).unwrap();
        let sizes: Vec<_> = (1..=6).map(|l| nav2.tasks(l).len()).collect();
        assert_eq!(sizes, [6, 30, 120, 360, 720, 720]);
        assert!(nav2.tasks(7).is_empty() && nav2.tasks(0).is_empty());
        let t = &nav2.tasks(2)[0];
        assert_eq!(
            store.display(t.formula).to_string(),
            "F(reach_bluebox & F reach_redbox)"
        );
        let arm = Curriculum::new(&mut store, &["a", "b", "c"], 2).unwrap();
        assert_eq!(arm.max_level(), 2);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..100 {
            assert!(nav2.sample(2, &mut rng).symbols.len() <= 2);
        }
        assert_eq!(nav2.tasks_up_to(2).count(), 36);
        assert_eq!(
            Curriculum::new(&mut store, &["a"], 3).unwrap().max_level(),
            1
        );
    }
}
