"""A vector of rlcontrol environments stepped in one Rust call (``rlcontrol.vector.make``).

``rlcontrol.vector.make("DCMotor-v0", num_envs=256)`` is a ``gymnasium.vector.VectorEnv`` of
256 copies of the registered environment: every :meth:`~RustVectorEnv.step` applies one
action per copy in Rust (the library's ``VectorEnvironment``) with the interpreter released,
and returns NumPy arrays. It behaves as Gymnasium's ``SyncVectorEnv`` over
``gymnasium.make("rlcontrol/DCMotor-v0")`` copies does, bit for bit:

- ``reset(seed=s)`` seeds copy ``i`` with ``s + i`` (a list gives one seed per copy, ``None``
  entries continuing their copy's generator); ``options={"reset_mask": mask}`` resets only the
  masked copies, ``options={"initial": ...}`` draws the first states as
  :class:`rlcontrol.envs.SystemEnv` describes;
- next-step autoreset (``metadata["autoreset_mode"]``, Gymnasium's default): the step after a
  copy's episode ended (terminated, or truncated by ``max_episode_steps``) resets that copy,
  ignores its action and returns its new first observation with reward 0 and both flags false;
- ``truncated`` is set on the step that reaches ``max_episode_steps``, also when that step
  terminates, as Gymnasium's time limit does;
- ``info`` is an empty dict.

Observations are float64 ``(N, D)`` for a continuous system (``D = 2`` for the DC motor and
the pendulum, 4 for the cart-pole), int64 ``(N,)`` for the
finite systems; actions float64 ``(N, 1)`` (voltages), ``(N, 2)`` (the robot arm's torques)
or int64 ``(N,)`` (discrete actions).
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import gymnasium as gym
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ._rlcontrol import FiniteMdp, InvalidInputError
from ._seeds import count_value, seed_value
from .envs import DROP_INS, ENVIRONMENTS, NAMESPACE
from .envs.core import make_core, picture, spaces_of

__all__ = ["RustVectorEnv", "make"]


def make(
    env_id: str,
    num_envs: int = 1,
    *,
    max_episode_steps: Optional[int] = None,
    copy: bool = True,
    **kwargs: Any,
) -> "RustVectorEnv":
    """``num_envs`` copies of the registered environment ``env_id`` (``"DCMotor-v0"`` or
    ``"rlcontrol/DCMotor-v0"``), stepped in Rust.

    ``max_episode_steps`` defaults to the registered limit; the other keywords are those of
    :class:`rlcontrol.envs.SystemEnv` (``discrete_actions=True``, a system's parameters, ...).
    """
    name = env_id[len(NAMESPACE) + 1 :] if env_id.startswith(NAMESPACE + "/") else env_id
    if name not in ENVIRONMENTS:
        known = ", ".join(ENVIRONMENTS)
        raise InvalidInputError(f"unknown environment {env_id!r}; rlcontrol has {known}")
    if name in DROP_INS:
        # A Gymnasium name means Gymnasium's environment, which this vector does not step.
        library_form = {"CartPole-v1": "CartPoleForce-v0", "MountainCar-v0": "MountainCarForce-v0", "Acrobot-v1": "AcrobotTorque-v0"}[name]
        raise InvalidInputError(
            f"{env_id!r} is the drop-in for Gymnasium's {name}: vectorize it with "
            f"gymnasium.make_vec('rlcontrol/{name}', num_envs); the library's system stepped "
            f"in Rust is {library_form!r} (discrete_actions=True for Gymnasium's actions)"
        )
    system, limit = ENVIRONMENTS[name]
    return RustVectorEnv(
        system,
        num_envs,
        max_episode_steps=limit if max_episode_steps is None else max_episode_steps,
        copy=copy,
        **kwargs,
    )


class RustVectorEnv(VectorEnv):
    """``num_envs`` copies of one of rlcontrol's systems, stepped together in Rust.

    ``RustVectorEnv(system, num_envs, *, max_episode_steps=None, discrete_actions=False,
    action_values=None, initial="default", render_mode=None, copy=True, **parameters)``:
    ``system`` as for :class:`rlcontrol.envs.SystemEnv`; ``max_episode_steps=None`` never
    truncates. With ``copy=False`` the returned arrays are the environment's own buffers,
    overwritten by the next step.
    """

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        system: Union[str, FiniteMdp],
        num_envs: int,
        *,
        max_episode_steps: Optional[int] = None,
        discrete_actions: bool = False,
        action_values: Optional[Sequence[Any]] = None,
        initial: str = "default",
        render_mode: Optional[str] = None,
        copy: bool = True,
        **parameters: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InvalidInputError(
                f"render_mode = {render_mode!r}; expected one of {self.metadata['render_modes']} or None"
            )
        num_envs = count_value(num_envs, "num_envs")
        self._core = make_core(
            system, int(num_envs), max_episode_steps, discrete_actions, action_values, initial, parameters
        )
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.copy = copy
        self.single_observation_space, self.single_action_space = spaces_of(self._core)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        n = self.num_envs
        finite = self._core.is_finite
        shape = (n,) if finite else (n, len(self._core.state_bounds[0]))
        self._observations = np.zeros(shape, dtype=np.int64 if finite else np.float64)
        self._rewards = np.zeros(n, dtype=np.float64)
        self._terminations = np.zeros(n, dtype=np.bool_)
        self._truncations = np.zeros(n, dtype=np.bool_)
        self._discrete = self._core.num_actions is not None
        self._seeded = False
        self._reset_done = False
        self._names: Optional[List[str]] = self._core.finite_mdp().state_names if finite else None

    def reset(
        self,
        *,
        seed: Optional[Union[int, Sequence[Optional[int]]]] = None,
        options: Optional[Dict[str, Any]] = None,
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Resets the copies (all, or those of ``options["reset_mask"]``)."""
        n = self.num_envs
        if seed is None:
            seeds: List[Optional[int]] = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [seed_value(int(seed) + i) for i in range(n)]  # refused by name first
            super().reset(seed=int(seed))
        elif isinstance(seed, (list, tuple, np.ndarray)):
            seeds = [None if s is None else seed_value(s) for s in seed]
            if len(seeds) != n:
                raise InvalidInputError(f"{len(seeds)} seeds for {n} environments")
        else:
            raise InvalidInputError(
                f"seed = {seed!r}: expected a non-negative integer, a list of one per copy, or None"
            )
        if not self._seeded and seed is None:
            # Unseeded: copy i gets s + i for a seed s drawn from the operating system.
            base = int(np.random.SeedSequence().generate_state(1, np.uint64)[0] >> np.uint64(1))
            seeds = [base + i for i in range(n)]
        self._seeded = True
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        initial = options.pop("initial", None)
        if options:
            raise InvalidInputError(
                f"unknown reset option {next(iter(options))!r}; expected reset_mask or initial"
            )
        if mask is None:
            mask = np.ones(n, dtype=np.bool_)
        else:
            mask = np.asarray(mask)
            if mask.shape != (n,) or mask.dtype != np.bool_:
                raise InvalidInputError(f"reset_mask must be a bool array of shape ({n},)")
        for i in range(n):
            if not mask[i]:
                continue
            if seeds[i] is not None:
                self._core.seed(i, int(seeds[i]))
            self._core.reset(i, initial=initial)
        self._core.observations(self._observations)
        self._reset_done = True
        observations = self._observations.copy() if self.copy else self._observations
        return observations, {}

    def step(
        self, actions: Any
    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        """Steps every copy (next-step autoreset): observations, rewards, terminations,
        truncations and an empty info dict."""
        if not self._reset_done:
            raise gym.error.ResetNeeded("call reset before step (as Gymnasium's SyncVectorEnv)")
        actions = self._action_array(actions)
        self._core.step(
            actions, self._observations, self._rewards, self._terminations, self._truncations
        )
        if self.copy:
            return (
                self._observations.copy(),
                self._rewards.copy(),
                self._terminations.copy(),
                self._truncations.copy(),
                {},
            )
        return self._observations, self._rewards, self._terminations, self._truncations, {}

    def _action_array(self, actions: Any) -> np.ndarray:
        """The actions as the Rust step reads them: int64 indices (a float must be a whole
        number: 1.7 or NaN is refused, not truncated) or float64 values."""
        given = np.asarray(actions)
        if not self._discrete:
            return np.ascontiguousarray(given, dtype=np.float64)
        if given.dtype.kind == "f":
            whole = np.isfinite(given) & (given == np.round(given))
            if not np.all(whole):
                i = int(np.argmin(whole.ravel()))
                raise InvalidInputError(
                    f"action {given.ravel()[i]!r} of environment {i} is not an index of "
                    f"{self.single_action_space}"
                )
        elif given.dtype.kind not in "iub":
            raise InvalidInputError(f"actions of dtype {given.dtype}: expected integer indices")
        return np.ascontiguousarray(given, dtype=np.int64)

    def render(self) -> Optional[Tuple[np.ndarray, ...]]:
        """One RGB picture per copy (``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            gym.logger.warn('render() was called without a render mode; use render_mode="rgb_array"')
            return None
        return tuple(
            picture(self._core, self._core.observation(i), self._names) for i in range(self.num_envs)
        )

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release: the copies live in the Rust object."""
