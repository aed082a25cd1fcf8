//! The keywords of an evaluation method inside the flat keywords of `PolicyEvaluation` and
//! `PolicyIteration`: the library nests `{"kind": ..., "tolerance": ..., "max_sweeps": ...}`;
//! Python sees `method='iterative'`, `tolerance=...`, `max_sweeps=...` (or `evaluation=`,
//! `evaluation_tolerance=`), with a tolerance given alongside the exact method refused. With
//! `method='krylov'` the flat `max_sweeps` is the Krylov method's iteration limit.

use rlcontrol::dp::EvaluationMethod;
use serde_json::{Map, Value};

use super::{ordered, serialized};
use crate::settings::{FlatKeyword, SettingsView};

/// The keywords of an evaluation method inside a flat view: the method's name and, for the
/// iterative method, its tolerance and sweep limit (None for the exact method).
struct EvaluationKeys {
    method: &'static str,
    tolerance: &'static str,
    max_sweeps: &'static str,
}

impl EvaluationKeys {
    /// Moves the library's `{"kind": ..., "tolerance": ..., "max_sweeps": ...}` at
    /// `self.method` into the three flat keywords.
    fn flatten(&self, view: &mut Map<String, Value>) {
        let nested = view.remove(self.method).unwrap_or(Value::Null);
        let kind = nested.get("kind").cloned().unwrap_or(Value::Null);
        let tolerance = nested.get("tolerance").cloned().unwrap_or(Value::Null);
        let sweeps = nested
            .get("max_sweeps")
            .or_else(|| nested.get("max_iterations"))
            .cloned()
            .unwrap_or(Value::Null);
        view.insert(self.method.into(), kind);
        view.insert(self.tolerance.into(), tolerance);
        view.insert(self.max_sweeps.into(), sweeps);
    }

    /// The view with `given` applied: a tolerance or sweep limit given with the exact method
    /// is an error; switching to the iterative or the Krylov method restores their defaults.
    fn merge(
        &self,
        mut base: Map<String, Value>,
        mut given: Map<String, Value>,
    ) -> rlcontrol::Result<Map<String, Value>> {
        let method = given
            .get(self.method)
            .or_else(|| base.get(self.method))
            .cloned()
            .unwrap_or(Value::Null);
        let same_method = base.get(self.method) == Some(&method);
        let defaults = |default| match default {
            EvaluationMethod::Iterative {
                tolerance,
                max_sweeps: limit,
            }
            | EvaluationMethod::Krylov {
                tolerance,
                max_iterations: limit,
            } => (Value::from(tolerance), Value::from(limit)),
            EvaluationMethod::Exact => (Value::Null, Value::Null),
        };
        let defaults = match method.as_str() {
            Some("krylov") => defaults(EvaluationMethod::KRYLOV),
            _ => defaults(EvaluationMethod::default()),
        };
        match method.as_str() {
            Some("exact") => {
                for key in [self.tolerance, self.max_sweeps] {
                    if let Some(value) = given.remove(key).filter(|v| !v.is_null()) {
                        return Err(rlcontrol::Error::setting(
                            key,
                            value,
                            &format!(
                                "None with {}='exact' (it applies to 'iterative')",
                                self.method
                            ),
                        ));
                    }
                    base.insert(key.into(), Value::Null);
                }
            }
            Some("iterative" | "krylov") => {
                for (key, default) in [
                    (self.tolerance, &defaults.0),
                    (self.max_sweeps, &defaults.1),
                ] {
                    let value = match given.remove(key) {
                        Some(v) if !v.is_null() => v,
                        _ if same_method && base.get(key).is_some_and(|v| !v.is_null()) => {
                            base[key].clone()
                        }
                        _ => default.clone(),
                    };
                    base.insert(key.into(), value);
                }
            }
            _ => {
                return Err(rlcontrol::Error::setting(
                    self.method,
                    method,
                    "'iterative' or 'exact' or 'krylov'",
                ));
            }
        }
        base.extend(given);
        Ok(base)
    }

    /// The library's nested object from the three flat keywords.
    fn nest(&self, view: &mut Map<String, Value>) {
        let kind = view.remove(self.method).unwrap_or(Value::Null);
        let tolerance = view.remove(self.tolerance).unwrap_or(Value::Null);
        let sweeps = view.remove(self.max_sweeps).unwrap_or(Value::Null);
        let mut nested = Map::new();
        nested.insert("kind".into(), kind.clone());
        match kind.as_str() {
            Some("iterative") => {
                nested.insert("tolerance".into(), tolerance);
                nested.insert("max_sweeps".into(), sweeps);
            }
            // The flat `max_sweeps` is the Krylov method's iteration limit.
            Some("krylov") => {
                nested.insert("tolerance".into(), tolerance);
                nested.insert("max_iterations".into(), sweeps);
            }
            _ => {}
        }
        view.insert(self.method.into(), Value::Object(nested));
    }
}

const EVALUATION_OF_PE: EvaluationKeys = EvaluationKeys {
    method: "method",
    tolerance: "tolerance",
    max_sweeps: "max_sweeps",
};

const EVALUATION_OF_PI: EvaluationKeys = EvaluationKeys {
    method: "evaluation",
    tolerance: "evaluation_tolerance",
    max_sweeps: "max_sweeps",
};

/// The flat keywords of an evaluation method: its name, tolerance and sweep limit.
const fn evaluation_keywords(keys: &EvaluationKeys) -> [FlatKeyword; 3] {
    [
        FlatKeyword {
            key: keys.method,
            kind: "\"iterative\" | \"exact\" | \"krylov\"",
            description: "Sweeps of the policy's Bellman operator (Alg. 3.4/3.5), one sparse LU solve, \
                          or BiCGSTAB on `(I − γ P_h) V = r_h`.",
        },
        FlatKeyword {
            key: keys.tolerance,
            kind: "number | null",
            description: "`ε_PE` (≥ 0) of the iterative method, `ε` on the residual (> 0) of the \
                          Krylov method; None with the exact method.",
        },
        FlatKeyword {
            key: keys.max_sweeps,
            kind: "integer | null",
            description: "Sweep limit of the iterative method, iteration limit of the Krylov \
                          method (≥ 1); None with the exact method.",
        },
    ]
}

const FLAT_OF_PE: [FlatKeyword; 3] = evaluation_keywords(&EVALUATION_OF_PE);
const FLAT_OF_PI: [FlatKeyword; 3] = evaluation_keywords(&EVALUATION_OF_PI);

impl SettingsView for rlcontrol::dp::PolicyEvaluation {
    const NAME: &'static str = "PolicyEvaluation";
    const FLAT: &'static [FlatKeyword] = &FLAT_OF_PE;

    fn view(&self) -> Map<String, Value> {
        let mut view = serialized(self);
        EVALUATION_OF_PE.flatten(&mut view);
        ordered(view, &["method", "tolerance", "max_sweeps", "parallelism"])
    }

    fn merge(
        base: Map<String, Value>,
        given: Map<String, Value>,
    ) -> rlcontrol::Result<Map<String, Value>> {
        EVALUATION_OF_PE.merge(base, given)
    }

    fn unview(mut view: Map<String, Value>) -> rlcontrol::Result<Map<String, Value>> {
        EVALUATION_OF_PE.nest(&mut view);
        Ok(view)
    }
}

impl SettingsView for rlcontrol::dp::PolicyIteration {
    const NAME: &'static str = "PolicyIteration";
    const FLAT: &'static [FlatKeyword] = &FLAT_OF_PI;

    fn view(&self) -> Map<String, Value> {
        let mut view = serialized(self);
        EVALUATION_OF_PI.flatten(&mut view);
        ordered(
            view,
            &[
                "evaluation",
                "evaluation_tolerance",
                "max_sweeps",
                "max_iterations",
                "initial_policy",
                "tie_tolerance",
                "warm_start",
                "record_q",
                "parallelism",
            ],
        )
    }

    fn merge(
        base: Map<String, Value>,
        given: Map<String, Value>,
    ) -> rlcontrol::Result<Map<String, Value>> {
        EVALUATION_OF_PI.merge(base, given)
    }

    fn unview(mut view: Map<String, Value>) -> rlcontrol::Result<Map<String, Value>> {
        EVALUATION_OF_PI.nest(&mut view);
        Ok(view)
    }
}
