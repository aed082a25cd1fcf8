//! The catalog of built-in systems and the `name:key=value,...` syntax that selects one.
//!
//! `forest:states=100000,p=0.1` is the forest problem with 100000 states and fire probability
//! 0.1, every other parameter at its default. [`SYSTEMS`] lists each system with its
//! parameters and defaults (what `rlcontrol list` prints); [`build_system`] parses a
//! specification and builds the system.

use std::collections::BTreeMap;

use crate::error::{Error, Result};
use crate::mdp::FiniteMdp;

use super::{
    Acrobot, CarOnHill, CartPole, CartPoleIntegrator, ContinuousSystem, DYNA_MAZE, DcMotor,
    DoubleIntegrator, Gridworld, MountainCar, Pendulum, RobotArm, cleaning_robot, forest,
    random_mdp, stochastic_cleaning_robot_with,
};

/// A parameter of a built-in system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Parameter {
    /// Its key in `name:key=value`.
    pub name: &'static str,
    /// Its default, written as it would be given.
    pub default: &'static str,
    /// What it sets.
    pub description: &'static str,
}

/// Whether a system has finitely many states (solvable by exact DP) or a continuous state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SystemKind {
    /// A finite MDP.
    Finite,
    /// A continuous-state system.
    Continuous,
}

/// A built-in system: its name, a one-line summary and its parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SystemInfo {
    /// Its name on the command line.
    pub name: &'static str,
    /// One line on what it is.
    pub summary: &'static str,
    /// Finite or continuous.
    pub kind: SystemKind,
    /// Its parameters with defaults.
    pub parameters: &'static [Parameter],
}

const fn p(name: &'static str, default: &'static str, description: &'static str) -> Parameter {
    Parameter {
        name,
        default,
        description,
    }
}

/// Every built-in system.
pub const SYSTEMS: &[SystemInfo] = &[
    SystemInfo {
        name: "cleaning-robot",
        summary: "deterministic cleaning robot: 6 states, actions -1/+1, terminal 0 and 5",
        kind: SystemKind::Finite,
        parameters: &[p("gamma", "0.5", "discount factor")],
    },
    SystemInfo {
        name: "stochastic-cleaning-robot",
        summary: "cleaning robot whose moves succeed with 0.8, stay with 0.15, reverse with 0.05",
        kind: SystemKind::Finite,
        parameters: &[
            p("gamma", "0.5", "discount factor"),
            p(
                "success",
                "0.8",
                "probability that the intended move happens",
            ),
            p("stay", "0.15", "probability of staying (the rest reverses)"),
        ],
    },
    SystemInfo {
        name: "gridworld",
        summary: "maze from a text map (S start, G goal, # wall, . free); actions up/down/right/left",
        kind: SystemKind::Finite,
        parameters: &[
            p(
                "map",
                "dyna-maze",
                "map file, or dyna-maze for the built-in 9x6 maze",
            ),
            p(
                "size",
                "0",
                "if not 0: an open size x size room instead of the map",
            ),
            p("reward", "1", "reward on reaching a goal"),
            p("gamma", "0.95", "discount factor"),
        ],
    },
    SystemInfo {
        name: "forest",
        summary: "MDPToolbox's forest management: wait/cut, fire burns the forest",
        kind: SystemKind::Finite,
        parameters: &[
            p("states", "3", "number of age classes S"),
            p("r1", "4", "reward of waiting in the oldest state"),
            p("r2", "2", "reward of cutting in the oldest state"),
            p("p", "0.1", "fire probability"),
            p("gamma", "0.9", "discount factor"),
        ],
    },
    SystemInfo {
        name: "random",
        summary: "random sparse MDP: uniform successors, random probabilities, rewards in [0,1)",
        kind: SystemKind::Finite,
        parameters: &[
            p("states", "1000", "number of states"),
            p("actions", "4", "number of actions"),
            p(
                "successors",
                "8",
                "distinct next states per state-action pair",
            ),
            p("seed", "0", "seed of the generator"),
            p("gamma", "0.95", "discount factor"),
        ],
    },
    SystemInfo {
        name: "dc-motor",
        summary: "DC motor, Ts = 5 ms, state (angle, velocity), voltage in [-10, 10]",
        kind: SystemKind::Continuous,
        parameters: &[
            p("gamma", "0.95", "discount factor"),
            p(
                "model",
                "rounded",
                "rounded (the literature's A, B) or exact (zero-order hold)",
            ),
        ],
    },
    SystemInfo {
        name: "pendulum",
        summary: "inverted-pendulum swing-up, Ts = 5 ms, RK4, voltage in [-3, 3]",
        kind: SystemKind::Continuous,
        parameters: &[
            p("gamma", "0.98", "discount factor"),
            p("substeps", "1", "RK4 steps per sampling period"),
        ],
    },
    SystemInfo {
        name: "car-on-hill",
        summary: "car on the hill (Ernst et al. 2005), Ts = 0.1 s, force -4/+4, +1 at the top, -1 lost",
        kind: SystemKind::Continuous,
        parameters: &[
            p("gamma", "0.95", "discount factor"),
            p(
                "substeps",
                "100",
                "Euler steps per sampling period (100: steps of 1 ms)",
            ),
        ],
    },
    SystemInfo {
        name: "mountain-car",
        summary: "Gymnasium's MountainCar: push -1/0/+1, goal p >= 0.5, reward -1 per step",
        kind: SystemKind::Continuous,
        parameters: &[p("gamma", "0.99", "discount factor (Gymnasium has none)")],
    },
    SystemInfo {
        name: "cart-pole",
        summary: "Gymnasium's CartPole: force -10/+10 N, tau 0.02 s, fails at |theta| > 12 deg or |x| > 2.4",
        kind: SystemKind::Continuous,
        parameters: &[
            p("gamma", "0.99", "discount factor (Gymnasium has none)"),
            p(
                "integrator",
                "euler",
                "euler or semi-implicit (Gymnasium's kinematics_integrator)",
            ),
        ],
    },
    SystemInfo {
        name: "acrobot",
        summary: "Gymnasium's Acrobot: torque -1/0/+1, dt 0.2 s RK4, goal -cos(t1) - cos(t1 + t2) > 1",
        kind: SystemKind::Continuous,
        parameters: &[p("gamma", "0.99", "discount factor (Gymnasium has none)")],
    },
    SystemInfo {
        name: "double-integrator",
        summary: "double integrator p'' = u, Ts = 0.1 s zero-order hold, u in [-1, 1], reward -(p^2 + v^2)",
        kind: SystemKind::Continuous,
        parameters: &[p("gamma", "0.95", "discount factor")],
    },
    SystemInfo {
        name: "robot-arm",
        summary: "the book's two-link arm, horizontal: torques (t1, t2) in [-1.5, 1.5] x [-1, 1] N m, Ts = 0.05 s, rest at 0",
        kind: SystemKind::Continuous,
        parameters: &[
            p("gamma", "0.98", "discount factor"),
            p(
                "gravity",
                "0",
                "gravity in m/s^2 (0: horizontal plane; 9.81: vertical, angle 0 up)",
            ),
            p("substeps", "5", "RK4 steps per sampling period"),
        ],
    },
];

/// A built system, ready for the solvers that fit its kind.
#[derive(Debug, Clone)]
pub enum BuiltSystem {
    /// A finite MDP (name of the built-in system, the model).
    Finite(String, FiniteMdp),
    /// A continuous-state system.
    Continuous(ContinuousSystem),
}

impl BuiltSystem {
    /// The defaults of a continuous system (`None` for a finite MDP).
    pub fn preset(&self) -> Option<super::ContinuousPreset> {
        match self {
            BuiltSystem::Finite(..) => None,
            BuiltSystem::Continuous(system) => Some(system.preset()),
        }
    }

    /// The continuous system, or an error saying that `what` needs one.
    pub fn into_continuous(self, what: &str) -> Result<ContinuousSystem> {
        match self {
            BuiltSystem::Continuous(system) => Ok(system),
            BuiltSystem::Finite(name, _) => Err(Error::Unsupported(format!(
                "{name} is a finite MDP; {what} works on continuous systems ({}); use solve for finite MDPs",
                continuous_names()
            ))),
        }
    }

    /// The finite MDP, or an error saying that `what` needs one.
    pub fn into_finite(self, what: &str) -> Result<FiniteMdp> {
        match self {
            BuiltSystem::Finite(_, mdp) => Ok(mdp),
            BuiltSystem::Continuous(system) => Err(continuous(system.name(), what)),
        }
    }
}

fn continuous(name: &str, what: &str) -> Error {
    Error::Unsupported(format!(
        "{name} has a continuous state; {what} needs a finite MDP (a built-in finite system or a .npz/.json file)"
    ))
}

/// The names of the continuous systems of the catalog, comma-separated.
pub fn continuous_names() -> String {
    SYSTEMS
        .iter()
        .filter(|s| s.kind == SystemKind::Continuous)
        .map(|s| s.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The catalog entry of `name`.
pub fn system_info(name: &str) -> Result<&'static SystemInfo> {
    SYSTEMS
        .iter()
        .find(|s| s.name == name)
        .ok_or_else(|| Error::UnknownName {
            kind: "system".into(),
            name: name.into(),
            known: SYSTEMS
                .iter()
                .map(|s| s.name)
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// Parameter values of one specification, defaults filled in.
struct Values {
    system: &'static str,
    values: BTreeMap<&'static str, String>,
}

impl Values {
    fn text(&self, key: &str) -> &str {
        &self.values[key]
    }

    fn number(&self, key: &str) -> Result<f64> {
        let text = self.text(key);
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                Error::setting(&format!("{}: {key}", self.system), text, "a finite number")
            })
    }

    fn count(&self, key: &str) -> Result<usize> {
        let text = self.text(key);
        text.parse::<usize>().map_err(|_| {
            Error::setting(
                &format!("{}: {key}", self.system),
                text,
                "a non-negative integer",
            )
        })
    }

    /// A count in `[minimum, maximum]` (a loop count, bounded so that a step ends).
    fn count_in(&self, key: &str, minimum: usize, maximum: usize) -> Result<usize> {
        let count = self.count(key)?;
        if !(minimum..=maximum).contains(&count) {
            return Err(Error::setting(
                &format!("{}: {key}", self.system),
                count,
                &format!("an integer in [{minimum}, {maximum}]"),
            ));
        }
        Ok(count)
    }
}

/// The most integration steps per sampling period (`substeps`): far finer than any system
/// needs, and one step of the system stays well under a second.
const MAX_SUBSTEPS: usize = 10_000;

/// Splits `name:key=value,...` and checks every key against the catalog.
fn parse(spec: &str) -> Result<Values> {
    let (name, rest) = match spec.split_once(':') {
        Some((name, rest)) => (name.trim(), rest),
        None => (spec.trim(), ""),
    };
    let info = system_info(name)?;
    let mut values: BTreeMap<&'static str, String> = info
        .parameters
        .iter()
        .map(|p| (p.name, p.default.to_string()))
        .collect();
    let mut given: Vec<&'static str> = Vec::new();
    for item in rest.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (key, value) = item.split_once('=').ok_or_else(|| {
            Error::Format(format!("'{item}' in '{spec}' is not of the form key=value"))
        })?;
        let key = key.trim();
        let parameter = info
            .parameters
            .iter()
            .find(|p| p.name == key)
            .ok_or_else(|| Error::UnknownName {
                kind: format!("parameter of {name}"),
                name: key.into(),
                known: info
                    .parameters
                    .iter()
                    .map(|p| p.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        if given.contains(&parameter.name) {
            return Err(Error::Format(format!(
                "'{spec}' gives {key} twice; give each parameter once"
            )));
        }
        given.push(parameter.name);
        values.insert(parameter.name, value.trim().to_string());
    }
    Ok(Values {
        system: info.name,
        values,
    })
}

/// The map of a `gridworld` specification, `None` for any other system: its size and walls
/// for drawing the maze (the MDP knows only the free cells).
///
/// ```
/// let world = rlcontrol::systems::gridworld_map("gridworld:size=4").unwrap().unwrap();
/// assert_eq!((world.height(), world.width()), (4, 4));
/// assert!(rlcontrol::systems::gridworld_map("forest").unwrap().is_none());
/// ```
pub fn gridworld_map(spec: &str) -> Result<Option<Gridworld>> {
    let v = parse(spec)?;
    if v.system == "gridworld" {
        Ok(Some(gridworld(&v)?))
    } else {
        Ok(None)
    }
}

/// The map of a `gridworld` specification: an open room of `size`, the Dyna maze or a file.
fn gridworld(v: &Values) -> Result<Gridworld> {
    let size = v.count("size")?;
    if size > 0 {
        Gridworld::open_room(size)
    } else if v.text("map") == "dyna-maze" {
        Gridworld::parse(DYNA_MAZE)
    } else if v.text("map").trim().is_empty() {
        Err(Error::setting(
            "gridworld: map",
            "\"\"",
            "the path of a map file, or dyna-maze for the built-in maze (the path is empty)",
        ))
    } else {
        Gridworld::from_file(v.text("map"))
    }
}

/// Builds the system that `spec` (`name` or `name:key=value,...`) names.
///
/// ```
/// use rlcontrol::systems::{BuiltSystem, build_system};
/// let BuiltSystem::Finite(_, mdp) = build_system("forest:states=10,p=0.2").unwrap() else {
///     unreachable!()
/// };
/// assert_eq!(mdp.num_states(), 10);
/// assert!(build_system("forest:trees=3").is_err());
/// assert!(build_system("no-such-system").is_err());
/// ```
pub fn build_system(spec: &str) -> Result<BuiltSystem> {
    let v = parse(spec)?;
    let finite = |mdp: FiniteMdp| Ok(BuiltSystem::Finite(v.system.to_string(), mdp));
    match v.system {
        "cleaning-robot" => finite(cleaning_robot().with_gamma(v.number("gamma")?)?),
        "stochastic-cleaning-robot" => finite(stochastic_cleaning_robot_with(
            v.number("success")?,
            v.number("stay")?,
            v.number("gamma")?,
        )?),
        "gridworld" => finite(gridworld(&v)?.to_mdp(v.number("reward")?, v.number("gamma")?)?),
        "forest" => finite(forest(
            v.count("states")?,
            v.number("r1")?,
            v.number("r2")?,
            v.number("p")?,
            v.number("gamma")?,
        )?),
        "random" => finite(random_mdp(
            v.count("states")?,
            v.count("actions")?,
            v.count("successors")?,
            v.text("seed").parse().map_err(|_| {
                Error::setting("random: seed", v.text("seed"), "a non-negative integer")
            })?,
            v.number("gamma")?,
        )?),
        "dc-motor" => {
            let mut motor = match v.text("model") {
                "rounded" => DcMotor::default(),
                "exact" => DcMotor::exact(),
                other => {
                    return Err(Error::setting("dc-motor: model", other, "rounded or exact"));
                }
            };
            motor.gamma = checked_gamma(v.number("gamma")?)?;
            Ok(BuiltSystem::Continuous(ContinuousSystem::DcMotor(motor)))
        }
        "pendulum" => {
            let substeps = v.count_in("substeps", 1, MAX_SUBSTEPS)?;
            Ok(BuiltSystem::Continuous(ContinuousSystem::Pendulum(
                Pendulum {
                    gamma: checked_gamma(v.number("gamma")?)?,
                    substeps,
                    ..Pendulum::default()
                },
            )))
        }
        "car-on-hill" => {
            let substeps = v.count_in("substeps", 1, MAX_SUBSTEPS)?;
            Ok(BuiltSystem::Continuous(ContinuousSystem::CarOnHill(
                CarOnHill {
                    gamma: checked_gamma(v.number("gamma")?)?,
                    substeps,
                    ..CarOnHill::default()
                },
            )))
        }
        "mountain-car" => Ok(BuiltSystem::Continuous(ContinuousSystem::MountainCar(
            MountainCar {
                gamma: checked_gamma(v.number("gamma")?)?,
                ..MountainCar::default()
            },
        ))),
        "cart-pole" => {
            let integrator = match v.text("integrator") {
                "euler" => CartPoleIntegrator::Euler,
                "semi-implicit" => CartPoleIntegrator::SemiImplicitEuler,
                other => {
                    return Err(Error::setting(
                        "cart-pole: integrator",
                        other,
                        "euler or semi-implicit",
                    ));
                }
            };
            Ok(BuiltSystem::Continuous(ContinuousSystem::CartPole(
                CartPole {
                    gamma: checked_gamma(v.number("gamma")?)?,
                    integrator,
                    ..CartPole::default()
                },
            )))
        }
        "acrobot" => Ok(BuiltSystem::Continuous(ContinuousSystem::Acrobot(
            Acrobot {
                gamma: checked_gamma(v.number("gamma")?)?,
                ..Acrobot::default()
            },
        ))),
        "double-integrator" => Ok(BuiltSystem::Continuous(ContinuousSystem::DoubleIntegrator(
            DoubleIntegrator {
                gamma: checked_gamma(v.number("gamma")?)?,
                ..DoubleIntegrator::default()
            },
        ))),
        "robot-arm" => {
            let substeps = v.count_in("substeps", 1, MAX_SUBSTEPS)?;
            let gravity = v.number("gravity")?;
            if !(gravity.is_finite() && gravity >= 0.0) {
                return Err(Error::setting(
                    "robot-arm: gravity",
                    crate::validate::number_text(gravity),
                    "a finite value of at least 0",
                ));
            }
            Ok(BuiltSystem::Continuous(ContinuousSystem::RobotArm(
                RobotArm {
                    gamma: checked_gamma(v.number("gamma")?)?,
                    gravity,
                    substeps,
                    ..RobotArm::default()
                },
            )))
        }
        other => unreachable!("catalog entry {other} without a builder"),
    }
}

/// The discount factor of a continuous system: `γ ∈ [0, 1)`, since its solvers (fitted and
/// approximate DP, the horizon formula) need `γ < 1`. A finite model also accepts `γ = 1`.
fn checked_gamma(gamma: f64) -> Result<f64> {
    crate::validate::gamma("gamma", gamma)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_catalog_entry_builds_with_its_defaults() {
        for info in SYSTEMS {
            let built = build_system(info.name).unwrap();
            assert_eq!(
                matches!(built, BuiltSystem::Finite(..)),
                info.kind == SystemKind::Finite,
                "{}",
                info.name
            );
        }
    }

    #[test]
    fn errors_name_the_problem() {
        let unknown = build_system("forrest").unwrap_err().to_string();
        assert!(unknown.contains("unknown system 'forrest'") && unknown.contains("forest"));
        let key = build_system("forest:trees=2").unwrap_err().to_string();
        assert!(key.contains("parameter of forest 'trees'"), "{key}");
        let value = build_system("forest:p=often").unwrap_err().to_string();
        assert!(value.contains("forest: p = often"), "{value}");
        // A finite model accepts γ = 1, a continuous system needs γ < 1.
        assert!(build_system("cleaning-robot:gamma=1").is_ok());
        assert!(build_system("cleaning-robot:gamma=1.5").is_err());
        let motor = build_system("dc-motor:gamma=1").unwrap_err().to_string();
        assert!(
            motor.contains("gamma = 1") && motor.contains("[0, 1)"),
            "{motor}"
        );
        assert!(build_system("dc-motor:gamma=1.5").is_err());
        assert!(build_system("forest:states").is_err());
        // Loop counts have an upper bound, so that a step of the system ends.
        for spec in ["pendulum:substeps=0", "car-on-hill:substeps=1000000000000"] {
            let error = build_system(spec).unwrap_err().to_string();
            assert!(error.contains("substeps = ") && error.contains("in [1, 10000]"));
        }
        assert!(build_system("robot-arm:substeps=10000").is_ok());
        let twice = build_system("forest:states=3,states=5")
            .unwrap_err()
            .to_string();
        assert!(twice.contains("gives states twice"), "{twice}");
        // An empty map path is named as such, not looked up as a file called "".
        let empty = build_system("gridworld:map=").unwrap_err().to_string();
        assert!(
            empty.contains("gridworld: map") && empty.contains("the path is empty"),
            "{empty}"
        );
    }

    #[test]
    fn parameters_reach_the_model() {
        let mdp = build_system("random:states=50,actions=3,successors=2,seed=9")
            .unwrap()
            .into_finite("test")
            .unwrap();
        assert_eq!(
            (mdp.num_states(), mdp.num_actions(), mdp.num_entries()),
            (50, 3, 300)
        );
        let err = build_system("dc-motor")
            .unwrap()
            .into_finite("solve")
            .unwrap_err();
        assert!(err.to_string().contains("continuous state"));
    }
}
