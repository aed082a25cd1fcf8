//! The inverted-pendulum swing-up.
//!
//! A DC motor drives a pendulum with an off-centre mass:
//! `α̈ = (1/J) (m g l sin α − b α̇ − (K²/R) α̇ + (K/R) u)`, `α = 0` pointing up. The ODE is
//! integrated by classical Runge–Kutta (RK4) over each sampling period `Ts = 0.005 s` with the
//! voltage held constant; then `α` is wrapped to `[−π, π)` and `α̇` saturated to
//! `[−15π, 15π]` rad/s; `u ∈ [−3, 3]` V. Reward `r_{k+1} = −x_kᵀ diag(5, 0.1) x_k − u_k²`,
//! `γ = 0.98`. Episodes start hanging down at `x_0 = [−π, 0]`; the motor is too weak to lift
//! the mass directly, so a good policy swings it back and forth first.

use std::f64::consts::PI;

use crate::mdp::{BoxSpace, Space, Step, System};
use crate::random::Rng;

/// State of the pendulum: `[α, α̇]`.
pub type PendulumState = [f64; 2];

/// The pendulum swing-up system.
#[derive(Debug, Clone, PartialEq)]
pub struct Pendulum {
    /// Total inertia `J` (kg m²): the motor's 9.396e−5 plus `m l²`.
    pub inertia: f64,
    /// Mass `m` (kg).
    pub mass: f64,
    /// Gravity `g` (m/s²).
    pub gravity: f64,
    /// Distance of the mass from the axis `l` (m).
    pub length: f64,
    /// Viscous damping `b` (Nms/rad).
    pub damping: f64,
    /// Torque constant `K` (Nm/A).
    pub torque_constant: f64,
    /// Rotor resistance `R` (Ω).
    pub resistance: f64,
    /// Sampling time `Ts` (s).
    pub sampling_time: f64,
    /// RK4 steps per sampling period.
    pub substeps: usize,
    /// Bound of `|α̇|` (rad/s).
    pub max_velocity: f64,
    /// Bound of `|u|` (V).
    pub max_voltage: f64,
    /// Diagonal of the state weight.
    pub state_weight: [f64; 2],
    /// Input weight.
    pub input_weight: f64,
    /// Discount factor.
    pub gamma: f64,
}

impl Default for Pendulum {
    fn default() -> Self {
        Pendulum {
            inertia: 1.91e-4,
            mass: 0.055,
            gravity: 9.81,
            length: 0.042,
            damping: 3e-6,
            torque_constant: 0.0536,
            resistance: 9.5,
            sampling_time: 0.005,
            substeps: 1,
            max_velocity: 15.0 * PI,
            max_voltage: 3.0,
            state_weight: [5.0, 0.1],
            input_weight: 1.0,
            gamma: 0.98,
        }
    }
}

impl Pendulum {
    /// The angular acceleration `α̈` at `(α, α̇)` under voltage `u`.
    pub fn acceleration(&self, angle: f64, velocity: f64, u: f64) -> f64 {
        let k_over_r = self.torque_constant / self.resistance;
        (self.mass * self.gravity * self.length * angle.sin()
            - self.damping * velocity
            - self.torque_constant * k_over_r * velocity
            + k_over_r * u)
            / self.inertia
    }

    /// The reward `−xᵀ diag(5, 0.1) x − u²` of applying `u` (already saturated) in `x`.
    pub fn reward(&self, x: &PendulumState, u: f64) -> f64 {
        -(self.state_weight[0] * x[0] * x[0]
            + self.state_weight[1] * x[1] * x[1]
            + self.input_weight * u * u)
    }

    /// The evaluation set: `α ∈ {−π, −π/2, 0, π/2} × α̇ ∈ {−10, −3, −1, 0, 1, 3, 10}·π` (28 states).
    pub fn evaluation_states() -> Vec<PendulumState> {
        let angles = [-PI, -PI / 2.0, 0.0, PI / 2.0];
        let velocities = [-10.0, -3.0, -1.0, 0.0, 1.0, 3.0, 10.0];
        angles
            .iter()
            .flat_map(|&a| velocities.iter().map(move |&v| [a, v * PI]))
            .collect()
    }
}

/// `α` wrapped to `[−π, π)`.
pub fn wrap_angle(angle: f64) -> f64 {
    (angle + PI).rem_euclid(2.0 * PI) - PI
}

impl System for Pendulum {
    type State = PendulumState;
    type Action = f64;

    fn state_space(&self) -> Space {
        Space::Box(BoxSpace::new(
            vec![-PI, -self.max_velocity],
            vec![PI, self.max_velocity],
        ))
    }

    fn action_space(&self) -> Space {
        Space::Box(BoxSpace::new(
            vec![-self.max_voltage],
            vec![self.max_voltage],
        ))
    }

    fn step(&self, x: &PendulumState, u: &f64, _rng: &mut Rng) -> Step<PendulumState> {
        let u = u.clamp(-self.max_voltage, self.max_voltage);
        let h = self.sampling_time / self.substeps.max(1) as f64;
        let (mut angle, mut velocity) = (x[0], x[1]);
        for _ in 0..self.substeps.max(1) {
            let f = |a: f64, v: f64| (v, self.acceleration(a, v, u));
            let k1 = f(angle, velocity);
            let k2 = f(angle + 0.5 * h * k1.0, velocity + 0.5 * h * k1.1);
            let k3 = f(angle + 0.5 * h * k2.0, velocity + 0.5 * h * k2.1);
            let k4 = f(angle + h * k3.0, velocity + h * k3.1);
            angle += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            velocity += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
        Step {
            next_state: [
                wrap_angle(angle),
                velocity.clamp(-self.max_velocity, self.max_velocity),
            ],
            reward: self.reward(x, u),
            terminated: false,
        }
    }

    fn is_deterministic(&self) -> bool {
        true
    }

    fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Always hanging down at rest, `[−π, 0]`.
    fn initial_state(&self, _rng: &mut Rng) -> PendulumState {
        [-PI, 0.0]
    }

    /// `[−π, 0]`.
    fn test_state(&self) -> PendulumState {
        [-PI, 0.0]
    }

    fn reward_range(&self) -> (f64, f64) {
        let worst = self.reward(&[PI, self.max_velocity], self.max_voltage);
        (worst, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_is_motor_plus_mass() {
        let p = Pendulum::default();
        assert!((p.inertia - (9.396e-5 + p.mass * p.length * p.length)).abs() < 1e-7);
    }

    #[test]
    fn hanging_at_rest_is_an_equilibrium() {
        let p = Pendulum::default();
        let step = p.step(&[-PI, 0.0], &0.0, &mut crate::random::seeded(0));
        assert!((wrap_angle(step.next_state[0] - (-PI))).abs() < 1e-12);
        assert!(step.next_state[1].abs() < 1e-12);
        assert_eq!(step.reward, -5.0 * PI * PI);
    }

    #[test]
    fn rk4_matches_a_fine_integration() {
        let coarse = Pendulum::default();
        let fine = Pendulum {
            substeps: 100,
            ..Pendulum::default()
        };
        let (mut a, mut b) = ([0.3, 1.0], [0.3, 1.0]);
        let mut rng = crate::random::seeded(0);
        for k in 0..200 {
            let u = if k % 40 < 20 { 3.0 } else { -3.0 };
            a = coarse.step(&a, &u, &mut rng).next_state;
            b = fine.step(&b, &u, &mut rng).next_state;
        }
        assert!(
            (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-5,
            "{a:?} {b:?}"
        );
    }

    #[test]
    fn too_weak_to_hold_the_mass_horizontal() {
        // Stall torque K u_max / R is below the gravity torque m g l at horizontal.
        let p = Pendulum::default();
        assert!(p.torque_constant * p.max_voltage / p.resistance < p.mass * p.gravity * p.length);
        assert!(p.acceleration(PI / 2.0, 0.0, -3.0) > 0.0);
    }

    #[test]
    fn wraps_to_half_open_interval() {
        assert_eq!(wrap_angle(PI), -PI);
        assert_eq!(wrap_angle(-PI), -PI);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
    }
}
