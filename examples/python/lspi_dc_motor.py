"""LSPI on logged DC-motor data: a controller from recorded transitions, without the model.

The DC motor of the lecture notes (Ex. 8.2): the state is the shaft angle α ∈ [−π, π] rad and
its velocity α̇ ∈ [−16π, 16π] rad/s, the input a voltage in [−10, 10] V; the reward penalizes
the distance from α = 0. We log 15000 transitions (here simulated, uniformly over the state
box and the 5 voltages −10, −5, 0, 5, 10 V — in practice, data recorded on the plant), fit a
Q-function with LSPI on 15 × 9 normalized RBFs, and control the motor from α = −π with the
greedy policy.

Run: python examples/python/lspi_dc_motor.py [--out lspi_dc_motor.png]
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # files, no window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import rlcontrol  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="lspi_dc_motor.png", help="the figure (PNG)")
args = parser.parse_args()

# %% The logged data: five arrays, as a data logger would give them.
motor = rlcontrol.systems.build("dc-motor")
logged = rlcontrol.collect_samples(motor, 15000, seed=1)
x, u, r, x_next, terminal = (
    logged.states,
    logged.action_values[logged.actions],  # the applied voltages, as recorded
    logged.rewards,
    logged.next_states,
    logged.terminal,
)
print(f"{len(r)} transitions, states {x.shape}, voltages {sorted(set(u.tolist()))}")

# %% LSPI from the arrays: the basis is laid over the motor's state box, γ is the motor's.
fit = rlcontrol.Lspi().fit(
    (x, u, r, x_next, terminal),
    actions=[-10.0, -5.0, 0.0, 5.0, 10.0],
    approximator={"kind": "rbf", "centres": [15, 9]},
    system=motor,
)
print(
    f"LSPI: {fit.termination} after {fit.iterations} policy evaluations, "
    f"{fit.parameters} parameters"
)

# %% The learned policy is a function of states, vectorized: one call for a whole grid.
policy = fit.policy
print("h([-pi, 0]) =", policy([-np.pi, 0.0]), "V; h([0.5, -10]) =", policy([0.5, -10.0]), "V")

# %% Closed loop from the test state x0 = [−π, 0] for 0.8 s.
trajectory = fit.rollout(motor)
final_angle, final_velocity = trajectory.states[-1]
print(
    f"from x0 = [-pi, 0]: discounted return {trajectory.discounted_return:.2f}, "
    f"after {len(trajectory.actions)} steps α = {final_angle:.4f} rad, α̇ = {final_velocity:.4f} rad/s"
)

# %% One figure: the policy and V over the state box, and the controlled trajectory.
maps = fit.plot(system=motor, resolution=101)
path = trajectory.plot()
maps.savefig(args.out, dpi=120)
path.savefig(args.out.replace(".png", "_trajectory.png"), dpi=120)
plt.close("all")
print(f"figures: {args.out}, {args.out.replace('.png', '_trajectory.png')}")
