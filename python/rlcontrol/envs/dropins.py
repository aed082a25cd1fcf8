"""Gymnasium's classic-control environments, stepped in Rust: ``rlcontrol/CartPole-v1``,
``rlcontrol/MountainCar-v0`` and ``rlcontrol/Acrobot-v1`` are drop-ins for Gymnasium's
``CartPole-v1``, ``MountainCar-v0`` and ``Acrobot-v1``.

Each has Gymnasium's action space (``Discrete(2)``, ``Discrete(3)``, ``Discrete(3)``, with
Gymnasium's meaning of every action), its float32 observation space and observation function
(the acrobot's six ``[cos θ₁, sin θ₁, cos θ₂, sin θ₂, θ̇₁, θ̇₂]``), its rewards, termination
and time limit, and draws the first state from ``self.np_random`` exactly as Gymnasium does,
so that one ``reset(seed=…)`` and one action sequence give the same trajectory in both: every
observation equal to the float32 rounding Gymnasium itself does, every reward and flag equal
(``python/tests/test_gymnasium_dropins.py``). Gymnasium's reset options ``low`` and ``high``
apply; ``options={"state": x}`` starts in ``x`` (the library's state, float64).

The library's systems underneath are the Gymnasium-constant ones (``cart-pole``,
``mountain-car``, ``acrobot``); their continuous-action forms, with float64 observations of
the library's state, are registered as ``rlcontrol/CartPoleForce-v0`` (the force in
``[−10, 10]`` N), ``rlcontrol/MountainCarForce-v0`` (``[−1, 1]``) and
``rlcontrol/AcrobotTorque-v0`` (``[−1, 1]`` N·m).
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.classic_control import utils as _classic

from .._rlcontrol import InvalidInputError
from .core import SystemEnv

__all__ = ["AcrobotEnv", "CartPoleEnv", "GymnasiumDropIn", "MountainCarEnv"]


class GymnasiumDropIn(SystemEnv):
    """The shared part of the drop-ins: the library's system with Gymnasium's discrete actions
    (``ACTIONS[a]`` is the system's input for Gymnasium's action ``a``), Gymnasium's first-state
    draw and observation function. Subclasses set the class attributes."""

    #: The library's system.
    SYSTEM = ""
    #: The system's input for each of Gymnasium's actions.
    ACTIONS: Tuple[float, ...] = ()
    #: Gymnasium's default reset bounds ``(low, high)``.
    RESET_BOUNDS = (0.0, 0.0)

    def __init__(self, render_mode: Optional[str] = None, **parameters: Any) -> None:
        super().__init__(
            self.SYSTEM,
            discrete_actions=True,
            action_values=list(self.ACTIONS),
            render_mode=render_mode,
            **parameters,
        )
        self.observation_space = self.gymnasium_observation_space()
        self._state: Optional[np.ndarray] = None

    # ---- what each drop-in defines ----

    def gymnasium_observation_space(self) -> spaces.Box:
        """Gymnasium's observation space."""
        raise NotImplementedError

    def draw_first_state(self, low: float, high: float) -> np.ndarray:
        """The first state as Gymnasium draws it from ``self.np_random``."""
        raise NotImplementedError

    def observe(self, state: np.ndarray) -> np.ndarray:
        """Gymnasium's observation of ``state`` (float32)."""
        return np.array(state, dtype=np.float32)

    def reward_of(self, reward: float, terminated: bool) -> float:
        """The reward Gymnasium gives for a step (the library's, unless a subclass says)."""
        return reward

    # ---- the Gymnasium interface ----

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Starts an episode as Gymnasium does: ``seed`` seeds ``self.np_random`` (Gymnasium's
        own seeding), from which the first state is drawn within Gymnasium's bounds or
        ``options["low"]``/``options["high"]``; ``options={"state": x}`` starts in ``x``."""
        gym.Env.reset(self, seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {"low", "high", "state"})
        if unknown:
            raise InvalidInputError(
                f"unknown reset option {unknown[0]!r}; expected 'low', 'high' or 'state'"
            )
        if "state" in options:
            state = np.asarray(options["state"], dtype=np.float64)
        else:
            low, high = _classic.maybe_parse_reset_bounds(options, *self.RESET_BOUNDS)
            state = self.draw_first_state(low, high)
        self._core.reset(0, state=np.asarray(state, dtype=np.float64))
        self._state = state
        return self.observe(state), {}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Applies Gymnasium's action ``action`` (an index of the action space)."""
        if self._state is None:
            raise InvalidInputError("call reset before step")
        if not self.action_space.contains(action):
            raise InvalidInputError(
                f"action {action!r} is not in the action space {self.action_space}"
            )
        state, reward, terminated, _ = self._core.step_one(int(action))
        self._state = state
        return self.observe(state), self.reward_of(float(reward), bool(terminated)), bool(terminated), False, {}


class CartPoleEnv(GymnasiumDropIn):
    """Gymnasium's ``CartPole-v1``: push the cart left (action 0, −10 N) or right (1, +10 N);
    observation ``[x, ẋ, θ, θ̇]`` in float32; reward 1 per step, the pole's fall (|θ| > 12°)
    or the cart's exit (|x| > 2.4) terminates; 500 steps truncate. ``sutton_barto_reward=True``
    gives 0 per step and −1 at the fall, as Gymnasium's keyword does. Other keywords are the
    catalog's parameters of ``cart-pole`` (``integrator="semi-implicit"``)."""

    SYSTEM = "cart-pole"
    ACTIONS = (-10.0, 10.0)
    RESET_BOUNDS = (-0.05, 0.05)

    def __init__(
        self, render_mode: Optional[str] = None, sutton_barto_reward: bool = False, **parameters: Any
    ) -> None:
        self._sutton_barto_reward = bool(sutton_barto_reward)
        super().__init__(render_mode=render_mode, **parameters)

    def gymnasium_observation_space(self) -> spaces.Box:
        high = np.array(
            [2.4 * 2, np.inf, 12 * 2 * math.pi / 360 * 2, np.inf], dtype=np.float32
        )
        return spaces.Box(-high, high, dtype=np.float32)

    def draw_first_state(self, low: float, high: float) -> np.ndarray:
        return self.np_random.uniform(low=low, high=high, size=(4,))

    def reward_of(self, reward: float, terminated: bool) -> float:
        if self._sutton_barto_reward:
            return -1.0 if terminated else 0.0
        return reward


class MountainCarEnv(GymnasiumDropIn):
    """Gymnasium's ``MountainCar-v0``: accelerate left (action 0), not at all (1) or right
    (2); observation ``[position, velocity]`` in float32; reward −1 per step; reaching the
    flag (position ≥ 0.5) terminates; 200 steps truncate. Gymnasium's ``goal_velocity`` is
    accepted at its default, 0, only."""

    SYSTEM = "mountain-car"
    ACTIONS = (-1.0, 0.0, 1.0)
    RESET_BOUNDS = (-0.6, -0.4)

    def __init__(
        self, render_mode: Optional[str] = None, goal_velocity: float = 0, **parameters: Any
    ) -> None:
        if goal_velocity != 0:
            raise InvalidInputError(
                f"goal_velocity = {goal_velocity!r}: the library's mountain car ends at the flag "
                "whatever its velocity (goal_velocity = 0)"
            )
        super().__init__(render_mode=render_mode, **parameters)

    def gymnasium_observation_space(self) -> spaces.Box:
        low = np.array([-1.2, -0.07], dtype=np.float32)
        high = np.array([0.6, 0.07], dtype=np.float32)
        return spaces.Box(low, high, dtype=np.float32)

    def draw_first_state(self, low: float, high: float) -> np.ndarray:
        return np.array([self.np_random.uniform(low=low, high=high), 0])


class AcrobotEnv(GymnasiumDropIn):
    """Gymnasium's ``Acrobot-v1``: torque −1 (action 0), 0 (1) or +1 (2) on the joint between
    the links; observation ``[cos θ₁, sin θ₁, cos θ₂, sin θ₂, θ̇₁, θ̇₂]`` in float32; reward −1
    per step and 0 at the goal (the tip above the bar, ``−cos θ₁ − cos(θ₁ + θ₂) > 1``), which
    terminates; 500 steps truncate. The first state is drawn in float32, as Gymnasium does."""

    SYSTEM = "acrobot"
    ACTIONS = (-1.0, 0.0, 1.0)
    RESET_BOUNDS = (-0.1, 0.1)

    def gymnasium_observation_space(self) -> spaces.Box:
        high = np.array([1.0, 1.0, 1.0, 1.0, 4 * math.pi, 9 * math.pi], dtype=np.float32)
        return spaces.Box(low=-high, high=high, dtype=np.float32)

    def draw_first_state(self, low: float, high: float) -> np.ndarray:
        return self.np_random.uniform(low=low, high=high, size=(4,)).astype(np.float32)

    def observe(self, state: np.ndarray) -> np.ndarray:
        # In the state's own precision (float32 after a reset), as Gymnasium computes it.
        s = np.asarray(state)
        return np.array(
            [np.cos(s[0]), np.sin(s[0]), np.cos(s[1]), np.sin(s[1]), s[2], s[3]], dtype=np.float32
        )
