"""The Gymnasium environment class of rlcontrol's systems (see the package's docstring)."""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .. import _rlcontrol
from .._rlcontrol import FiniteMdp, InvalidInputError
from . import render as _render
from .._seeds import seed_value

#: Keys ``reset(options=...)`` accepts.
RESET_OPTIONS = ("initial", "state")

Observation = Union[int, np.ndarray]


def specification(system: str, parameters: Dict[str, Any]) -> str:
    """``system:key=value,...`` from a system's name and keyword parameters."""
    if not parameters:
        return system
    items = ",".join(f"{key}={_text(value)}" for key, value in parameters.items())
    return f"{system}:{items}"


def _text(value: Any) -> str:
    if isinstance(value, bool):
        raise InvalidInputError(f"parameter value {value!r} is not a number or a name")
    return repr(value) if isinstance(value, float) else str(value)


def make_core(
    system: Union[str, FiniteMdp],
    num_envs: int,
    max_steps: Optional[int],
    discrete_actions: bool,
    action_values: Optional[Sequence[Any]],
    initial: str,
    parameters: Dict[str, Any],
) -> _rlcontrol.VectorEnvironment:
    """The Rust engine of an environment: ``num_envs`` copies of ``system``."""
    if isinstance(system, FiniteMdp):
        if parameters:
            raise InvalidInputError(
                f"parameters {sorted(parameters)} apply to built-in systems, not to a FiniteMdp"
            )
        source: Union[str, FiniteMdp] = system
    elif system == "gridworld" and "\n" in str(parameters.get("map", "")):
        # A map given as text; the catalog reads files and the built-in maze.
        parameters = dict(parameters)
        text = parameters.pop("map")
        unknown = set(parameters) - {"reward", "gamma"}
        if unknown:
            raise InvalidInputError(
                f"parameter {sorted(unknown)[0]!r} does not apply to a gridworld given as map text"
            )
        source = _rlcontrol.gridworld_from_text(text, **parameters)
    else:
        source = specification(system, parameters)
    return _rlcontrol.VectorEnvironment(
        source,
        num_envs=num_envs,
        max_steps=max_steps,
        discrete_actions=discrete_actions,
        # Numbers (one input), or rows of numbers for a system of several inputs (the arm).
        actions=None if action_values is None else list(action_values),
        initial=initial,
    )


#: Systems whose states may lie outside their state box, and the observation bounds they get
#: instead: the car on the hill ends an episode by leaving its box (the last state lies within
#: twice the box: one step of at most 0.1 s from inside it); the cart-pole ends outside its
#: limits and bounds its velocities only nominally, for approximators, so it gets Gymnasium's
#: own CartPole-v1 bounds (twice the limits, float32's largest value for the velocities).
_FLOAT32_MAX = float(np.finfo(np.float32).max)
_OBSERVATION_BOUNDS = {
    "car-on-hill": lambda low, high: (2.0 * low, 2.0 * high),
    "cart-pole": lambda low, high: (
        -np.array([2.0 * high[0], _FLOAT32_MAX, 2.0 * high[2], _FLOAT32_MAX]),
        np.array([2.0 * high[0], _FLOAT32_MAX, 2.0 * high[2], _FLOAT32_MAX]),
    ),
}


def spaces_of(core: _rlcontrol.VectorEnvironment) -> Tuple[spaces.Space, spaces.Space]:
    """The observation and action spaces of one copy (float64 boxes, discrete sets)."""
    if core.is_finite:
        observation: spaces.Space = spaces.Discrete(core.num_states)
    else:
        low, high = core.state_bounds
        widen = _OBSERVATION_BOUNDS.get((core.spec or "").split(":")[0].strip())
        if widen is not None:
            low, high = widen(np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64))
        observation = spaces.Box(
            low=np.array(low, dtype=np.float64), high=np.array(high, dtype=np.float64), dtype=np.float64
        )
    if core.num_actions is not None:
        action: spaces.Space = spaces.Discrete(core.num_actions)
    else:
        low, high = core.action_bounds
        if isinstance(low, list):
            # Several inputs (the robot arm's two torques): one coordinate each.
            action = spaces.Box(
                low=np.array(low, dtype=np.float64),
                high=np.array(high, dtype=np.float64),
                shape=(len(low),),
                dtype=np.float64,
            )
        else:
            action = spaces.Box(low=low, high=high, shape=(1,), dtype=np.float64)
    return observation, action


def picture(core: _rlcontrol.VectorEnvironment, observation: Observation, names: Optional[List[str]]) -> np.ndarray:
    """The RGB picture of one copy's observation."""
    if core.is_finite:
        return _render.finite(int(observation), core.num_states, core.terminal_states, names)
    name = (core.spec or "").split(":")[0].strip()
    kind = name if name in _render.KINDS else "dc-motor"
    return _render.continuous(observation, kind, core.state_bounds[1][1])


class SystemEnv(gym.Env):
    """One of rlcontrol's systems as a Gymnasium environment; stepping runs in Rust.

    ``SystemEnv(system, *, discrete_actions=False, action_values=None, initial="default",
    render_mode=None, **parameters)``: ``system`` is a built-in system's name
    (``"dc-motor"``, ``"pendulum"``, ``"car-on-hill"``, ``"cleaning-robot"``, ``"stochastic-cleaning-robot"``,
    ``"gridworld"``, ``"forest"``, ``"random"``) with its catalog parameters as keywords
    (``states=10, p=0.2``; a gridworld's ``map`` may also be the map's text), or a
    :class:`rlcontrol.FiniteMdp`.

    - Observations: the state index (``Discrete(|X|)``) of a finite system; ``[α, α̇]`` as a
      float64 ``Box`` over the system's state bounds for the DC motor and the pendulum, ``[p, s]``
      for the car on the hill (float64, the library's own precision, so observations and rewards are the library's
      bit for bit).
    - Actions: a finite system's ``Discrete(|U|)``; the voltage as a float64 ``Box`` of shape
      ``(1,)`` over ``[−u_max, u_max]`` (values outside are saturated, as the system does), or
      with ``discrete_actions=True`` a ``Discrete`` choice among the preset's voltages
      (``[−10, −5, 0, 5, 10]`` V for the motor, ``[−3, 0, 3]`` V for the pendulum, the forces
      ``[−4, 4]`` for the car) or the given ``action_values``. The robot arm (``"robot-arm"``)
      has two inputs: its torques as a float64 ``Box`` of shape ``(2,)`` over
      ``[−1.5, 1.5] × [−1, 1]``, or ``Discrete(9)`` over the pairs ``{−1.5, 0, 1.5} × {−1, 0, 1}``
      (``action_values`` then rows of two numbers, ``[[τ₁, τ₂], ...]``).
    - ``reset(seed=..., options=...)``: a seed reseeds the Rust generator (copy ``i`` of a
      vector environment gets ``seed + i``); the first state is drawn from ``initial``:
      ``"default"`` — the system's own distribution (the motor: uniform over its state box;
      the pendulum: hanging down at rest, ``[−π, 0]``; the car: at rest at the bottom,
      ``[−0.5, 0]``; a finite system: uniform over its
      initial states, e.g. the cleaning robot's ``{1, …, 4}``, a gridworld's start cell),
      ``"test"`` — the literature's test state, ``"evaluation"`` — uniform over the preset's
      evaluation set (continuous systems). ``options={"initial": ...}`` chooses for one reset,
      ``options={"state": x}`` starts in ``x``.
    - ``step(action)`` returns ``(observation, reward, terminated, truncated, info)`` with the
      library's reward; ``terminated`` when a terminal state is reached; the step limit of the
      registered environments (``max_episode_steps``) truncates. Stepping after an episode
      ended starts the next one (the observation of a new first state, reward 0).
    - Finite systems expose their model as ``P`` in the toy-text format
      ``{s: {a: [(p, s', r, terminated)]}}`` and as a FiniteMdp through :meth:`to_mdp`.
    - ``render_mode="rgb_array"``: :meth:`render` draws the state (:mod:`rlcontrol.envs.render`).
    - Environments pickle and deep-copy with their generators: a copy continues identically.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        system: Union[str, FiniteMdp] = "dc-motor",
        *,
        discrete_actions: bool = False,
        action_values: Optional[Sequence[Any]] = None,
        initial: str = "default",
        render_mode: Optional[str] = None,
        **parameters: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InvalidInputError(
                f"render_mode = {render_mode!r}; expected one of {self.metadata['render_modes']} or None"
            )
        self._core = make_core(system, 1, None, discrete_actions, action_values, initial, parameters)
        self.observation_space, self.action_space = spaces_of(self._core)
        self.render_mode = render_mode
        self._seeded = False
        self._model: Optional[Dict[int, Dict[int, List[Tuple[float, int, float, bool]]]]] = None
        self._names: Optional[List[str]] = None
        if self._core.is_finite:
            self._names = self._core.finite_mdp().state_names
        self.reward_range = self._core.reward_range

    # ---- the Gymnasium interface ----

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Observation, Dict[str, Any]]:
        """Starts an episode (see the class's docstring for ``seed`` and ``options``)."""
        # Checked before Gymnasium sees it, so that a bad seed is refused by name.
        folded = None if seed is None else seed_value(seed)
        super().reset(seed=seed)
        if folded is not None:
            self._core.seed(0, folded)
        elif not self._seeded:
            # Unseeded: a seed from Gymnasium's generator (itself seeded from the OS).
            self._core.seed(0, int(self.np_random.integers(0, 2**63)))
        self._seeded = True
        initial, state = _reset_options(options)
        observation = self._core.reset(0, initial=initial, state=state)
        return observation, {}

    def step(self, action: Any) -> Tuple[Observation, float, bool, bool, Dict[str, Any]]:
        """Applies ``action``: ``(observation, reward, terminated, truncated, info)``."""
        observation, reward, terminated, _ = self._core.step_one(action)
        return observation, reward, terminated, False, {}

    def render(self) -> Optional[np.ndarray]:
        """The current state as an RGB array ``(H, W, 3)`` of uint8 (``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            gym.logger.warn(
                "render() was called without a render mode; make the environment with "
                'render_mode="rgb_array"'
            )
            return None
        return picture(self._core, self._core.observation(0), self._names)

    # ---- the model ----

    @property
    def P(self) -> Dict[int, Dict[int, List[Tuple[float, int, float, bool]]]]:
        """The model in Gymnasium's toy-text format ``{s: {a: [(p, s', r, terminated)]}}``
        (finite systems; ``terminated`` says that ``s'`` is terminal)."""
        if self._model is None:
            self._model = self._core.toy_text_model()
        return self._model

    def to_mdp(self) -> FiniteMdp:
        """The :class:`rlcontrol.FiniteMdp` this environment simulates (finite systems)."""
        return self._core.finite_mdp()

    # ---- what the system says about itself ----

    @property
    def gamma(self) -> float:
        """The system's discount factor ``γ``."""
        return self._core.gamma

    @property
    def action_values(self) -> List[Any]:
        """The discrete actions (``discrete_actions=True``; voltages, or the arm's torque
        pairs as lists of two floats); empty otherwise."""
        return self._core.action_values if self._core.discrete_actions else []

    @property
    def test_state(self) -> Observation:
        """The literature's test state (an index, or ``[α, α̇]`` as a float64 array)."""
        state = self._core.test_state
        return state if self._core.is_finite else np.array(state, dtype=np.float64)

    @property
    def evaluation_states(self) -> np.ndarray:
        """The preset's evaluation set of a continuous system, float64 ``(n, D)``."""
        dimension = len(self._core.state_bounds[0]) if not self._core.is_finite else 2
        return np.array(self._core.evaluation_states, dtype=np.float64).reshape(-1, dimension)

    def __getstate__(self) -> Dict[str, Any]:
        state = self.__dict__.copy()
        state["_model"] = None  # rebuilt on demand
        return state


def _reset_options(options: Optional[Dict[str, Any]]) -> Tuple[Optional[str], Any]:
    if not options:
        return None, None
    unknown = [key for key in options if key not in RESET_OPTIONS and key != "reset_mask"]
    if unknown:
        raise InvalidInputError(
            f"unknown reset option {unknown[0]!r}; expected {', '.join(RESET_OPTIONS)}"
        )
    return options.get("initial"), options.get("state")

