//! Action and observation spaces described as data, in the gymnasium style, and the actions
//! themselves.

use serde::{Deserialize, Serialize};

use crate::EnvError;

/// The element type of a [`Space::Box`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DType {
    /// Unsigned bytes (camera images).
    U8,
    /// 32-bit floats (feature vectors, continuous actions).
    F32,
}

/// A space of actions or observations (gymnasium's `Discrete` and `Box`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum Space {
    /// The integers `0..n`.
    Discrete {
        /// How many actions there are.
        n: u32,
    },
    /// A tensor of `shape` whose every element lies in `[low, high]`.
    Box {
        /// The least value of every element.
        low: f32,
        /// The greatest value of every element.
        high: f32,
        /// The tensor's shape, outermost first (`[60, 80, 3]` for an image).
        shape: Vec<usize>,
        /// The element type.
        dtype: DType,
    },
}

impl Space {
    /// How many scalars one element of the space holds (1 for a discrete space).
    pub fn len(&self) -> usize {
        match self {
            Space::Discrete { .. } => 1,
            Space::Box { shape, .. } => shape.iter().product(),
        }
    }

    /// Whether the space holds no scalars (never true for the spaces siams builds).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Checks that `action` belongs to this space: the right kind, in range, finite.
    pub fn check(&self, action: &Action) -> Result<(), EnvError> {
        let fits = match (self, action) {
            (Space::Discrete { n }, Action::Discrete(a)) => a < n,
            (
                Space::Box {
                    low, high, shape, ..
                },
                Action::Continuous(v),
            ) => {
                shape.iter().product::<usize>() == v.len()
                    && v.iter().all(|x| x.is_finite() && *x >= *low && *x <= *high)
            }
            _ => false,
        };
        if fits {
            Ok(())
        } else {
            Err(EnvError::InvalidAction {
                action: action.to_string(),
                space: self.to_string(),
            })
        }
    }

    /// `action` moved into the space: continuous components clamped to `[low, high]` (NaN
    /// becomes 0), a discrete action reduced modulo `n`. The wrapper a policy with an unbounded
    /// Gaussian head uses before stepping, as gymnasium's `ClipAction`.
    pub fn clip(&self, action: &Action) -> Action {
        match (self, action) {
            (Space::Discrete { n }, Action::Discrete(a)) => Action::Discrete(a % (*n).max(1)),
            (Space::Box { low, high, .. }, Action::Continuous(v)) => {
                Action::Continuous(v.map(|x| {
                    if x.is_nan() {
                        0.0
                    } else {
                        x.clamp(*low, *high)
                    }
                }))
            }
            _ => *action,
        }
    }
}

impl std::fmt::Display for Space {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Space::Discrete { n } => write!(f, "Discrete({n})"),
            Space::Box {
                low,
                high,
                shape,
                dtype,
            } => write!(f, "Box({low}, {high}, {shape:?}, {dtype:?})"),
        }
    }
}

/// One action: an index for the navigation room, a 3-DoF displacement for the arm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Action {
    /// An index into a discrete action space.
    Discrete(u32),
    /// A continuous action: the arm's end-effector displacement, each component in `[-1, 1]`.
    Continuous([f32; 3]),
}

impl std::fmt::Display for Action {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Action::Discrete(a) => write!(f, "{a}"),
            Action::Continuous([x, y, z]) => write!(f, "[{x}, {y}, {z}]"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm_space() -> Space {
        Space::Box {
            low: -1.0,
            high: 1.0,
            shape: vec![3],
            dtype: DType::F32,
        }
    }

    #[test]
    fn discrete_actions_outside_the_space_are_rejected() {
        let space = Space::Discrete { n: 3 };
        assert!(space.check(&Action::Discrete(2)).is_ok());
        let err = space.check(&Action::Discrete(3)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "action 3 is not in the action space Discrete(3)"
        );
        assert!(space.check(&Action::Continuous([0.0; 3])).is_err());
    }

    #[test]
    fn continuous_actions_must_be_finite_and_in_range() {
        let space = arm_space();
        assert!(space.check(&Action::Continuous([1.0, -1.0, 0.0])).is_ok());
        assert!(space.check(&Action::Continuous([1.5, 0.0, 0.0])).is_err());
        assert!(
            space
                .check(&Action::Continuous([f32::NAN, 0.0, 0.0]))
                .is_err()
        );
        assert!(space.check(&Action::Discrete(0)).is_err());
    }

    #[test]
    fn clip_moves_actions_into_the_space() {
        let space = arm_space();
        let clipped = space.clip(&Action::Continuous([2.0, f32::NAN, -3.0]));
        assert_eq!(clipped, Action::Continuous([1.0, 0.0, -1.0]));
        assert!(space.check(&clipped).is_ok());
        assert_eq!(
            Space::Discrete { n: 3 }.clip(&Action::Discrete(4)),
            Action::Discrete(1)
        );
    }

    #[test]
    fn spaces_serialise_as_tagged_objects() {
        let json = serde_json::to_string(&arm_space()).unwrap();
        assert_eq!(
            json,
            r#"{"type":"box","low":-1.0,"high":1.0,"shape":[3],"dtype":"f32"}"#
        );
    }
}
