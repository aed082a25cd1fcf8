//! Continuous action values as coordinates: the [`ActionValue`] trait of a system's action
//! type (`f64` for a motor voltage, `[f64; 2]` for the two torques of a robot arm) and
//! [`ActionList`], the discrete actions a front end (an experiment file, a command line, a
//! Python call) chooses for it.

use std::borrow::Cow;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::{Error, Result};
use crate::validate::number_text;

/// A continuous action stored as reals: what [`DiscreteActions`](super::DiscreteActions) and
/// the front ends need from a system's action type.
pub trait ActionValue: Clone + std::fmt::Debug + Send + Sync + PartialEq {
    /// Number of coordinates (1 for a scalar input).
    const DIMENSION: usize;
    /// The coordinates.
    fn coordinates(&self) -> &[f64];
    /// The action with these coordinates (`c.len()` equals [`ActionValue::DIMENSION`]).
    fn from_coordinates(c: &[f64]) -> Self;
    /// The action with every coordinate `u` (the scalar `u` itself for a one-input system).
    fn from_scalar(u: f64) -> Self;
    /// The actions whose coordinates `c` holds, action by action (`c.len()` a multiple of
    /// [`ActionValue::DIMENSION`]): the slice itself for scalar actions, so that a batch of
    /// voltages steps copies without a copy of its own, and new values otherwise.
    fn slice_from_coordinates(c: &[f64]) -> Cow<'_, [Self]> {
        Cow::Owned(
            c.chunks_exact(Self::DIMENSION)
                .map(Self::from_coordinates)
                .collect(),
        )
    }
}

impl ActionValue for f64 {
    const DIMENSION: usize = 1;

    fn coordinates(&self) -> &[f64] {
        std::slice::from_ref(self)
    }

    fn from_coordinates(c: &[f64]) -> Self {
        c[0]
    }

    fn from_scalar(u: f64) -> Self {
        u
    }

    fn slice_from_coordinates(c: &[f64]) -> Cow<'_, [Self]> {
        Cow::Borrowed(c)
    }
}

impl<const D: usize> ActionValue for [f64; D] {
    const DIMENSION: usize = D;

    fn coordinates(&self) -> &[f64] {
        self
    }

    fn from_coordinates(c: &[f64]) -> Self {
        let mut action = [0.0; D];
        action.copy_from_slice(c);
        action
    }

    fn from_scalar(u: f64) -> Self {
        [u; D]
    }
}

/// A list of discrete actions, each with the same number of coordinates: `[-10, 0, 10]` for
/// a motor's voltages, `[[-1.5, -1], [0, 0], [1.5, 1]]` for an arm's torque pairs. In files
/// a scalar list is written as numbers and a vector list as lists of numbers.
///
/// ```
/// use rlcontrol::mdp::ActionList;
/// let voltages: ActionList = serde_json::from_str("[-10, 0, 10]").unwrap();
/// assert_eq!((voltages.len(), voltages.dimension()), (3, 1));
/// assert_eq!(voltages.as_scalars(), Some(&[-10.0, 0.0, 10.0][..]));
/// let torques: ActionList = serde_json::from_str("[[-1.5, -1], [1.5, 1]]").unwrap();
/// assert_eq!(torques.get(1), [1.5, 1.0]);
/// assert_eq!(torques.to_string(), "[(-1.5, -1), (1.5, 1)]");
/// assert!(serde_json::from_str::<ActionList>("[[1, 2], [3]]").is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ActionList {
    dimension: usize,
    values: Vec<f64>,
}

impl ActionList {
    /// Scalar actions (dimension 1).
    pub fn scalars(values: Vec<f64>) -> Self {
        ActionList {
            dimension: 1,
            values,
        }
    }

    /// Actions of `dimension` coordinates each, from their coordinates in a row; an error
    /// when the actions differ in length or have none.
    pub fn vectors(actions: &[Vec<f64>]) -> Result<Self> {
        let dimension = actions.first().map_or(1, Vec::len);
        if dimension == 0 || actions.iter().any(|a| a.len() != dimension) {
            return Err(Error::setting(
                "actions",
                format!("{actions:?}"),
                "actions with the same number (at least 1) of coordinates",
            ));
        }
        Ok(ActionList {
            dimension,
            values: actions.concat(),
        })
    }

    /// The actions of a system's action type.
    pub fn of<A: ActionValue>(actions: &[A]) -> Self {
        ActionList {
            dimension: A::DIMENSION,
            values: actions
                .iter()
                .flat_map(|a| a.coordinates().iter().copied())
                .collect(),
        }
    }

    /// Number of actions.
    pub fn len(&self) -> usize {
        self.values.len() / self.dimension.max(1)
    }

    /// Whether there are no actions.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Coordinates per action.
    pub fn dimension(&self) -> usize {
        self.dimension.max(1)
    }

    /// The coordinates of action `j`.
    pub fn get(&self, j: usize) -> &[f64] {
        let d = self.dimension();
        &self.values[j * d..(j + 1) * d]
    }

    /// The actions in order, as coordinates.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = &[f64]> + '_ {
        self.values.chunks(self.dimension())
    }

    /// Every coordinate of every action, action by action.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The actions as numbers, when they are scalars.
    pub fn as_scalars(&self) -> Option<&[f64]> {
        (self.dimension() == 1).then_some(&self.values[..])
    }

    /// The actions as values of type `A`; an error naming both dimensions when `A` has
    /// another number of coordinates.
    pub fn to_values<A: ActionValue>(&self) -> Result<Vec<A>> {
        if self.dimension() != A::DIMENSION {
            return Err(Error::setting(
                "actions",
                self.to_string(),
                &format!(
                    "actions of {} coordinate{}, one per input of the system",
                    A::DIMENSION,
                    if A::DIMENSION == 1 { "" } else { "s" }
                ),
            ));
        }
        Ok(self.iter().map(A::from_coordinates).collect())
    }

    /// Checks that there is at least one action and that every coordinate is finite.
    pub fn check(&self) -> Result<()> {
        if self.is_empty() || self.values.iter().any(|a| !a.is_finite()) {
            return Err(Error::setting(
                "actions",
                self.to_string(),
                "finite action values, at least one",
            ));
        }
        Ok(())
    }

    /// The label of input `i` of actions of `inputs` coordinates, for plots: `u`, or `u1`,
    /// `u2`, ... when there are several.
    pub fn input_label(i: usize, inputs: usize) -> String {
        if inputs <= 1 {
            "u".into()
        } else {
            format!("u{}", i + 1)
        }
    }

    /// The absolute value of the largest coordinate (0 with no actions).
    pub fn largest_magnitude(&self) -> f64 {
        self.values.iter().fold(0.0f64, |m, a| m.max(a.abs()))
    }
}

impl std::fmt::Display for ActionList {
    /// `[-10, 0, 10]`, or `[(-1.5, -1), (1.5, 1)]` for vector actions.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let items: Vec<String> = self
            .iter()
            .map(|a| {
                let texts: Vec<String> = a.iter().map(|&v| number_text(v)).collect();
                if self.dimension() == 1 {
                    texts.join(", ")
                } else {
                    format!("({})", texts.join(", "))
                }
            })
            .collect();
        write!(f, "[{}]", items.join(", "))
    }
}

impl From<Vec<f64>> for ActionList {
    fn from(values: Vec<f64>) -> Self {
        ActionList::scalars(values)
    }
}

impl Serialize for ActionList {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        if self.dimension() == 1 {
            self.values.serialize(serializer)
        } else {
            let rows: Vec<&[f64]> = self.iter().collect();
            rows.serialize(serializer)
        }
    }
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Entry {
    Scalar(f64),
    Vector(Vec<f64>),
}

impl<'de> Deserialize<'de> for ActionList {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        let entries = Vec::<Entry>::deserialize(deserializer)?;
        let scalar = entries.iter().all(|e| matches!(e, Entry::Scalar(_)));
        let rows: Vec<Vec<f64>> = entries
            .into_iter()
            .map(|e| match e {
                Entry::Scalar(v) => vec![v],
                Entry::Vector(v) => v,
            })
            .collect();
        if scalar {
            return Ok(ActionList::scalars(rows.concat()));
        }
        ActionList::vectors(&rows).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_converts() {
        let torques = ActionList::vectors(&[vec![-1.5, -1.0], vec![0.0, 0.0]]).unwrap();
        let text = serde_json::to_string(&torques).unwrap();
        assert_eq!(text, "[[-1.5,-1.0],[0.0,0.0]]");
        assert_eq!(serde_json::from_str::<ActionList>(&text).unwrap(), torques);
        assert_eq!(
            torques.to_values::<[f64; 2]>().unwrap(),
            [[-1.5, -1.0], [0.0, 0.0]]
        );
        let wrong = torques.to_values::<f64>().unwrap_err().to_string();
        assert!(wrong.contains("actions of 1 coordinate,"), "{wrong}");
        assert_eq!(ActionList::of(&[[1.0, 2.0]]).get(0), [1.0, 2.0]);
        let flat = [1.0, 2.0, 3.0, 4.0];
        assert!(matches!(f64::slice_from_coordinates(&flat), Cow::Borrowed(s) if s == flat));
        assert_eq!(
            *<[f64; 2]>::slice_from_coordinates(&flat),
            [[1.0, 2.0], [3.0, 4.0]]
        );
        let scalars = ActionList::scalars(vec![-10.0, 10.0]);
        assert_eq!(serde_json::to_string(&scalars).unwrap(), "[-10.0,10.0]");
        assert_eq!(scalars.largest_magnitude(), 10.0);
        assert!(ActionList::scalars(vec![]).check().is_err());
        assert!(ActionList::scalars(vec![f64::NAN]).check().is_err());
        assert!(ActionList::vectors(&[vec![]]).is_err());
    }
}
