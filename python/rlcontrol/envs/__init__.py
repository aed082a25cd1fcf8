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
``rlcontrol/CarOnHill-v0``                ``car-on-hill``                   100
``rlcontrol/DoubleIntegrator-v0``         ``double-integrator``             100
``rlcontrol/RobotArm-v0``                 ``robot-arm``                     100
``rlcontrol/CartPole-v1``                 Gymnasium's ``CartPole-v1``       500
``rlcontrol/MountainCar-v0``              Gymnasium's ``MountainCar-v0``    200
``rlcontrol/Acrobot-v1``                  Gymnasium's ``Acrobot-v1``        500
``rlcontrol/CartPoleForce-v0``            ``cart-pole`` (a force)           500
``rlcontrol/MountainCarForce-v0``         ``mountain-car`` (a force)        200
``rlcontrol/AcrobotTorque-v0``            ``acrobot`` (a torque)            500
========================================  ================================  =================

An id with a Gymnasium name means Gymnasium's environment: ``rlcontrol/CartPole-v1``,
``rlcontrol/MountainCar-v0`` and ``rlcontrol/Acrobot-v1`` are drop-ins for Gymnasium's (the same
spaces, dtypes, observations, rewards, flags and first states for the same seed;
:mod:`rlcontrol.envs.dropins`), stepped in Rust. The library's own forms of these systems, with
a continuous input and float64 observations of the state, are the ``Force``/``Torque`` ids.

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
    "MountainCarForce-v0": ("mountain-car", 200),
    "CartPoleForce-v0": ("cart-pole", 500),
    "AcrobotTorque-v0": ("acrobot", 500),
    "DoubleIntegrator-v0": ("double-integrator", 100),
    "RobotArm-v0": ("robot-arm", 100),
    "CleaningRobot-v0": ("cleaning-robot", 1000),
    "StochasticCleaningRobot-v0": ("stochastic-cleaning-robot", 1000),
    "Gridworld-v0": ("gridworld", 1000),
    "Forest-v0": ("forest", 1000),
    "RandomMDP-v0": ("random", 1000),
}

#: The ids that carry a Gymnasium name and are drop-ins for Gymnasium's environment of that
#: name (:mod:`rlcontrol.envs.dropins`); the others are :class:`SystemEnv`.
DROP_INS: Dict[str, str] = {
    "CartPole-v1": "rlcontrol.envs.dropins:CartPoleEnv",
    "MountainCar-v0": "rlcontrol.envs.dropins:MountainCarEnv",
    "Acrobot-v1": "rlcontrol.envs.dropins:AcrobotEnv",
}

#: The namespace of the registered ids.
NAMESPACE = "rlcontrol"

__all__ = ["DROP_INS", "ENVIRONMENTS", "NAMESPACE", "SystemEnv", "ids", "register_environments", "render"]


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
        if name in DROP_INS:
            gymnasium.register(id=env_id, entry_point=DROP_INS[name], max_episode_steps=max_steps)
            continue
        gymnasium.register(
            id=env_id,
            entry_point="rlcontrol.envs.core:SystemEnv",
            max_episode_steps=max_steps,
            kwargs={"system": system},
        )

