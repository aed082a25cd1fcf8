//! Number shorthands of settings tables: a bare number stands for the most common form of a
//! tagged setting (a constant schedule, ε-greedy with a constant ε), in TOML files, JSON,
//! Python keywords and on the command line alike, because it is read by serde.

use std::fmt;
use std::marker::PhantomData;

use serde::de::value::MapAccessDeserializer;
use serde::de::{Deserializer, Error, MapAccess, Visitor};

/// A tagged setting that a bare number may stand for.
pub(crate) trait Shorthand: Sized {
    /// What the setting accepts, for error messages.
    const EXPECTING: &'static str;

    /// The setting a number stands for.
    fn from_number(value: f64) -> Self;

    /// The setting from its tagged table (the derived deserialization).
    fn from_table<'de, D: Deserializer<'de>>(table: D) -> Result<Self, D::Error>;
}

/// The visitor that reads a number or a table into `T`.
pub(crate) struct NumberOr<T>(PhantomData<T>);

impl<T> NumberOr<T> {
    pub(crate) fn new() -> Self {
        NumberOr(PhantomData)
    }
}

impl<'de, T: Shorthand> Visitor<'de> for NumberOr<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(T::EXPECTING)
    }

    fn visit_f64<E: Error>(self, value: f64) -> Result<T, E> {
        Ok(T::from_number(value))
    }

    fn visit_i64<E: Error>(self, value: i64) -> Result<T, E> {
        Ok(T::from_number(value as f64))
    }

    fn visit_u64<E: Error>(self, value: u64) -> Result<T, E> {
        Ok(T::from_number(value as f64))
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
        T::from_table(MapAccessDeserializer::new(map))
    }
}

#[cfg(test)]
mod tests {
    use crate::explore::{Counter, Exploration, Schedule};

    #[test]
    fn numbers_stand_for_constant_schedules_and_epsilon_greedy() {
        let alpha: Schedule = toml::from_str::<toml::Table>("alpha = 0.5").unwrap()["alpha"]
            .clone()
            .try_into()
            .unwrap();
        assert_eq!(alpha, Schedule::constant(0.5));
        let integer: Schedule = serde_json::from_str("1").unwrap();
        assert_eq!(integer, Schedule::constant(1.0));
        let tagged: Schedule = serde_json::from_str(
            r#"{"kind": "exponential", "initial": 1.0, "decay": 0.9, "per": "trial"}"#,
        )
        .unwrap();
        assert_eq!(tagged, Schedule::exponential(1.0, 0.9, Counter::Trial));
        let epsilon: Exploration = serde_json::from_str("0.1").unwrap();
        assert_eq!(
            epsilon,
            Exploration::epsilon_greedy(Schedule::constant(0.1))
        );
        // Serialized as the full table, so files written back stay explicit.
        assert_eq!(
            serde_json::to_string(&Schedule::constant(0.5)).unwrap(),
            r#"{"kind":"constant","value":0.5}"#
        );
    }

    #[test]
    fn other_values_name_what_is_accepted() {
        let error = serde_json::from_str::<Schedule>(r#""big""#)
            .unwrap_err()
            .to_string();
        assert!(error.contains("a number (a constant schedule)"), "{error}");
        // The kinds are named, with their fields.
        assert!(
            error.contains("`constant` (with `value`)") && error.contains("`exponential`"),
            "{error}"
        );
        let exploration = serde_json::from_str::<Exploration>("[1]")
            .unwrap_err()
            .to_string();
        assert!(
            exploration.contains("`epsilon-greedy`") && exploration.contains("`boltzmann`"),
            "{exploration}"
        );
        let typo = serde_json::from_str::<Schedule>(r#"{"kind": "constant", "valeu": 1}"#)
            .unwrap_err()
            .to_string();
        assert!(typo.contains("valeu"), "{typo}");
    }
}
