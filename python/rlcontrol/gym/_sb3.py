"""stable-baselines3's conveniences on the library's learners: ``predict``, ``save`` and
``load`` of a :class:`rlcontrol.gym.Learned`, the model class :class:`Model` and
:func:`evaluate_policy`, all on top of :func:`rlcontrol.gym.learn` and :func:`rlcontrol.gym.evaluate`.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, Callable, Dict, List, Optional, Tuple, Union

import numpy as np
from gymnasium import spaces

from .._rlcontrol import InvalidInputError
from . import _files
from ._callbacks import MaybeCallback, as_callback
from ._logger import Logger, configure

if TYPE_CHECKING:
    from . import Learned

__all__ = ["Model", "evaluate_policy"]


def _is_batch(observation: np.ndarray, space: Any, dimension: int) -> bool:
    """Whether ``observation`` is a batch of observations of ``space`` (SB3's rule: an
    observation has the space's shape, a batch one more leading axis); else an error."""
    if isinstance(space, spaces.Discrete) or (space is None and dimension == 0):
        if observation.ndim in (0, 1):
            return observation.ndim == 1
        raise InvalidInputError(
            f"a Discrete observation is an integer and a batch a 1-D array, not shape {observation.shape}"
        )
    shape = tuple(space.shape) if space is not None else (dimension,)
    if observation.shape == shape:
        return False
    if observation.shape[1:] == shape:
        return True
    raise InvalidInputError(
        f"an observation of shape {observation.shape}: the observation space's is {shape} (a batch: (n, *{shape}))"
    )


def predict(
    learned: "Learned",
    observation: Any,
    state: Any = None,
    episode_start: Any = None,
    deterministic: bool = True,
) -> Tuple[Any, Any]:
    """SB3's ``predict``: the action of one observation, or the actions of a batch, and
    ``state`` unchanged (the learners have no recurrent state; ``episode_start`` is ignored).

    ``deterministic=True`` is the greedy policy (ties to the first action, as
    :class:`GreedyPolicy`); ``False`` takes a uniformly random action with probability
    ``learned.exploration_rate`` (SB3's DQN's rule), from ``learned.rng``."""
    tabular = learned.policy.tabular
    x = np.asarray(observation)
    dimension = 0 if tabular else int(learned.q.dimension)
    batch = _is_batch(x, learned.observation_space, dimension)
    if tabular:
        rows = np.asarray(x, dtype=np.int64).reshape(-1)
        table = np.asarray(learned.q)
        if np.any(rows < 0) or np.any(rows >= table.shape[0]):
            raise InvalidInputError(f"an observation outside Discrete({table.shape[0]})")
        indices = np.argmax(table[rows], axis=1)
    else:
        points = np.asarray(x, dtype=np.float64).reshape(-1, dimension)
        indices = np.asarray(learned.q.greedy(points), dtype=np.int64)
    if not deterministic and learned.exploration_rate > 0:
        rng = learned.rng
        explore = rng.random(indices.shape[0]) < learned.exploration_rate
        drawn = rng.integers(0, len(learned.actions), size=indices.shape[0])
        indices = np.where(explore, drawn, indices)
    chosen = [learned.actions[int(i)] for i in indices]
    discrete = isinstance(learned.actions[0], (int, np.integer))
    if discrete:
        actions: Any = np.asarray(chosen, dtype=np.int64)
        return (actions if batch else actions[0]), state
    stacked = np.stack([np.asarray(a) for a in chosen])
    return (stacked if batch else stacked[0].copy()), state


def document(learned: "Learned") -> Dict[str, Any]:
    """The file's document of ``learned`` (without ``format`` and ``version``)."""
    training: Dict[str, Any] = {}
    if learned.returns is not None:
        training["returns"] = _files.floats(learned.returns)
    if learned.lengths is not None:
        training["lengths"] = [int(v) for v in learned.lengths]
    training["steps"] = int(learned.steps)
    if learned.iterations:
        training["iterations"] = int(learned.iterations)
    if learned.residuals is not None:
        training["residuals"] = _files.floats(learned.residuals)
    training["termination"] = learned.termination
    training["stopped_by"] = learned.stopped_by
    return {
        "algorithm": learned.algorithm,
        "settings": learned.settings,
        "gamma": learned.gamma,
        "seed": learned.seed,
        "exploration_rate": float(learned.exploration_rate),
        "observation_space": _files.space_to_json(learned.observation_space),
        "action_space": _files.space_to_json(learned.action_space),
        "actions": _files.actions_to_json(learned.actions),
        "q": _files.q_to_json(learned.q, learned.policy.tabular),
        "training": training,
    }


def save(learned: "Learned", path: _files.PathLike, extra: Optional[Dict[str, Any]] = None) -> None:
    """Writes ``learned`` (and ``extra``) to ``path`` as the JSON of :mod:`rlcontrol.gym._files`."""
    _files.write(path, {**document(learned), **(extra or {})})


def _check_env(env: Any, observation_space: Any, action_space: Any) -> None:
    """Refuses an environment whose spaces are not those the model learned on."""
    for what, saved, given in (
        ("observation", observation_space, getattr(env, "observation_space", None)),
        ("action", action_space, getattr(env, "action_space", None)),
    ):
        if saved is None:
            continue
        same = given is not None and type(saved) is type(given) and (
            (isinstance(saved, spaces.Discrete) and saved.n == given.n and saved.start == given.start)
            or (isinstance(saved, spaces.Box) and saved.shape == given.shape)
        )
        if not same:
            raise InvalidInputError(f"the environment's {what} space {given} is not the model's {saved}")


def load(path: _files.PathLike, env: Any = None) -> Tuple["Learned", Dict[str, Any]]:
    """The :class:`Learned` in ``path`` and the file's document (``env``, if given, must have
    the model's spaces)."""
    from . import GreedyPolicy, Learned

    doc = _files.read(path)
    observation_space = _files.space_from_json(doc.get("observation_space"))
    action_space = _files.space_from_json(doc.get("action_space"))
    if env is not None:
        _check_env(env, observation_space, action_space)
    actions = _files.actions_from_json(doc["actions"], action_space)
    q = _files.q_from_json(doc["q"])
    tabular = doc["q"]["kind"] == "table"
    training = doc.get("training") or {}
    learned = Learned(
        algorithm=doc["algorithm"],
        q=q,
        policy=GreedyPolicy(q, actions, tabular),
        actions=actions,
        returns=_files.read_floats(training["returns"]) if "returns" in training else None,
        lengths=np.asarray(training["lengths"], dtype=np.int64) if "lengths" in training else None,
        steps=int(training.get("steps", 0)),
        iterations=int(training.get("iterations", 0)),
        residuals=_files.read_floats(training["residuals"]) if "residuals" in training else None,
        termination=training.get("termination"),
        stopped_by=training.get("stopped_by"),
        settings=doc.get("settings"),
        gamma=doc.get("gamma"),
        seed=doc.get("seed"),
        observation_space=observation_space,
        action_space=action_space,
        exploration_rate=float(doc.get("exploration_rate", 0.0)),
    )
    return learned, doc


def _plain(value: Any) -> Any:
    """``value`` as JSON values (arrays as lists); refuses what JSON cannot hold."""
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise InvalidInputError(f"a model's setting {value!r} cannot be saved as JSON")


class Model:
    """A stable-baselines3-like model over :func:`rlcontrol.gym.learn`::

        model = rlcontrol.gym.Model(env, "q-learning", seed=0, alpha=0.5, epsilon=0.3)
        model.learn(total_timesteps=20_000, progress_bar=True)
        action, _ = model.predict(observation)
        model.save("frozen_lake.json")
        model = rlcontrol.gym.Model.load("frozen_lake.json", env=env)

    ``settings`` are :func:`learn`'s keywords (``gamma``, ``trials``, ``max_steps``, ``basis``,
    the learner's settings, ...). Each ``learn`` runs the library's learner from its initial
    Q (SB3's ``learn`` would continue from the current model); the result is ``learned``.
    ``tensorboard_log``: a folder for TensorBoard's event files (one ``<tb_log_name>_<n>``
    folder per ``learn``, as SB3), written when a TensorBoard writer is installed.
    """

    def __init__(
        self,
        env: Any,
        algorithm: str = "q-learning",
        *,
        seed: Optional[int] = None,
        tensorboard_log: Optional[str] = None,
        verbose: int = 0,
        **settings: Any,
    ) -> None:
        self.env = env
        self.algorithm = algorithm
        self.seed = seed
        self.tensorboard_log = tensorboard_log
        self.verbose = verbose
        self.settings = dict(settings)
        self.learned: Optional["Learned"] = None
        self.num_timesteps = 0
        self._logger: Optional[Logger] = None

    def get_env(self) -> Any:
        """The environment it learns on."""
        return self.env

    def set_env(self, env: Any) -> None:
        """Learns on ``env`` from now on (its spaces must be the model's once it has learned)."""
        if self.learned is not None:
            _check_env(env, self.learned.observation_space, self.learned.action_space)
        self.env = env

    def set_logger(self, logger: Optional[Logger]) -> None:
        """Logs every episode of the next ``learn`` to ``logger`` (:func:`configure`)."""
        self._logger = logger

    @property
    def logger(self) -> Optional[Logger]:
        """The logger set with :meth:`set_logger`, if any."""
        return self._logger

    def _run_logger(self, tb_log_name: str) -> Tuple[Optional[Logger], bool]:
        if self._logger is not None:
            return self._logger, False
        if self.tensorboard_log is None:
            return None, False
        n = 1
        while os.path.exists(os.path.join(self.tensorboard_log, f"{tb_log_name}_{n}")):
            n += 1
        folder = os.path.join(self.tensorboard_log, f"{tb_log_name}_{n}")
        return configure(folder, ["tensorboard"]), True

    def learn(
        self,
        total_timesteps: Optional[int] = None,
        callback: MaybeCallback = None,
        log_interval: int = 1,
        tb_log_name: str = "run",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> "Model":
        """Learns (:func:`rlcontrol.gym.learn` with the model's settings) and returns the model.

        ``total_timesteps``: the step budget (the run stops at the end of the episode in which
        it is reached); ``callback``: called after every episode (``False`` stops);
        ``progress_bar``: tqdm's bar, or a plain line without tqdm. ``log_interval`` and
        ``reset_num_timesteps`` are accepted for SB3's signature: every episode is logged, and
        every ``learn`` starts anew."""
        from . import learn

        hooks = as_callback(callback)
        if hooks is not None:
            hooks.init_callback(self)
        logger, owned = self._run_logger(tb_log_name)
        keywords = dict(self.settings)
        if self.seed is not None:
            keywords["seed"] = self.seed
        try:
            self.learned = learn(
                self.env,
                self.algorithm,
                total_timesteps=total_timesteps,
                callback=hooks,
                progress_bar=progress_bar,
                logger=logger,
                **keywords,
            )
        finally:
            if owned and logger is not None:
                logger.close()
        self.num_timesteps = int(self.learned.steps)
        return self

    def _trained(self) -> "Learned":
        if self.learned is None:
            raise InvalidInputError("the model has not learned yet: call learn() (or Model.load)")
        return self.learned

    @property
    def q(self) -> Any:
        """The learned Q-table or Q-function."""
        return self._trained().q

    @property
    def policy(self) -> Any:
        """The greedy policy (observation → action)."""
        return self._trained().policy

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> Tuple[Any, Any]:
        """:meth:`Learned.predict` of the learned model."""
        return self._trained().predict(observation, state, episode_start, deterministic)

    def save(self, path: _files.PathLike) -> None:
        """Writes the model (its learned Q and its settings) to ``path`` as JSON."""
        model = {"algorithm": self.algorithm, "seed": self.seed, "settings": _plain(self.settings)}
        save(self._trained(), path, {"model": model})

    @classmethod
    def load(cls, path: _files.PathLike, env: Any = None, **settings: Any) -> "Model":
        """The model saved in ``path``, learning on ``env`` (which must have the model's
        spaces) with its saved settings, ``settings`` on top."""
        learned, doc = load(path, env)
        saved = doc.get("model") or {}
        keywords = dict(saved.get("settings") or {})
        keywords.update(settings)
        seed = saved.get("seed", learned.seed)
        model = cls(env, saved.get("algorithm", learned.algorithm), seed=seed, **keywords)
        model.learned = learned
        model.num_timesteps = int(learned.steps)
        return model


def evaluate_policy(
    model: Any,
    env: Any,
    n_eval_episodes: int = 10,
    deterministic: bool = True,
    render: bool = False,
    callback: Optional[Callable[[Dict[str, Any], Dict[str, Any]], None]] = None,
    reward_threshold: Optional[float] = None,
    return_episode_rewards: bool = False,
    warn: bool = True,
    *,
    seed: int = 0,
    max_steps: Optional[int] = None,
    reset_options: Optional[Dict[str, Any]] = None,
) -> Union[Tuple[float, float], Tuple[List[float], List[int]]]:
    """stable-baselines3's ``evaluate_policy``: runs ``model.predict`` (a :class:`Model`, a
    :class:`Learned` or anything with SB3's ``predict``) for ``n_eval_episodes`` episodes
    with :func:`rlcontrol.gym.evaluate` (episode ``i`` from ``env.reset(seed=seed + i)``) and
    returns the mean and the standard deviation (``np.std``) of the episode returns, or with
    ``return_episode_rewards`` the list of returns and the list of lengths.

    ``callback(locals_, globals_)`` is called after every step; ``render`` renders every step;
    with ``reward_threshold`` a mean return not above it raises ``AssertionError`` (as SB3).
    ``warn`` is accepted for SB3's signature: the returns are always the sums of the rewards
    ``env.step`` returns (there is no ``Monitor`` to read)."""
    from . import evaluate

    def policy(observation: Any) -> Any:
        return model.predict(observation, deterministic=deterministic)[0]

    result = evaluate(
        env,
        policy,
        episodes=n_eval_episodes,
        seed=seed,
        max_steps=max_steps,
        reset_options=reset_options,
        callback=callback,
        render=render,
    )
    rewards = [float(r) for r in result.returns]
    lengths = [int(n) for n in result.lengths]
    mean, std = float(np.mean(rewards)), float(np.std(rewards))
    if reward_threshold is not None and not mean > reward_threshold:
        raise AssertionError(f"Mean reward below threshold: {mean:.2f} < {reward_threshold:.2f}")
    if return_episode_rewards:
        return rewards, lengths
    return mean, std

