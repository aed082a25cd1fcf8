//! Flags as settings of the library's experiments.
//!
//! A command starts from the library's preset of the system and algorithm
//! (`rlcontrol::experiment::presets`), as JSON; each common flag sets the setting of the same
//! name by its path (`--lambda` is `algorithm.lambda`), `--set PATH=VALUE` sets any other, and
//! the result is deserialized into the typed experiment and checked by the library. A flag
//! whose setting the chosen algorithm or approximator does not have "does not apply".

use anyhow::{Result, anyhow, bail};
use rlcontrol::experiment::overrides;
use rlcontrol::explore::{Exploration, Schedule};
use rlcontrol::validate::Settings;
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

/// An experiment being resolved: its settings as JSON.
pub struct Resolved(pub Value);

impl Resolved {
    /// The settings of `experiment` (a preset).
    pub fn new(experiment: &impl Serialize) -> Result<Resolved> {
        Ok(Resolved(serde_json::to_value(experiment)?))
    }

    /// The setting at the dotted `path`, if the experiment has it.
    pub fn get(&self, path: &str) -> Option<&Value> {
        self.0.pointer(&format!("/{}", path.replace('.', "/")))
    }

    /// Whether the experiment has a setting at `path` (a `null` one counts).
    pub fn has(&self, path: &str) -> bool {
        self.get(path).is_some()
    }

    /// Sets the setting at `path`.
    pub fn set(&mut self, path: &str, value: impl Serialize) -> Result<()> {
        overrides::set(&mut self.0, path, serde_json::to_value(value)?)?;
        Ok(())
    }

    /// Sets `path` for `flag` when given; refused when the experiment has no such setting.
    pub fn flag(
        &mut self,
        flag: &str,
        path: &str,
        value: Option<impl Serialize>,
        what: &str,
    ) -> Result<()> {
        let Some(value) = value else {
            return Ok(());
        };
        if !self.has(path) {
            bail!("{flag} does not apply to {what}");
        }
        self.set(path, value)
    }

    /// The first of `paths` that the experiment has, for a flag that means one of them
    /// (`--alpha`: `algorithm.alpha`, or actor-critic's `algorithm.alpha_actor`).
    pub fn first_of<'a>(&self, paths: &[&'a str]) -> Option<&'a str> {
        paths.iter().copied().find(|p| self.has(p))
    }

    /// The schedule at `path`.
    pub fn schedule(&self, path: &str) -> Result<Schedule> {
        let value = self
            .get(path)
            .cloned()
            .ok_or_else(|| anyhow!("no schedule at {path}"))?;
        Ok(serde_json::from_value(value)?)
    }

    /// `--alpha`-like flags: the schedule at `path` from `initial`, decaying by `decay` per
    /// trial when given; refused when there is no schedule there.
    pub fn schedule_flags(
        &mut self,
        (flag, initial): (&str, Option<f64>),
        (decay_flag, decay): (&str, Option<f64>),
        path: Option<&str>,
        what: &str,
    ) -> Result<()> {
        if initial.is_none() && decay.is_none() {
            return Ok(());
        }
        let Some(path) = path else {
            let flag = if initial.is_some() { flag } else { decay_flag };
            bail!("{flag} does not apply to {what}");
        };
        let mut schedule = self.schedule(path)?;
        if let Some(value) = initial {
            schedule = schedule.with_initial(value);
        }
        if let Some(decay) = decay {
            schedule = schedule.decaying(decay);
        }
        self.set(path, schedule)
    }

    /// `--epsilon`, `--epsilon-decay`, `--temperature` and `--random-ties` on
    /// `algorithm.exploration`: ε-greedy from ε (decaying when asked), or Boltzmann with the
    /// temperature τ (decaying by `--epsilon-decay` when asked).
    pub fn exploration_flags(
        &mut self,
        epsilon: Option<f64>,
        epsilon_decay: Option<f64>,
        temperature: Option<f64>,
        random_ties: bool,
        what: &str,
    ) -> Result<()> {
        let path = "algorithm.exploration";
        let given = [
            (epsilon.is_some(), "--epsilon"),
            (epsilon_decay.is_some(), "--epsilon-decay"),
            (temperature.is_some(), "--temperature"),
            (random_ties, "--random-ties"),
        ];
        let Some((_, first)) = given.iter().find(|(set, _)| *set) else {
            return Ok(());
        };
        if !self.has(path) {
            bail!("{first} does not apply to {what}");
        }
        let current: Exploration = serde_json::from_value(self.get(path).cloned().unwrap())?;
        let exploration = match (temperature, current) {
            (Some(tau), _) => {
                let temperature = Schedule::constant(tau);
                Exploration::Boltzmann {
                    temperature: match epsilon_decay {
                        Some(d) => temperature.decaying(d),
                        None => temperature,
                    },
                }
            }
            (
                None,
                Exploration::EpsilonGreedy {
                    epsilon: e,
                    random_ties: ties,
                },
            ) => {
                let mut e = e;
                if let Some(value) = epsilon {
                    e = e.with_initial(value);
                }
                if let Some(d) = epsilon_decay {
                    e = e.decaying(d);
                }
                Exploration::EpsilonGreedy {
                    epsilon: e,
                    random_ties: ties || random_ties,
                }
            }
            (None, Exploration::Greedy { random_ties: ties }) if epsilon.is_none() => {
                Exploration::Greedy {
                    random_ties: ties || random_ties,
                }
            }
            (None, _) => {
                let e = Schedule::constant(epsilon.unwrap_or(0.1));
                Exploration::EpsilonGreedy {
                    epsilon: match epsilon_decay {
                        Some(d) => e.decaying(d),
                        None => e,
                    },
                    random_ties,
                }
            }
        };
        self.set(path, exploration)
    }

    /// Applies every `--set PATH=VALUE`, in order.
    pub fn apply_sets(&mut self, sets: &[String]) -> Result<()> {
        for text in sets {
            let (path, value) = overrides::assignment(text)?;
            overrides::set(&mut self.0, &path, value).map_err(|e| anyhow!("--set {text}: {e}"))?;
        }
        Ok(())
    }

    /// The typed experiment, checked; an error names the setting's path.
    pub fn into_typed<T: DeserializeOwned + Settings>(self) -> Result<T> {
        let typed: T = overrides::deserialize(self.0)?;
        typed.check()?;
        Ok(typed)
    }
}

/// Refuses a number flag that is not finite (NaN, ±inf): settings are numbers of JSON, which
/// has none, so it would not reach the library's own check.
pub fn finite_flags(flags: &[(&str, Option<f64>)]) -> Result<()> {
    match flags
        .iter()
        .find_map(|&(flag, value)| value.filter(|v| !v.is_finite()).map(|v| (flag, v)))
    {
        Some((flag, value)) => bail!(
            "{flag} {}: expected a finite number",
            rlcontrol::validate::number_text(value)
        ),
        None => Ok(()),
    }
}

/// Prints the settings a run would use, as JSON.
pub fn show(experiment: &impl Serialize) -> Result<std::process::ExitCode> {
    println!("{}", serde_json::to_string_pretty(experiment)?);
    Ok(std::process::ExitCode::SUCCESS)
}
