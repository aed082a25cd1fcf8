"""rlcontrol's systems as Gymnasium environments (``pip install "rlcontrol[gym]"``).

Importing ``rlcontrol`` registers them under the ``rlcontrol/`` namespace when Gymnasium is
installed (and does nothing when it is not)::

    import gymnasium, rlcontrol
    env = gymnasium.make("rlcontrol/DCMotor-v0", discrete_actions=True)
    observation, info = env.reset(seed=0)
    observation, reward, terminated, truncated, info = env.step(4)   # +10 V

========================================  ================================  =================
id                                        system                            max_episode_steps
========================================  ================================  =================
``rlcontrol/DCMotor-v0``                  ``dc-motor``                      300 (preset)
``rlcontrol/PendulumSwingUp-v0``          ``pendulum``                      600 (preset)
``rlcontrol/CleaningRobot-v0``            ``cleaning-robot``                1000
``rlcontrol/StochasticCleaningRobot-v0``  ``stochastic-cleaning-robot``     1000
``rlcontrol/Gridworld-v0``                ``gridworld`` (``map=``)          1000
``rlcontrol/Forest-v0``                   ``forest``                        1000
``rlcontrol/RandomMDP-v0``                ``random``                        1000
========================================  ================================  =================

The continuous systems' limits are their presets' learning-trial lengths; the finite ones use
the library's default trial length of tabular experiments (1000 steps). Every keyword of
``gymnasium.make`` beyond Gymnasium's own goes to :class:`SystemEnv`: the catalog's parameters
of the system (``states=10``, ``gamma=0.9``, ``map="S.#\\n..G"``), ``discrete_actions``,
``action_values``, ``initial`` and ``render_mode``. :class:`SystemEnv` documents the spaces, seeding,
initial states, the model ``P`` and pickling.
"""

from typing import Any, Dict, List

from .core import SystemEnv
from . import render

#: Every registered environment: id (without the namespace) → (system, max_episode_steps).
ENVIRONMENTS: Dict[str, tuple] = {
    "DCMotor-v0": ("dc-motor", 300),
    "PendulumSwingUp-v0": ("pendulum", 600),
    "CarOnHill-v0": ("car-on-hill", 100),
    "MountainCar-v0": ("mountain-car", 200),
    "CartPole-v1": ("cart-pole", 500),
    "Acrobot-v1": ("acrobot", 500),
    "DoubleIntegrator-v0": ("double-integrator", 100),
    "RobotArm-v0": ("robot-arm", 100),
    "CleaningRobot-v0": ("cleaning-robot", 1000),
    "StochasticCleaningRobot-v0": ("stochastic-cleaning-robot", 1000),
    "Gridworld-v0": ("gridworld", 1000),
    "Forest-v0": ("forest", 1000),
    "RandomMDP-v0": ("random", 1000),
}

#: The namespace of the registered ids.
NAMESPACE = "rlcontrol"

__all__ = ["ENVIRONMENTS", "NAMESPACE", "SystemEnv", "ids", "register_environments", "render"]


def ids() -> List[str]:
    """The registered ids, ``rlcontrol/DCMotor-v0`` and the others."""
    return [f"{NAMESPACE}/{name}" for name in ENVIRONMENTS]


def register_environments() -> None:
    """Registers every environment with Gymnasium (done by ``import rlcontrol``; repeating it
    is harmless)."""
    import gymnasium

    for name, (system, max_steps) in ENVIRONMENTS.items():
        env_id = f"{NAMESPACE}/{name}"
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point="rlcontrol.envs.core:SystemEnv",
            max_episode_steps=max_steps,
            kwargs={"system": system},
        )

