"""rlcontrol's learners on any Gymnasium environment (``pip install "rlcontrol[gym]"``).

::

    import gymnasium, rlcontrol.gym
    env = gymnasium.make("FrozenLake-v1", is_slippery=False)
    learned = rlcontrol.gym.learn(env, "q-learning", seed=0, episodes=2000, alpha=0.5)
    learned.policy(0), learned.q.shape                  # an action; the (S, A) table
    rlcontrol.gym.evaluate(env, learned.policy, episodes=100, seed=0).mean_return
    exact = rlcontrol.QIteration().solve(rlcontrol.gym.to_mdp(env, gamma=0.99))

    # stable-baselines3's vocabulary, on the same learners:
    model = rlcontrol.gym.Model(env, "q-learning", seed=0, alpha=0.5, random_ties=True)
    model.learn(total_timesteps=20_000, progress_bar=True)
    action, _ = model.predict(0)                        # or a batch: model.predict([0, 4, 8])
    model.save("frozen_lake.json")                      # JSON, not pickle
    model = rlcontrol.gym.Model.load("frozen_lake.json", env=env)
    mean, std = rlcontrol.gym.evaluate_policy(model, env, n_eval_episodes=100)

- :func:`learn` runs a learner of the library on the environment. The online learners are
  the library's own, every tabular learner of ``rlcontrol learn`` (``q-learning``, ``sarsa``,
  ``expected-sarsa``, ``q-lambda``, ``sarsa-lambda``, ``replay`` (experience replay),
  ``dyna-q``, ``mc-policy-iteration``, ``optimistic-mc``), driven in Rust by the library's
  learning loop, which calls the Python environment's ``reset`` and ``step``
  (:mod:`rlcontrol._rlcontrol`'s adapter implements the library's ``System`` trait over it):
  a Q-table on ``Discrete`` observations; on ``Box`` observations the same rules (all but the
  Monte Carlo methods, which have no approximate form; Dyna-Q as the library's
  ``approx-dyna``, with a learned LLR model) with a linear approximator over a basis of the
  observation box (its declared bounds, or ``low`` and ``high``; an unbounded coordinate,
  such as CartPole's velocities, gets the range the random policy visits). The offline
  methods (``fitted-q-iteration``, ``lspi``) fit a Q-function to samples from :func:`collect`.
- ``gamma = 1`` (undiscounted returns) is accepted by the online learners: every episode of
  theirs ends, terminated or truncated at the step limit (the environment is episodic). On an
  environment that only ever truncates, the values of the TD rules grow with the episodes
  then (they bootstrap across the truncation); the offline fits need ``gamma < 1``.
- Actions: a ``Discrete`` action space as it is; a ``Box`` one discretized by ``actions`` (a
  count of evenly spaced values per dimension, or the list of actions).
- :func:`collect` gathers transition samples with the uniformly random policy;
  :func:`evaluate` runs a policy (episode returns and lengths); :func:`to_mdp` turns a
  toy-text environment's model ``P`` into a :class:`rlcontrol.FiniteMdp` for exact DP.

stable-baselines3's conveniences, in its vocabulary, on top of these (not a second
implementation):

- ``learn(..., total_timesteps=N)``: a step budget; the run stops at the **end of the episode**
  in which the N-th step is taken (so it takes at least N steps, and at most N plus one
  episode's length less one), or after ``trials`` episodes if that comes first;
- ``callback=``: a :class:`BaseCallback` (or a list of them, or a function ``f(locals_,
  globals_)``) called after every **episode** (SB3: after every step), which stops the run by
  returning ``False``; ``self.locals`` holds the episode's return and length;
- ``progress_bar=True``: a tqdm bar when tqdm is installed, else one plain line on stderr;
- ``logger=``: a :class:`Logger` from :func:`configure` (``"csv"``: SB3's ``progress.csv``, one
  row per episode; ``"tensorboard"`` when ``torch.utils.tensorboard`` or ``tensorboardX`` is
  importable, skipped silently otherwise; ``"stdout"``);
- :meth:`Learned.predict` (one observation or a batch, SB3's ``(action, state)``),
  :meth:`Learned.save` and :meth:`Learned.load` (a documented JSON file, see
  :mod:`rlcontrol.gym._files`: the settings, the actions, and the Q-table as exact floats or
  the Q-function in the library's serde form; a ``format`` and a ``version``, another kind of
  file refused), :class:`Model` (``Model(env, algorithm, **settings).learn(...)`` returns the
  model) and :func:`evaluate_policy` (SB3's ``(mean, std)``, or the lists).

Seeds: the environment is reset with ``seed`` at the first episode only (Gymnasium's
convention); the learner's generator is derived from the same seed, so a run is reproducible.
The episode's step limit is the environment's ``TimeLimit`` (``max_episode_steps``); give
``max_steps`` for an environment without one.
"""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
from gymnasium import spaces

from .. import _rlcontrol
from .._rlcontrol import GymQFunction, InvalidInputError
from .._seeds import count_value, real_value, seed_value
from ._callbacks import BaseCallback, CallbackList, ConvertCallback, EpisodeHooks, MaybeCallback, ProgressBar, as_callback
from ._logger import Logger, configure

__all__ = [
    "OFFLINE",
    "ONLINE",
    "ON_BOXES",
    "BaseCallback",
    "CallbackList",
    "ConvertCallback",
    "Evaluation",
    "GreedyPolicy",
    "GymQFunction",
    "Learned",
    "Logger",
    "Model",
    "Samples",
    "action_list",
    "collect",
    "configure",
    "evaluate",
    "evaluate_policy",
    "learn",
    "to_mdp",
]

#: The online learners: every tabular learner of the library (``rlcontrol learn
#: --algorithm``): the TD rules, experience replay, Dyna-Q and the Monte Carlo methods.
ONLINE = (
    "q-learning",
    "sarsa",
    "expected-sarsa",
    "q-lambda",
    "sarsa-lambda",
    "replay",
    "dyna-q",
    "mc-policy-iteration",
    "optimistic-mc",
)
#: The online learners with a form on ``Box`` observations (a linear approximator): all but
#: the Monte Carlo methods (Dyna-Q as the library's ``approx-dyna``).
ON_BOXES = ONLINE[:7]
#: The offline fits on collected samples.
OFFLINE = ("fitted-q-iteration", "lspi")

#: The library's defaults on any Gymnasium environment (trials, gamma, RBF centres per
#: observation coordinate, samples of the offline fits, seed): ``rlcontrol.experiment.presets``.
PRESET: Dict[str, Any] = _rlcontrol.gym_preset()

#: The basis of a linear approximator on Box observations when none is given: normalized
#: Gaussian RBFs, the preset's centres per dimension (9).
DEFAULT_CENTRES: int = int(PRESET["rbf_centres"])


@dataclass
class Samples:
    """Transition samples for the offline fits: ``x`` ``(n, D)``, ``u`` int64 ``(n,)`` (action
    indices), ``r`` ``(n,)``, ``x_next`` ``(n, D)``, ``terminal`` bool ``(n,)`` (``x_next``
    ends the episode: terminated, not merely truncated); ``actions`` lists what each index
    passes to ``env.step``."""

    x: np.ndarray
    u: np.ndarray
    r: np.ndarray
    x_next: np.ndarray
    terminal: np.ndarray
    actions: List[Any] = field(default_factory=list)

    def __len__(self) -> int:
        return int(self.u.shape[0])


@dataclass
class Evaluation:
    """What :func:`evaluate` returns: one return (sum of rewards) and one length per episode,
    and whether each ended in a terminal state."""

    returns: np.ndarray
    lengths: np.ndarray
    terminated: np.ndarray

    @property
    def mean_return(self) -> float:
        """The mean of the returns."""
        return float(np.mean(self.returns))


@dataclass
class Learned:
    """What :func:`learn` returns.

    - ``q``: the Q-table ``(S, A)`` (Discrete observations) or a
      :class:`QFunction` (``GymQFunction`` is the same class; callable on observations:
      ``q(x)`` → ``(A,)``);
    - ``policy``: the greedy policy, callable on an observation, returning the action to pass
      to ``env.step`` (``policy.index`` gives the action's index);
    - ``actions``: what each action index passes to ``env.step``;
    - online learners: ``returns``, ``lengths`` (one per episode), ``steps``, ``termination``
      (``iteration-limit`` when every trial ran, else ``stopped``) and ``stopped_by``
      (``"total_timesteps"``, ``"callback"`` or None);
    - offline fits: ``samples``, ``iterations``, ``residuals`` and ``termination``;
    - ``settings``: the learner's settings as the library used them (its preset with the
      keywords given on top; the keywords given, for the offline fits);
    - ``gamma``, ``seed``, ``observation_space``, ``action_space``: what it learned with;
    - ``exploration_rate``: the probability of a random action of ``predict(...,
      deterministic=False)`` (SB3's DQN's rule; 0.05 by default).

    ``predict``, ``save`` and ``load`` are stable-baselines3's (see the module's docstring).
    """

    algorithm: str
    q: Any
    policy: "GreedyPolicy"
    actions: List[Any]
    returns: Optional[np.ndarray] = None
    lengths: Optional[np.ndarray] = None
    steps: int = 0
    samples: Optional[Samples] = None
    iterations: int = 0
    residuals: Optional[np.ndarray] = None
    termination: Optional[str] = None
    settings: Optional[Dict[str, Any]] = None
    stopped_by: Optional[str] = None
    gamma: Optional[float] = None
    seed: Optional[int] = None
    observation_space: Any = None
    action_space: Any = None
    exploration_rate: float = 0.05
    _rng: Optional[np.random.Generator] = field(default=None, repr=False, compare=False)

    @property
    def rng(self) -> np.random.Generator:
        """The generator of ``predict(..., deterministic=False)`` (seeded with ``seed``)."""
        if self._rng is None:
            self._rng = np.random.default_rng(self.seed)
        return self._rng

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> Tuple[Any, Any]:
        """stable-baselines3's ``predict``: ``(action, state)`` for one observation (the
        action to pass to ``env.step``: an ``np.int64`` for a ``Discrete`` action space, an
        array for a ``Box`` one), or ``(actions, state)`` for a batch (one more leading axis
        than an observation, SB3's rule). ``state`` is returned as given and
        ``episode_start`` ignored (no recurrent state). ``deterministic=True`` (the default
        here; SB3's is ``False``) is :attr:`policy`, the greedy action; ``False`` takes a
        uniformly random action with probability ``exploration_rate``."""
        from ._sb3 import predict

        return predict(self, observation, state, episode_start, deterministic)

    def save(self, path: Any) -> None:
        """Writes the learned model to ``path`` as JSON (the format of
        :mod:`rlcontrol.gym._files`: settings, actions, the Q-table as exact floats or the
        Q-function in the library's serde form; never pickle)."""
        from ._sb3 import save

        save(self, path)

    @classmethod
    def load(cls, path: Any, env: Any = None) -> "Learned":
        """The model saved in ``path``; ``env``, if given, must have its observation and action
        spaces. A file of another kind (not JSON, another ``format``, a ``version`` this
        package does not read) raises :class:`rlcontrol.InvalidInputError`."""
        from ._sb3 import load

        return load(path, env)[0]


class GreedyPolicy:
    """The greedy policy of a Q-table or Q-function (ties to the first action)."""

    def __init__(self, q: Any, actions: Sequence[Any], tabular: bool) -> None:
        self.q = q
        self.actions = list(actions)
        self.tabular = tabular

    def index(self, observation: Any) -> int:
        """The index of the greedy action in ``observation``."""
        if self.tabular:
            return int(np.argmax(self.q[int(observation)]))
        return int(self.q.greedy(np.asarray(observation, dtype=np.float64).reshape(1, -1))[0])

    def __call__(self, observation: Any) -> Any:
        return self.actions[self.index(observation)]


def action_list(action_space: spaces.Space, actions: Union[None, int, Sequence[Any]] = None) -> List[Any]:
    """What each discrete action index passes to ``env.step``: a ``Discrete(n, start)`` space's
    values; for a ``Box``, ``actions`` values evenly spaced per dimension (their grid) or the
    given list of actions."""
    if isinstance(action_space, spaces.Discrete):
        if actions is not None:
            raise InvalidInputError("actions applies to Box action spaces (a Discrete one is used as it is)")
        start = int(action_space.start)
        return [start + j for j in range(int(action_space.n))]
    if not isinstance(action_space, spaces.Box):
        raise InvalidInputError(
            f"the action space {action_space} is neither Discrete nor Box"
        )
    if actions is None:
        raise InvalidInputError(
            "a Box action space needs actions: a count per dimension (actions=5) or a list of actions"
        )
    shape, dtype = action_space.shape, action_space.dtype
    if isinstance(actions, (int, np.integer)) and not isinstance(actions, bool):
        if actions < 1:
            raise InvalidInputError(f"actions = {actions}; expected at least 1")
        low, high = action_space.low.ravel(), action_space.high.ravel()
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            raise InvalidInputError("the action box is unbounded; give the list of actions")
        axes = [np.linspace(lo, hi, int(actions)) for lo, hi in zip(low, high)]
        return [np.array(point, dtype=dtype).reshape(shape) for point in itertools.product(*axes)]
    chosen = []
    for a in actions:
        value = np.array(a, dtype=dtype).reshape(shape)
        if not action_space.contains(value):
            raise InvalidInputError(f"action {a!r} is outside the action space {action_space}")
        chosen.append(value)
    if not chosen:
        raise InvalidInputError("actions is empty")
    return chosen


#: A declared observation bound beyond this magnitude (or infinite) is not a range to lay a
#: basis over: Gymnasium's CartPole-v1 declares its velocities unbounded (float32's largest
#: value in some versions).
UNBOUNDED = 1e6

#: Random-policy steps observed to estimate the range of an unbounded coordinate.
RANGE_STEPS = 2000


def _observation_bounds(
    env: Any,
    low: Optional[Sequence[float]],
    high: Optional[Sequence[float]],
    seed: int = 0,
    max_steps: Optional[int] = None,
    reset_options: Optional[Dict[str, Any]] = None,
):
    """The box a basis is laid over: ``low``/``high`` where given, else the observation
    space's bounds; a coordinate whose declared bound is infinite or beyond ``UNBOUNDED`` gets
    the range the uniformly random policy visits over ``RANGE_STEPS`` steps (seeded with
    ``seed``), widened by a tenth of its width on each side."""
    space = env.observation_space
    if not isinstance(space, spaces.Box):
        raise InvalidInputError(f"the observation space {space} is neither Discrete nor Box")
    size = int(np.prod(space.shape))
    lo = np.asarray(space.low, dtype=np.float64).ravel() if low is None else np.asarray(low, dtype=np.float64).ravel()
    hi = np.asarray(space.high, dtype=np.float64).ravel() if high is None else np.asarray(high, dtype=np.float64).ravel()
    if lo.shape != hi.shape or lo.size != size:
        raise InvalidInputError(f"low and high need {size} values each (the observation's size)")
    unbounded = ~(np.isfinite(lo) & np.isfinite(hi) & (np.abs(lo) <= UNBOUNDED) & (np.abs(hi) <= UNBOUNDED))
    given = np.zeros(size, dtype=bool) if low is None and high is None else np.ones(size, dtype=bool)
    if np.any(unbounded & given):
        raise InvalidInputError("low and high must be finite numbers (at most 1e6 in magnitude)")
    if np.any(unbounded):
        seen = collect(env, RANGE_STEPS, seed=seed, max_steps=max_steps, reset_options=reset_options)
        visited = np.vstack([seen.x, seen.x_next])
        v_low, v_high = visited.min(axis=0), visited.max(axis=0)
        margin = np.maximum(0.1 * (v_high - v_low), 1e-6)
        lo = np.where(unbounded, v_low - margin, lo)
        hi = np.where(unbounded, v_high + margin, hi)
    if not np.all(lo < hi):
        k = int(np.argmin(lo < hi))
        raise InvalidInputError(
            f"the observation box needs low < high; coordinate {k} has [{lo[k]}, {hi[k]}] (give low= and high=)"
        )
    return lo.tolist(), hi.tolist()


def _step_limit(env: Any, max_steps: Optional[int]) -> int:
    limit = getattr(getattr(env, "spec", None), "max_episode_steps", None)
    if max_steps is None:
        if limit is None:
            raise InvalidInputError(
                "the environment has no TimeLimit (max_episode_steps); give max_steps"
            )
        return int(limit)
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise InvalidInputError(f"max_steps = {max_steps!r}; expected an integer of at least 1")
    if limit is not None and max_steps > limit:
        raise InvalidInputError(
            f"max_steps = {max_steps} exceeds the environment's TimeLimit of {limit} steps"
        )
    return int(max_steps)


def _online_settings(settings: Dict[str, Any]) -> Dict[str, Any]:
    """Keywords → the library's settings object: ``alpha`` and ``epsilon`` as numbers or
    schedules, ``lambda_`` for ``lambda``, ``random_ties`` (break ties of the greedy action at
    random: with a table of zeros and a sparse reward, ties to the first action may never
    find the reward), ``exploration`` as the library's."""
    out = dict(settings)
    random_ties = out.pop("random_ties", None)
    if "lambda_" in out:
        out["lambda"] = out.pop("lambda_")
    # Numbers are read by the library as constant schedules (and ε-greedy for exploration).
    if "epsilon" in out:
        if "exploration" in out:
            raise InvalidInputError("give epsilon or exploration, not both")
        out["exploration"] = {"kind": "epsilon-greedy", "epsilon": out.pop("epsilon")}
    if random_ties is not None:
        # Merged over the preset's exploration: its ε stays unless one is given.
        exploration = out.setdefault("exploration", {"kind": "epsilon-greedy"})
        exploration["random_ties"] = bool(random_ties)
    return out


def _basis(basis: Union[None, str, Dict[str, Any]], dimension: int, algorithm: str = "") -> Dict[str, Any]:
    if basis is None:
        if algorithm == "fitted-q-iteration":
            # The library's default regressor of fitted Q-iteration (LLR, K = 10).
            return {"kind": "llr"}
        return {"kind": "rbf", "centres": [DEFAULT_CENTRES] * dimension}
    if isinstance(basis, str):
        return {"kind": basis}
    return dict(basis)


def learn(
    env: Any,
    algorithm: str = "q-learning",
    *,
    seed: int = int(PRESET["seed"]),
    trials: Optional[int] = None,
    episodes: Optional[int] = None,
    total_timesteps: Optional[int] = None,
    callback: MaybeCallback = None,
    progress_bar: bool = False,
    logger: Optional[Logger] = None,
    gamma: float = float(PRESET["gamma"]),
    max_steps: Optional[int] = None,
    actions: Union[None, int, Sequence[Any]] = None,
    basis: Union[None, str, Dict[str, Any]] = None,
    low: Optional[Sequence[float]] = None,
    high: Optional[Sequence[float]] = None,
    samples: Union[None, int, Samples] = None,
    reset_options: Optional[Dict[str, Any]] = None,
    **settings: Any,
) -> Learned:
    """Learns a Q-function of ``env`` with ``algorithm`` (see the module's docstring).

    ``trials``: trials (episodes) of an online learner (default: the preset's 500, or as many
    as ``total_timesteps`` allows; ``episodes`` is an alias); ``total_timesteps``: a step
    budget — the run stops at the end of the episode in which it is reached (SB3's name);
    ``callback``: a :class:`BaseCallback`, a list of them or a function ``f(locals_,
    globals_)``, called after every episode, ``False`` stopping the run; ``progress_bar``:
    tqdm's bar (a plain line without tqdm); ``logger``: a :class:`Logger` (:func:`configure`)
    getting one row per episode. ``gamma``: the discount, ``γ ∈ [0, 1]`` for the online
    learners (``γ = 1``: undiscounted, as every episode ends) and ``[0, 1)`` for the fits;
    ``max_steps``: the step limit of an episode (default: the TimeLimit's); ``actions``: the
    discretization of a Box action space; ``basis``: the approximator of Box observations, as
    the library names it (``{"kind": "rbf", "centres": [9, 9]}``, ``"tiles"`` with ``tiles``
    and ``tilings``, ``triangular``, ``polynomial``, ``fourier``; for the offline fits also
    ``llr`` and ``extra-trees``) over ``[low, high]`` (default: the observation space's
    bounds); ``samples``: the offline fits' samples (a :class:`Samples`, or how many to
    :func:`collect`, default 10000); ``reset_options``: passed to every ``env.reset``.
    Other keywords are the algorithm's settings: ``alpha`` and ``epsilon`` (numbers or the
    library's schedules), ``random_ties``, ``lambda_``, ``initial_q``, ``planning_steps``,
    ``trials_per_evaluation``, ... for the online learners; ``tolerance``,
    ``max_iterations``, ``ridge``, ... for the offline ones. Settings not given are the
    library's presets: the tabular learner's on ``Discrete`` observations (those of
    ``rlcontrol learn cleaning-robot --algorithm q-learning``), the approximate learner's on
    ``Box`` ones (those of ``rlcontrol learn dc-motor --algorithm approx-q-learning``);
    ``Learned.settings`` shows them.
    """
    if trials is not None and episodes is not None:
        raise InvalidInputError("give trials or episodes (its alias), not both")
    count = trials if trials is not None else episodes
    if total_timesteps is not None:
        total_timesteps = count_value(total_timesteps, "total_timesteps")
    if count is None:
        # Every episode takes a step at least: the budget ends the run within as many episodes.
        count = total_timesteps if total_timesteps is not None else int(PRESET["trials"])
    count = count_value(count, "trials" if episodes is None else "episodes")
    seed = seed_value(seed)
    if max_steps is not None:
        max_steps = count_value(max_steps, "max_steps")
    action_values = action_list(env.action_space, actions)
    if algorithm in OFFLINE:
        if total_timesteps is not None or callback is not None or progress_bar or logger is not None:
            raise InvalidInputError(
                "total_timesteps, callback, progress_bar and logger apply to the online learners, not to the offline fits"
            )
        return _fit(env, algorithm, seed, gamma, max_steps, action_values, actions, basis, low, high, samples, reset_options, settings)
    if algorithm not in ONLINE:
        raise InvalidInputError(
            f"unknown algorithm {algorithm!r}; expected one of {', '.join(ONLINE + OFFLINE)}"
        )
    if samples is not None:
        raise InvalidInputError("samples applies to the offline fits (fitted-q-iteration, lspi)")
    limit = _step_limit(env, max_steps)
    options = _online_settings(settings)
    common: Dict[str, Any] = dict(
        gamma=real_value(gamma, "gamma"),
        trials=int(count),
        max_steps=limit,
        seed=int(seed),
        actions=action_values,
        reset_options=reset_options,
        total_timesteps=total_timesteps,
    )
    observations = env.observation_space
    if isinstance(observations, spaces.Discrete):
        if basis is not None or low is not None or high is not None:
            raise InvalidInputError("basis, low and high apply to Box observations")
        if int(observations.start) != 0:
            raise InvalidInputError("Discrete observations must start at 0")
        tabular = True
        # initial_q stays among the settings: the library's learner starts from it.
        shape: Dict[str, Any] = dict(states=int(observations.n))
    else:
        if algorithm not in ON_BOXES:
            raise InvalidInputError(
                f"{algorithm} learns a table: Discrete observations only (on Box observations: {', '.join(ON_BOXES)})"
            )
        if float(options.pop("initial_q", 0.0)) != 0.0:
            raise InvalidInputError("initial_q applies to Q-tables (an approximator starts from θ = 0)")
        lo, hi = _observation_bounds(env, low, high, seed, max_steps, reset_options)
        tabular = False
        shape = dict(low=lo, high=hi, basis=json.dumps(_basis(basis, len(lo))))
    hooks = as_callback(callback)
    if hooks is not None:
        if hooks.model is None and hooks.training_env is None:
            hooks.init_callback(None, env, logger)
        elif hooks.logger is None:
            hooks.logger = logger
        hooks.on_training_start(
            {"env": env, "algorithm": algorithm, "total_timesteps": total_timesteps, "trials": count}, globals()
        )
    bar = ProgressBar(total_timesteps, int(count)) if progress_bar else None
    watched = hooks is not None or bar is not None or logger is not None
    on_episode = EpisodeHooks(hooks, logger, bar) if watched else None
    try:
        result = _rlcontrol._gym_learn(
            env, algorithm, json.dumps(options), on_episode=on_episode, **shape, **common
        )
    finally:
        if bar is not None:
            bar.close()
    if hooks is not None:
        hooks.on_training_end()
    q = result["q"]
    return Learned(
        algorithm=algorithm,
        q=q,
        policy=GreedyPolicy(q, action_values, tabular),
        actions=action_values,
        returns=np.asarray(result["returns"], dtype=np.float64),
        lengths=np.asarray(result["lengths"], dtype=np.int64),
        steps=int(result["steps"]),
        settings=dict(result["settings"]),
        termination=str(result["termination"]),
        stopped_by=result["stopped_by"],
        gamma=real_value(gamma, "gamma"),
        seed=int(seed),
        observation_space=env.observation_space,
        action_space=env.action_space,
    )


def _fit(env, algorithm, seed, gamma, max_steps, action_values, actions, basis, low, high, samples, reset_options, settings) -> Learned:
    if isinstance(env.observation_space, spaces.Discrete):
        raise InvalidInputError(
            "the offline fits need Box observations; learn a table with an online learner or use to_mdp"
        )
    lo, hi = _observation_bounds(env, low, high, seed, max_steps, reset_options)
    if samples is None or isinstance(samples, (int, np.integer)):
        count = int(PRESET["samples"]) if samples is None else int(samples)
        samples = collect(env, count, seed=seed, actions=actions, max_steps=max_steps, reset_options=reset_options)
    elif not isinstance(samples, Samples):
        raise InvalidInputError("samples must be a Samples (from collect) or a count")
    fitted = _rlcontrol._gym_fit(
        np.ascontiguousarray(samples.x, dtype=np.float64),
        np.ascontiguousarray(samples.u, dtype=np.int64),
        np.ascontiguousarray(samples.r, dtype=np.float64),
        np.ascontiguousarray(samples.x_next, dtype=np.float64),
        np.ascontiguousarray(samples.terminal, dtype=np.bool_),
        algorithm=json.dumps({"kind": algorithm, **settings}),
        approximator=json.dumps(_basis(basis, len(lo), algorithm)),
        low=lo,
        high=hi,
        gamma=real_value(gamma, "gamma"),
        num_actions=len(action_values),
    )
    q = fitted["q"]
    return Learned(
        algorithm=algorithm,
        q=q,
        policy=GreedyPolicy(q, action_values, False),
        actions=action_values,
        samples=samples,
        iterations=int(fitted["iterations"]),
        residuals=np.asarray(fitted["residuals"], dtype=np.float64),
        termination=str(fitted["termination"]),
        settings=dict(settings),
        gamma=real_value(gamma, "gamma"),
        seed=int(seed),
        observation_space=env.observation_space,
        action_space=env.action_space,
    )


def collect(
    env: Any,
    n: int,
    *,
    seed: int = 0,
    actions: Union[None, int, Sequence[Any]] = None,
    max_steps: Optional[int] = None,
    reset_options: Optional[Dict[str, Any]] = None,
) -> Samples:
    """``n`` transitions of the uniformly random policy over the (discretized) actions, in
    episodes from ``env.reset`` (seeded with ``seed`` at the first; ``reset_options`` passed
    every time, e.g. MountainCar's ``{"low": -1.2, "high": 0.5}`` to start anywhere), each
    ending when terminated or truncated (or after ``max_steps`` steps)."""
    n = count_value(n, "n")
    seed_value(seed)
    action_values = action_list(env.action_space, actions)
    limit = _step_limit(env, max_steps) if max_steps is not None or getattr(getattr(env, "spec", None), "max_episode_steps", None) is not None else None
    rng = np.random.default_rng(seed)
    chosen = rng.integers(0, len(action_values), size=int(n))
    xs: List[np.ndarray] = []
    nexts: List[np.ndarray] = []
    rewards = np.empty(int(n), dtype=np.float64)
    terminal = np.zeros(int(n), dtype=np.bool_)
    observation, _ = env.reset(seed=int(seed), options=reset_options)
    steps = 0
    for i in range(int(n)):
        next_observation, reward, terminated, truncated, _ = env.step(action_values[chosen[i]])
        steps += 1
        xs.append(np.asarray(observation, dtype=np.float64).ravel())
        nexts.append(np.asarray(next_observation, dtype=np.float64).ravel())
        rewards[i] = float(reward)
        terminal[i] = bool(terminated)
        if terminated or truncated or (limit is not None and steps >= limit):
            observation, _ = env.reset(options=reset_options)
            steps = 0
        else:
            observation = next_observation
    return Samples(
        x=np.array(xs), u=chosen.astype(np.int64), r=rewards, x_next=np.array(nexts), terminal=terminal, actions=action_values
    )


def evaluate(
    env: Any,
    policy: Callable[[Any], Any],
    *,
    episodes: int = 100,
    seed: int = 0,
    max_steps: Optional[int] = None,
    reset_options: Optional[Dict[str, Any]] = None,
    callback: Optional[Callable[[Dict[str, Any], Dict[str, Any]], Any]] = None,
    render: bool = False,
) -> Evaluation:
    """Runs ``policy`` (observation → action) for ``episodes`` episodes, episode ``i`` from
    ``env.reset(seed=seed + i)`` (so two policies meet the same first states), each until
    terminated or truncated (or ``max_steps`` steps); returns the returns and lengths.
    ``callback(locals_, globals_)`` is called after every step (SB3's ``evaluate_policy``
    convention: ``locals_`` holds ``observation``, ``reward``, ``terminated``, ``truncated``,
    ``info``, ``episode`` and ``steps``); ``render`` calls ``env.render()`` after every step."""
    episodes = count_value(episodes, "episodes")
    seed_value(seed)
    has_limit = getattr(getattr(env, "spec", None), "max_episode_steps", None) is not None
    limit = _step_limit(env, max_steps) if (max_steps is not None or has_limit) else None
    if limit is None:
        raise InvalidInputError("the environment has no TimeLimit (max_episode_steps); give max_steps")
    returns = np.zeros(int(episodes), dtype=np.float64)
    lengths = np.zeros(int(episodes), dtype=np.int64)
    ended = np.zeros(int(episodes), dtype=np.bool_)
    for e in range(int(episodes)):
        observation, _ = env.reset(seed=int(seed) + e, options=reset_options)
        total, steps = 0.0, 0
        while True:
            observation, reward, terminated, truncated, info = env.step(policy(observation))
            total += float(reward)
            steps += 1
            if render:
                env.render()
            if callback is not None:
                callback(
                    {"observation": observation, "reward": reward, "terminated": terminated, "truncated": truncated,
                     "info": info, "episode": e, "steps": steps},
                    globals(),
                )
            if terminated or truncated or steps >= limit:
                ended[e] = bool(terminated)
                break
        returns[e], lengths[e] = total, steps
    return Evaluation(returns=returns, lengths=lengths, terminated=ended)


from ._toy_text import to_mdp  # noqa: E402
from ._sb3 import Model, evaluate_policy  # noqa: E402  (they build on learn and evaluate above)
