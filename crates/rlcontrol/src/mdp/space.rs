//! State and action spaces: finite sets of indices and axis-aligned boxes of reals.

use serde::Serialize;

/// A state or action space.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Space {
    /// The finite set `{0, …, n−1}`.
    Discrete {
        /// Number of elements.
        n: usize,
    },
    /// The box `[low_1, high_1] × … × [low_D, high_D]`.
    Box(BoxSpace),
}

impl Space {
    /// Number of elements of a discrete space, `None` for a box.
    pub fn len(&self) -> Option<usize> {
        match self {
            Space::Discrete { n } => Some(*n),
            Space::Box(_) => None,
        }
    }

    /// Whether the space is a discrete space with no element.
    pub fn is_empty(&self) -> bool {
        self.len() == Some(0)
    }

    /// Dimension: 1 for a discrete space (one index), D for a box.
    pub fn dimension(&self) -> usize {
        match self {
            Space::Discrete { .. } => 1,
            Space::Box(b) => b.dimension(),
        }
    }
}

/// An axis-aligned box `[low_i, high_i]` in `R^D`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoxSpace {
    /// Lower bounds, one per dimension.
    pub low: Vec<f64>,
    /// Upper bounds, one per dimension.
    pub high: Vec<f64>,
}

impl BoxSpace {
    /// The box with the given bounds.
    ///
    /// ```
    /// let b = rlcontrol::mdp::BoxSpace::new(vec![-1.0, 0.0], vec![1.0, 2.0]);
    /// assert!(b.contains(&[0.5, 2.0]));
    /// assert_eq!(b.clamp(&[3.0, -1.0]), vec![1.0, 0.0]);
    /// ```
    pub fn new(low: Vec<f64>, high: Vec<f64>) -> Self {
        debug_assert_eq!(low.len(), high.len());
        BoxSpace { low, high }
    }

    /// Number of dimensions.
    pub fn dimension(&self) -> usize {
        self.low.len()
    }

    /// Whether `x` lies inside the box (bounds included).
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.dimension()
            && x.iter()
                .zip(self.low.iter().zip(&self.high))
                .all(|(v, (lo, hi))| *lo <= *v && *v <= *hi)
    }

    /// `x` with every coordinate clamped to the box.
    pub fn clamp(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.low.iter().zip(&self.high))
            .map(|(v, (lo, hi))| v.clamp(*lo, *hi))
            .collect()
    }
}
