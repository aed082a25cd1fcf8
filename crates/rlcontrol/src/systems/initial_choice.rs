//! [`InitialChoice`]: how the episodes of a vector of environments
//! ([`AnyVectorEnvironment`](super::AnyVectorEnvironment)) start — from the system's own
//! initial-state distribution, its test state, or its preset's evaluation set — chosen by
//! name (`default`, `test`, `evaluation`, the `initial=` keyword of the Python environments),
//! and the [`InitialStates`] each choice stands for.

use std::fmt;
use std::str::FromStr;

use super::ContinuousPreset;
use crate::data::VectorState;
use crate::error::{Error, Result};
use crate::mdp::{FiniteMdp, InitialStates, System};

/// How an episode's first state is chosen.
///
/// ```
/// use rlcontrol::systems::InitialChoice;
/// let test: InitialChoice = "test".parse().unwrap();
/// assert_eq!((test, test.name()), (InitialChoice::Test, "test"));
/// let unknown = "random".parse::<InitialChoice>().unwrap_err();
/// assert_eq!(
///     unknown.to_string(),
///     "initial = \"random\"; expected 'default', 'test' or 'evaluation'"
/// );
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InitialChoice {
    /// The system's own initial-state distribution ([`InitialStates::SystemDefault`]).
    #[default]
    Default,
    /// Always the system's test state ([`System::test_state`]).
    Test,
    /// Uniform over the preset's evaluation set
    /// ([`ContinuousPreset::evaluation_states`]; continuous systems).
    Evaluation,
}

/// A name that is not one of [`InitialChoice`]'s: the error of its [`FromStr`], naming the
/// accepted names. As a library [`Error`] it is an [`Error::Format`] with the same message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("initial = {given:?}; expected 'default', 'test' or 'evaluation'")]
pub struct UnknownInitialChoice {
    /// The name that was given.
    pub given: String,
}

impl From<UnknownInitialChoice> for Error {
    fn from(error: UnknownInitialChoice) -> Self {
        Error::Format(error.to_string())
    }
}

impl FromStr for InitialChoice {
    type Err = UnknownInitialChoice;

    /// `default`, `test` or `evaluation` (exactly, in lower case).
    fn from_str(text: &str) -> std::result::Result<Self, Self::Err> {
        match text {
            "default" => Ok(InitialChoice::Default),
            "test" => Ok(InitialChoice::Test),
            "evaluation" => Ok(InitialChoice::Evaluation),
            other => Err(UnknownInitialChoice {
                given: other.to_string(),
            }),
        }
    }
}

impl fmt::Display for InitialChoice {
    /// Its [`InitialChoice::name`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl InitialChoice {
    /// Its name, the one [`FromStr`] reads: `default`, `test` or `evaluation`.
    pub fn name(self) -> &'static str {
        match self {
            InitialChoice::Default => "default",
            InitialChoice::Test => "test",
            InitialChoice::Evaluation => "evaluation",
        }
    }

    /// The first-state distribution of a continuous-state system (its states are
    /// coordinates) for this choice; `preset` gives the evaluation set, and
    /// [`InitialChoice::Evaluation`] without one is an [`Error::Unsupported`].
    pub fn continuous_states<S: System>(
        self,
        system: &S,
        preset: Option<&ContinuousPreset>,
    ) -> Result<InitialStates<S::State>>
    where
        S::State: VectorState,
    {
        match (self, preset) {
            (InitialChoice::Default, _) => Ok(InitialStates::SystemDefault),
            (InitialChoice::Test, _) => InitialStates::uniform(vec![system.test_state()]),
            (InitialChoice::Evaluation, Some(preset)) => {
                InitialStates::uniform(preset.evaluation_set())
            }
            (InitialChoice::Evaluation, None) => Err(Error::Unsupported(
                "initial = 'evaluation' needs a system with a preset evaluation set".into(),
            )),
        }
    }

    /// The first-state distribution of a finite MDP for this choice;
    /// [`InitialChoice::Evaluation`] is an [`Error::Unsupported`] (a finite MDP has no
    /// evaluation set).
    pub fn finite_states(self, mdp: &FiniteMdp) -> Result<InitialStates<usize>> {
        match self {
            InitialChoice::Default => Ok(InitialStates::SystemDefault),
            InitialChoice::Test => InitialStates::uniform(vec![mdp.test_state()]),
            InitialChoice::Evaluation => Err(Error::Unsupported(
                "initial = 'evaluation' needs a continuous system (finite ones start from their \
                 initial states: 'default')"
                    .into(),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::{DcMotor, cleaning_robot};

    #[test]
    fn names_round_trip_and_unknown_ones_name_the_choices() {
        for choice in [
            InitialChoice::Default,
            InitialChoice::Test,
            InitialChoice::Evaluation,
        ] {
            assert_eq!(choice.name().parse::<InitialChoice>(), Ok(choice));
            assert_eq!(choice.to_string(), choice.name());
        }
        assert_eq!(InitialChoice::default(), InitialChoice::Default);
        let error = "Test".parse::<InitialChoice>().unwrap_err();
        assert_eq!(error.given, "Test");
        let library = Error::from(error);
        assert!(matches!(library, Error::Format(_)));
        assert_eq!(
            library.to_string(),
            "initial = \"Test\"; expected 'default', 'test' or 'evaluation'"
        );
    }

    #[test]
    fn each_choice_gives_its_states() {
        let motor = DcMotor::default();
        let preset = motor.preset();
        assert_eq!(
            InitialChoice::Default.continuous_states(&motor, Some(&preset)),
            Ok(InitialStates::SystemDefault)
        );
        assert_eq!(
            InitialChoice::Test.continuous_states(&motor, None),
            Ok(InitialStates::Uniform(vec![motor.test_state()]))
        );
        assert_eq!(
            InitialChoice::Evaluation.continuous_states(&motor, Some(&preset)),
            Ok(InitialStates::Uniform(preset.evaluation_set()))
        );
        let none = InitialChoice::Evaluation
            .continuous_states(&motor, None)
            .unwrap_err();
        assert_eq!(
            none.to_string(),
            "initial = 'evaluation' needs a system with a preset evaluation set"
        );
        let robot = cleaning_robot();
        assert_eq!(
            InitialChoice::Test.finite_states(&robot),
            Ok(InitialStates::Uniform(vec![robot.test_state()]))
        );
        assert_eq!(
            InitialChoice::Default.finite_states(&robot),
            Ok(InitialStates::SystemDefault)
        );
        let finite = InitialChoice::Evaluation.finite_states(&robot).unwrap_err();
        assert!(matches!(finite, Error::Unsupported(_)));
        assert!(finite.to_string().contains("needs a continuous system"));
    }
}
