//! `settings_schema(name)`: the keywords of every settings class (name, default, type,
//! description, choices) from the library's schema of its struct, which the Python layer
//! turns into signatures, docstrings and type stubs (see [`crate::settings`]).

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::to_py;
use crate::settings::{Keyword, SettingsView, to_python};

/// Every settings class by name with its keywords.
fn every_class() -> Vec<(&'static str, Vec<Keyword>)> {
    macro_rules! classes {
        ($($inner:ty),* $(,)?) => {
            vec![$((<$inner as SettingsView>::NAME, <$inner as SettingsView>::keywords())),*]
        };
    }
    classes![
        rlcontrol::dp::QIteration,
        rlcontrol::dp::PolicyEvaluation,
        rlcontrol::dp::PolicyIteration,
        rlcontrol::dp::PolicySearch,
        rlcontrol::dp::ValueIteration,
        rlcontrol::dp::RelativeValueIteration,
        rlcontrol::dp::ModifiedPolicyIteration,
        rlcontrol::dp::FiniteHorizon,
        rlcontrol::dp::OptimisticPlanning,
        rlcontrol::dp::StochasticPlanning,
        rlcontrol::td::QLearning,
        rlcontrol::td::Sarsa,
        rlcontrol::td::ExpectedSarsa,
        rlcontrol::td::QLambda,
        rlcontrol::td::SarsaLambda,
        rlcontrol::td::ExperienceReplay,
        rlcontrol::td::DynaQ,
        rlcontrol::mc::McPolicyIteration,
        rlcontrol::mc::OptimisticMc,
        rlcontrol::online::OnlineLspi,
        rlcontrol::td::ApproxDyna,
        rlcontrol::online::ActorCritic,
        rlcontrol::offline::FittedQIteration,
        rlcontrol::offline::Lspi,
        rlcontrol::offline::ApproximatePolicyIteration,
        rlcontrol::offline::FittedPolicyEvaluation,
        rlcontrol::offline::LstdQSettings,
        rlcontrol::offline::CrossEntropyPolicySearch,
        rlcontrol::offline::FuzzyQIteration,
    ]
}

/// A keyword as a dict: `name`, `default`, `type`, `description`, `choices` (pairs of a name
/// and its meaning).
fn keyword_dict<'py>(py: Python<'py>, keyword: &Keyword) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    dict.set_item("name", &keyword.name)?;
    dict.set_item("default", to_python(py, &keyword.default)?)?;
    dict.set_item("type", &keyword.kind)?;
    dict.set_item("description", &keyword.description)?;
    dict.set_item("choices", keyword.choices.clone())?;
    Ok(dict)
}

/// The keywords of the settings class `name` (`"QIteration"`, `"QLearning"`, ...) in the order
/// of its constructor, each a dict with its `name`, `default` (what `to_dict()` of the default
/// settings holds), `type` (the library's type in short: `number`, `integer`, `boolean`,
/// `"name" | "other"`, `[T]`, `T | null`, or a structured type such as `Schedule`),
/// `description` (the library field's doc comment) and `choices`; without a name, a dict of
/// every settings class's keywords.
#[pyfunction]
#[pyo3(signature = (name=None))]
pub(crate) fn settings_schema(py: Python<'_>, name: Option<&str>) -> PyResult<Py<PyAny>> {
    let classes = every_class();
    let listed = |keywords: &[Keyword]| -> PyResult<Bound<'_, PyList>> {
        let list = PyList::empty(py);
        for keyword in keywords {
            list.append(keyword_dict(py, keyword)?)?;
        }
        Ok(list)
    };
    match name {
        Some(name) => match classes.iter().find(|(class, _)| *class == name) {
            Some((_, keywords)) => Ok(listed(keywords)?.into_any().unbind()),
            None => {
                let known: Vec<&str> = classes.iter().map(|(class, _)| *class).collect();
                Err(to_py(
                    py,
                    rlcontrol::Error::UnknownName {
                        kind: "settings class".into(),
                        name: name.to_string(),
                        known: known.join(", "),
                    },
                ))
            }
        },
        None => {
            let all = PyDict::new(py);
            for (class, keywords) in &classes {
                all.set_item(class, listed(keywords)?)?;
            }
            Ok(all.into_any().unbind())
        }
    }
}
