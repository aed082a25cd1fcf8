"""The base class of the solvers of ``rlcontrol.mdptoolbox.mdp`` and what they share: argument
checks, the model built once from the user's arrays, pymdptoolbox's messages."""

from __future__ import annotations

import math
import time
import warnings
from typing import Any, Optional, Tuple

import numpy as _np

import rlcontrol as _rlcontrol

from . import error as _error
from . import util as _util

MSG_STOP_MAX_ITER = "Iterating stopped due to maximum number of iterations condition."
MSG_STOP_EPSILON_OPTIMAL_POLICY = "Iterating stopped, epsilon-optimal policy found."
MSG_STOP_EPSILON_OPTIMAL_VALUE = "Iterating stopped, epsilon-optimal value function found."
MSG_STOP_UNCHANGING_POLICY = "Iterating stopped, unchanging policy found."

#: A limit that never binds, for the loops pymdptoolbox runs without one.
UNLIMITED = 2**63 - 1


def below(threshold: float) -> float:
    """The tolerance that makes the library's rule ``x ≤ tolerance`` pymdptoolbox's
    ``x < threshold``: the largest double below ``threshold`` (0 when ``threshold`` is 0,
    where pymdptoolbox's rule never holds and the library's holds only at a fixed point, from
    which the iteration would not move anyway)."""
    return math.nextafter(threshold, 0.0) if threshold > 0 else 0.0


def require(condition: bool, message: str) -> None:
    """Raises :class:`~rlcontrol.mdptoolbox.error.ArgumentError` with ``message`` unless
    ``condition``."""
    if not condition:
        raise _error.ArgumentError(message)


def to_float(name: str, value: Any) -> float:
    """``float(value)``, or an ``ArgumentError`` naming the argument."""
    try:
        return float(value)
    except (TypeError, ValueError):
        raise _error.ArgumentError(f"{name} = {value!r} is not a number.") from None


def to_int(name: str, value: Any) -> int:
    """``int(value)``, or an ``ArgumentError`` naming the argument."""
    try:
        return int(value)
    except (TypeError, ValueError, OverflowError):
        raise _error.ArgumentError(f"{name} = {value!r} is not an integer.") from None


def dimensions(transitions: Any) -> Tuple[int, int]:
    """``(S, A)`` of checked transition arrays."""
    actions = len(transitions)
    if getattr(transitions, "ndim", None) == 3:
        return transitions.shape[1], actions
    return transitions[0].shape[0], actions


def reward_arrays(reward: Any) -> Any:
    """The reward in a layout ``FiniteMdp.from_arrays`` reads: a sequence of numbers becomes an
    array ``(S,)``; a sequence of matrices stays a list."""
    if isinstance(reward, (list, tuple)) and len(reward) > 0 and _np.ndim(reward[0]) == 0:
        return _np.asarray(reward, dtype=float)
    return reward


def finite_mdp(transitions: Any, reward: Any, gamma: float) -> "_rlcontrol.FiniteMdp":
    """The library's model of checked arrays (rlcontrol's errors as this package's)."""
    with _error.translated():
        return _rlcontrol.FiniteMdp.from_arrays(transitions, reward_arrays(reward), gamma)


def vector(name: str, values: Any, states: int) -> "_np.ndarray":
    """``values`` as a float array of one value per state, or an ``ArgumentError``."""
    array = _np.asarray(values, dtype=float)
    require(array.size == states, f"{name} must be a vector of length S = {states}.")
    return array.reshape(states)


class MDP:
    """A Markov decision problem: the arrays, the discount, and what every solver has.

    ``transitions``: ``(A, S, S)``, or a sequence (list, tuple, object array) of ``A``
    ``(S, S)`` matrices, dense or SciPy sparse. ``reward``: ``(S, A)``, ``(S,)``,
    ``(A, S, S)`` or a sequence of ``A`` ``(S, S)`` matrices (dense or sparse); the expected
    reward of ``(s, a)`` is ``Σ_t P[a][s, t] R[a][s, t]``. ``discount`` in ``]0, 1]`` (1 warns
    that convergence is not assured), ``epsilon > 0`` and ``max_iter > 0`` when not None.
    Bad values raise :class:`~rlcontrol.mdptoolbox.error.ArgumentError`; arrays that do not
    define an MDP the errors of :func:`rlcontrol.mdptoolbox.util.check`.

    Attributes: ``P`` (the per-action matrices as given), ``R`` (the per-action expected
    reward vectors), ``S``, ``A``, ``discount``, ``epsilon``, ``max_iter``, ``verbose``
    (False), and after :meth:`run`: ``V`` and ``policy`` (tuples), ``iter``, ``time``
    (seconds).
    """

    def __init__(
        self,
        transitions: Any,
        reward: Any,
        discount: Optional[float],
        epsilon: Optional[float],
        max_iter: Optional[int],
    ) -> None:
        if discount is not None:
            self.discount = to_float("discount", discount)
            require(
                0.0 < self.discount <= 1.0,
                f"Discount rate must be in ]0; 1] (discount = {self.discount}).",
            )
            if self.discount == 1:
                warnings.warn(
                    "check conditions of convergence. With no discount, convergence can not "
                    "be assumed.",
                    RuntimeWarning,
                    stacklevel=3,
                )
        if max_iter is not None:
            self.max_iter = to_int("max_iter", max_iter)
            require(
                self.max_iter > 0,
                f"The maximum number of iterations must be greater than 0 "
                f"(max_iter = {self.max_iter}).",
            )
        if epsilon is not None:
            self.epsilon = to_float("epsilon", epsilon)
            require(self.epsilon > 0, f"Epsilon must be greater than 0 (epsilon = {epsilon}).")
        _util.check(transitions, reward)
        self.S, self.A = dimensions(transitions)
        self.P = tuple(transitions[a] for a in range(self.A))
        gamma = self.discount if discount is not None else 1.0
        self._mdp = finite_mdp(transitions, reward, gamma)
        expected = self._mdp.R
        per_state = reward_arrays(reward)
        if isinstance(per_state, _np.ndarray) and per_state.ndim == 1 and per_state.dtype != object:
            # A reward per state is every action's: one shared vector, as pymdptoolbox keeps it.
            shared = _np.ascontiguousarray(expected[:, 0])
            self.R = tuple(shared for _ in range(self.A))
        else:
            self.R = tuple(_np.ascontiguousarray(expected[:, a]) for a in range(self.A))
        self.verbose = False
        self.time: Optional[float] = None
        self.iter = 0
        self.V: Any = None
        self.policy: Any = None

    def __repr__(self) -> str:
        transitions = "".join(repr(self.P[a]) + "\n" for a in range(self.A))
        rewards = "".join(repr(self.R[a]) + "\n" for a in range(self.A))
        return "P: \n" + transitions + "\n" + "R: \n" + rewards

    def run(self) -> None:
        """Solves the MDP (each solver class defines it)."""
        raise NotImplementedError("You should create a run() method.")

    def setSilent(self) -> None:
        """Turns the verbose output off."""
        self.verbose = False

    def setVerbose(self) -> None:
        """Turns the verbose output on: :meth:`run` prints each iteration's variation and the
        reason it stopped, in pymdptoolbox's format."""
        self.verbose = True

    def _bellmanOperator(self, V: Any = None) -> Tuple[Any, Any]:
        """One Bellman backup of ``V`` (default: ``self.V``) by the library's value iteration:
        ``(policy, value)`` with ``value = max_a (R_a + γ P_a V)`` and ``policy`` its first
        best action (pymdptoolbox's private helper; ``self.V`` is not changed)."""
        if V is None:
            V = self.V
        elif not hasattr(V, "shape"):
            raise TypeError("V must be a numpy array or matrix.")
        values = _np.asarray(V, dtype=float)
        require(values.shape in ((self.S,), (1, self.S)), "V is not the right shape (Bellman operator).")
        backup = _rlcontrol.ValueIteration(
            max_iterations=1, initial_value=values.reshape(self.S).tolist()
        )
        result = self._solve(backup)
        return _np.asarray(result.policy), _np.asarray(result.v)

    def _solve(self, solver: Any) -> Any:
        """Runs a library solver on the model (its errors as this package's)."""
        with _error.translated():
            return solver.solve(self._mdp)

    def _finish(self, v: Any, policy: Any, started: float) -> None:
        """Stores ``V`` and ``policy`` as tuples and the time since ``started``."""
        self.V = tuple(_np.asarray(v, dtype=float).tolist())
        self.policy = tuple(_np.asarray(policy, dtype=_np.int64).tolist())
        self.time = time.time() - started


def print_table(header: str, rows: Any, stop: Optional[str]) -> None:
    """pymdptoolbox's verbose output: the header, ``iteration  value`` rows, the stop line."""
    print(header)
    for iteration, value in rows:
        print("    %s\t\t  %s" % (iteration, value))
    if stop is not None:
        print(stop)
