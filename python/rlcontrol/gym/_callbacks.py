"""Callbacks and the progress bar of :func:`rlcontrol.gym.learn`, in stable-baselines3's
vocabulary (``BaseCallback``, ``CallbackList``, ``ConvertCallback``, ``_on_step``).

The library's learning loop runs in Rust and calls back into Python after every **episode**
(SB3 calls ``on_step`` after every environment step): ``_on_step`` sees the episode that just
ended in ``self.locals`` and stops the run by returning ``False``.
"""

from __future__ import annotations

import sys
import time
from collections import deque
from typing import Any, Callable, Deque, Dict, List, Optional, Sequence, Union

__all__ = ["BaseCallback", "CallbackList", "ConvertCallback", "MaybeCallback"]


class BaseCallback:
    """The base of a callback, as stable-baselines3's ``BaseCallback``: override
    ``_on_step`` (return ``False`` to stop the run), and optionally ``_init_callback``,
    ``_on_training_start`` and ``_on_training_end``.

    Attributes, as SB3 names them: ``model`` (the :class:`rlcontrol.gym.Model` being trained,
    None under the function :func:`rlcontrol.gym.learn`), ``training_env`` (the environment),
    ``n_calls`` (calls of ``on_step``: episodes so far), ``num_timesteps`` (environment steps
    so far), ``locals`` (the episode just ended: ``episode`` (from 0), ``episode_return``,
    ``episode_length``, ``terminated``, ``truncated``, and ``infos``, a list of one dict
    holding ``{"episode": {"r": return, "l": length, "t": seconds}}`` as SB3's ``Monitor``
    writes it), ``globals``, ``logger`` (the run's :class:`rlcontrol.gym.Logger` or None) and
    ``verbose``.

    Unlike SB3's ``on_step``, which runs after every environment step, this one runs after
    every episode (the library's learning loop reports episodes to Python, not steps).
    """

    def __init__(self, verbose: int = 0) -> None:
        self.verbose = verbose
        self.model: Any = None
        self.training_env: Any = None
        self.logger: Any = None
        self.n_calls = 0
        self.num_timesteps = 0
        self.locals: Dict[str, Any] = {}
        self.globals: Dict[str, Any] = {}
        self.parent: Optional[BaseCallback] = None

    def init_callback(self, model: Any, env: Any = None, logger: Any = None) -> None:
        """Binds the callback to ``model`` (and its environment and logger)."""
        self.model = model
        if env is None and model is not None and hasattr(model, "get_env"):
            env = model.get_env()
        self.training_env = env
        self.logger = logger
        self._init_callback()

    def _init_callback(self) -> None:
        pass

    def on_training_start(self, locals_: Dict[str, Any], globals_: Dict[str, Any]) -> None:
        """Called once before the first episode."""
        self.locals = dict(locals_)
        self.globals = dict(globals_)
        self.num_timesteps = 0
        self._on_training_start()

    def _on_training_start(self) -> None:
        pass

    def on_step(self) -> bool:
        """Called after every episode; ``False`` stops the run."""
        self.n_calls += 1
        return self._on_step() is not False

    def _on_step(self) -> bool:
        """Override: what to do after an episode; return ``False`` to stop the run."""
        return True

    def on_training_end(self) -> None:
        """Called once after the last episode."""
        self._on_training_end()

    def _on_training_end(self) -> None:
        pass

    def update_locals(self, locals_: Dict[str, Any]) -> None:
        """Merges the episode's variables into ``self.locals``."""
        self.locals.update(locals_)
        self.update_child_locals(locals_)

    def update_child_locals(self, locals_: Dict[str, Any]) -> None:
        """Passes the variables to the callbacks this one holds (none here)."""


class CallbackList(BaseCallback):
    """Several callbacks called in order (every one, even after one asked to stop); the run
    stops when any returns ``False``."""

    def __init__(self, callbacks: Sequence[BaseCallback]) -> None:
        super().__init__()
        self.callbacks = list(callbacks)

    def _init_callback(self) -> None:
        for callback in self.callbacks:
            callback.parent = self
            callback.init_callback(self.model, self.training_env, self.logger)

    def _on_training_start(self) -> None:
        for callback in self.callbacks:
            callback.on_training_start(self.locals, self.globals)

    def _on_step(self) -> bool:
        going_on = True
        for callback in self.callbacks:
            callback.num_timesteps = self.num_timesteps
            going_on = callback.on_step() and going_on
        return going_on

    def _on_training_end(self) -> None:
        for callback in self.callbacks:
            callback.on_training_end()

    def update_child_locals(self, locals_: Dict[str, Any]) -> None:
        for callback in self.callbacks:
            callback.update_locals(locals_)


class ConvertCallback(BaseCallback):
    """A function ``callback(locals_, globals_)`` as a callback (SB3's wrapper of plain
    functions): it returns ``False`` to stop the run (None or anything else goes on)."""

    def __init__(self, callback: Callable[[Dict[str, Any], Dict[str, Any]], Any], verbose: int = 0) -> None:
        super().__init__(verbose)
        self.callback = callback

    def _on_step(self) -> bool:
        return self.callback(self.locals, self.globals) is not False


#: What ``callback=`` accepts: None, a callback, a list of callbacks, or a function
#: ``f(locals_, globals_)``.
MaybeCallback = Union[None, BaseCallback, List[BaseCallback], Callable[[Dict[str, Any], Dict[str, Any]], Any]]


def as_callback(callback: MaybeCallback) -> Optional[BaseCallback]:
    """``callback`` as one :class:`BaseCallback` (None stays None)."""
    if callback is None or isinstance(callback, BaseCallback):
        return callback
    if isinstance(callback, (list, tuple)):
        return CallbackList([c for c in (as_callback(c) for c in callback) if c is not None])
    if callable(callback):
        return ConvertCallback(callback)
    from .._rlcontrol import InvalidInputError

    raise InvalidInputError(
        f"callback must be a BaseCallback, a list of them or a function f(locals_, globals_), not {type(callback).__name__}"
    )


class ProgressBar:
    """The run's progress: a ``tqdm`` bar when tqdm is installed, else one line on stderr
    rewritten at most ten times a second; over steps when there is a step budget, else over
    episodes."""

    def __init__(self, total_timesteps: Optional[int], episodes: int) -> None:
        self.by_steps = total_timesteps is not None
        self.total = int(total_timesteps) if total_timesteps is not None else int(episodes)
        self.unit = "steps" if self.by_steps else "episodes"
        self.done = 0
        self.last_line = 0.0
        self.bar: Any = None
        try:
            from tqdm.auto import tqdm
        except ImportError:
            tqdm = None
        if tqdm is not None:
            self.bar = tqdm(total=self.total, unit=self.unit[:-1])

    def update(self, episodes: int, timesteps: int) -> None:
        """After an episode: ``episodes`` and ``timesteps`` so far."""
        now = episodes if not self.by_steps else min(timesteps, self.total)
        if self.bar is not None:
            self.bar.update(now - self.done)
        elif time.monotonic() - self.last_line >= 0.1 or now >= self.total:
            self.last_line = time.monotonic()
            sys.stderr.write(f"\r{now}/{self.total} {self.unit} ({episodes} episodes, {timesteps} steps)")
            sys.stderr.flush()
        self.done = now

    def close(self) -> None:
        """Ends the bar (a newline after the plain line)."""
        if self.bar is not None:
            self.bar.close()
        elif self.done:
            sys.stderr.write("\n")
            sys.stderr.flush()


class EpisodeHooks:
    """What runs after every episode of :func:`rlcontrol.gym.learn`, called from the library's
    loop in Rust as ``hooks(episode, return, length, terminated, truncated)``: the logger's row,
    the progress bar, then the callback, whose ``False`` stops the run."""

    def __init__(self, callback: Optional[BaseCallback], logger: Any, progress: Optional[ProgressBar]) -> None:
        self.callback = callback
        self.logger = logger
        self.progress = progress
        self.timesteps = 0
        self.episodes = 0
        self.start = time.monotonic()
        self.window_returns: Deque[float] = deque(maxlen=100)
        self.window_lengths: Deque[int] = deque(maxlen=100)

    def __call__(self, episode: int, episode_return: float, length: int, terminated: bool, truncated: bool) -> bool:
        self.timesteps += int(length)
        self.episodes += 1
        elapsed = time.monotonic() - self.start
        if self.logger is not None:
            self.window_returns.append(float(episode_return))
            self.window_lengths.append(int(length))
            record = self.logger.record
            record("time/episodes", self.episodes)
            record("time/total_timesteps", self.timesteps)
            record("time/time_elapsed", elapsed)
            record("rollout/ep_rew", float(episode_return))
            record("rollout/ep_len", int(length))
            record("rollout/ep_rew_mean", sum(self.window_returns) / len(self.window_returns))
            record("rollout/ep_len_mean", sum(self.window_lengths) / len(self.window_lengths))
            record("rollout/terminated", int(bool(terminated)))
            self.logger.dump(step=self.timesteps)
        if self.progress is not None:
            self.progress.update(self.episodes, self.timesteps)
        if self.callback is None:
            return True
        info = {"episode": {"r": float(episode_return), "l": int(length), "t": round(elapsed, 6)}}
        self.callback.num_timesteps = self.timesteps
        self.callback.update_locals(
            {
                "episode": int(episode),
                "episode_return": float(episode_return),
                "episode_length": int(length),
                "terminated": bool(terminated),
                "truncated": bool(truncated),
                "infos": [info],
                "dones": [True],
                "num_timesteps": self.timesteps,
            }
        )
        return bool(self.callback.on_step())
