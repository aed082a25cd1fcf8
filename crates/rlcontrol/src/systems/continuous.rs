//! The built-in continuous-state systems as one type, [`ContinuousSystem`], and the macro that
//! runs generic code on whichever system it holds, [`with_continuous_system!`](crate::with_continuous_system).
//!
//! Each system keeps its own state type (`[f64; 2]` for the DC motor, `[f64; 4]` for a
//! cart-pole), so the enum does not implement [`System`](crate::mdp::System) itself: code that
//! works on any system is written once, generic over `S: System`, and the macro expands it once
//! per variant (the dispatch macros of polars, e.g. `with_match_physical_numeric_type!`, do
//! the same for column types). Adding a system is one variant here, one arm in the macro, one
//! catalog entry and its preset.

use super::{
    Acrobot, CarOnHill, CartPole, ContinuousPreset, DcMotor, DoubleIntegrator, MountainCar,
    Pendulum, RobotArm,
};

/// A built-in continuous-state system.
#[derive(Debug, Clone, PartialEq)]
pub enum ContinuousSystem {
    /// The DC motor (`dc-motor`).
    DcMotor(DcMotor),
    /// The inverted-pendulum swing-up (`pendulum`).
    Pendulum(Pendulum),
    /// The car on the hill (`car-on-hill`).
    CarOnHill(CarOnHill),
    /// Gymnasium's mountain car (`mountain-car`).
    MountainCar(MountainCar),
    /// Gymnasium's cart-pole (`cart-pole`).
    CartPole(CartPole),
    /// Gymnasium's acrobot (`acrobot`).
    Acrobot(Acrobot),
    /// The sampled double integrator (`double-integrator`).
    DoubleIntegrator(DoubleIntegrator),
    /// The book's two-link robot arm (`robot-arm`); its action is the pair of torques.
    RobotArm(RobotArm),
}

/// Evaluates `$body` with `$system` bound to the concrete system a
/// [`ContinuousSystem`](crate::systems::ContinuousSystem) (or a reference to one) holds; the
/// body is compiled once per variant, so it may be generic code over `S: System`.
///
/// ```
/// use rlcontrol::mdp::System;
/// use rlcontrol::systems::{ContinuousSystem, DcMotor};
/// use rlcontrol::with_continuous_system;
///
/// let system = ContinuousSystem::DcMotor(DcMotor::default());
/// let gamma = with_continuous_system!(&system, s => s.gamma());
/// assert_eq!(gamma, 0.95);
/// ```
#[macro_export]
macro_rules! with_continuous_system {
    ($value:expr, $system:ident => $body:expr) => {
        match $value {
            $crate::systems::ContinuousSystem::DcMotor($system) => $body,
            $crate::systems::ContinuousSystem::Pendulum($system) => $body,
            $crate::systems::ContinuousSystem::CarOnHill($system) => $body,
            $crate::systems::ContinuousSystem::MountainCar($system) => $body,
            $crate::systems::ContinuousSystem::CartPole($system) => $body,
            $crate::systems::ContinuousSystem::Acrobot($system) => $body,
            $crate::systems::ContinuousSystem::DoubleIntegrator($system) => $body,
            $crate::systems::ContinuousSystem::RobotArm($system) => $body,
        }
    };
}

impl ContinuousSystem {
    /// Its catalog name (`dc-motor`, `pendulum`, `car-on-hill`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            ContinuousSystem::DcMotor(_) => "dc-motor",
            ContinuousSystem::Pendulum(_) => "pendulum",
            ContinuousSystem::CarOnHill(_) => "car-on-hill",
            ContinuousSystem::MountainCar(_) => "mountain-car",
            ContinuousSystem::CartPole(_) => "cart-pole",
            ContinuousSystem::Acrobot(_) => "acrobot",
            ContinuousSystem::DoubleIntegrator(_) => "double-integrator",
            ContinuousSystem::RobotArm(_) => "robot-arm",
        }
    }

    /// The literature's defaults for experiments, fits and learning runs on it.
    pub fn preset(&self) -> ContinuousPreset {
        with_continuous_system!(self, system => system.preset())
    }

    /// The discount factor `γ`.
    pub fn gamma(&self) -> f64 {
        with_continuous_system!(self, system => crate::mdp::System::gamma(system))
    }

    /// The number of coordinates of an action (2 for the arm's torques, 1 otherwise).
    pub fn action_dimension(&self) -> usize {
        with_continuous_system!(self, system => action_dimension_of(system))
    }

    /// The state dimension.
    pub fn dimension(&self) -> usize {
        match with_continuous_system!(self, system => crate::mdp::System::state_space(system)) {
            crate::mdp::Space::Box(b) => b.dimension(),
            crate::mdp::Space::Discrete { .. } => 1,
        }
    }

    /// The standard test state of the literature, as coordinates.
    pub fn test_state(&self) -> Vec<f64> {
        with_continuous_system!(self, system => crate::mdp::System::test_state(system).to_vec())
    }
}

fn action_dimension_of<S: crate::mdp::System>(_: &S) -> usize
where
    S::Action: crate::mdp::ActionValue,
{
    <S::Action as crate::mdp::ActionValue>::DIMENSION
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::System;

    #[test]
    fn the_macro_reaches_each_system() {
        let systems = [
            ContinuousSystem::DcMotor(DcMotor::default()),
            ContinuousSystem::Pendulum(Pendulum::default()),
            ContinuousSystem::CarOnHill(CarOnHill::default()),
            ContinuousSystem::MountainCar(MountainCar::default()),
            ContinuousSystem::CartPole(CartPole::default()),
            ContinuousSystem::Acrobot(Acrobot::default()),
            ContinuousSystem::DoubleIntegrator(DoubleIntegrator::default()),
            ContinuousSystem::RobotArm(RobotArm::default()),
        ];
        let gammas: Vec<f64> = systems
            .iter()
            .map(|s| with_continuous_system!(s, system => system.gamma()))
            .collect();
        assert_eq!(gammas, [0.95, 0.98, 0.95, 0.99, 0.99, 0.99, 0.95, 0.98]);
        let names: Vec<&str> = systems.iter().map(ContinuousSystem::name).collect();
        assert_eq!(
            names,
            [
                "dc-motor",
                "pendulum",
                "car-on-hill",
                "mountain-car",
                "cart-pole",
                "acrobot",
                "double-integrator",
                "robot-arm"
            ]
        );
        assert_eq!(systems[2].test_state(), [-0.5, 0.0]);
        let dimensions: Vec<usize> = systems.iter().map(ContinuousSystem::dimension).collect();
        assert_eq!(dimensions, [2, 2, 2, 2, 4, 4, 2, 4]);
        // Every preset fits its system: one label per coordinate, evaluation states of the
        // system's dimension inside its box, at least one action.
        for system in &systems {
            let preset = system.preset();
            assert_eq!(
                preset.state_labels.len(),
                system.dimension(),
                "{}",
                system.name()
            );
            assert!(!preset.actions.is_empty() && !preset.planning_actions.is_empty());
            assert!(!preset.evaluation_states.is_empty());
            let (low, high) =
                with_continuous_system!(system, s => crate::mdp::state_box(s)).unwrap();
            for x in &preset.evaluation_states {
                assert_eq!(x.len(), system.dimension());
                assert!(
                    x.iter()
                        .zip(&low)
                        .zip(&high)
                        .all(|((v, l), h)| l <= v && v <= h),
                    "{}: {x:?}",
                    system.name()
                );
            }
            assert_eq!(preset.rbf_centres.len(), system.dimension());
            assert_eq!(preset.triangular_centres.len(), system.dimension());
        }
    }
}
