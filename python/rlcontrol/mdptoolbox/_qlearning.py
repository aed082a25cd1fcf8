"""pymdptoolbox's Q-learning, draw for draw on NumPy's global generator.

pymdptoolbox's ``QLearning`` samples its trajectory with ``numpy.random`` (``randint`` for
the starting states and exploratory actions, ``random`` for the exploration test and the
successor), and how many numbers a step draws depends on the learned values. The same results
for the same ``numpy.random.seed`` therefore need the same calls in the same order on the same
generator, which is why this learner is Python and NumPy rather than one of rlcontrol's Rust
learners (which use their own seeded generators). The successor is found on the cumulative
sums of the row, which add the probabilities in the order pymdptoolbox's loop adds them.
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable, List

import numpy as _np

from . import error as _error
from . import util as _util
from ._base import MDP, dimensions, require, to_float, to_int


def _canonical(matrix: Any) -> Any:
    """A CSR copy with sorted column indices and no duplicate entries."""
    csr = matrix.tocsr(copy=True)
    csr.sum_duplicates()
    csr.sort_indices()
    return csr


def _successor_rule(transitions: Any, states: int) -> Callable[[int, int, float], int]:
    """``next(a, s, u)``: the first successor ``t`` whose cumulative probability
    ``Σ_{j ≤ t} P[a][s, j]`` reaches ``u`` (the last state when none does, or when ``u = 0``,
    where pymdptoolbox's index −1 is that state too)."""
    matrices = [transitions[a] for a in range(len(transitions))]
    last = states - 1
    if all(_util.is_sparse(m) for m in matrices):
        rows = [_canonical(m) for m in matrices]
        parts = [(m.indptr, m.indices, m.data) for m in rows]

        def sparse_next(a: int, s: int, u: float) -> int:
            pointers, columns, values = parts[a]
            start, end = pointers[s], pointers[s + 1]
            if u <= 0 or start == end:
                return last
            k = int(_np.searchsorted(_np.cumsum(values[start:end]), u, side="left"))
            return int(columns[start + k]) if k < end - start else last

        return sparse_next
    dense = [m.toarray() if _util.is_sparse(m) else _np.asarray(m) for m in matrices]

    def dense_next(a: int, s: int, u: float) -> int:
        if u <= 0:
            return last
        k = int(_np.searchsorted(_np.cumsum(dense[a][s]), u, side="left"))
        return min(k, last)

    return dense_next


def _reward_rule(reward: Any, states: int, actions: int) -> Callable[[int, int, int], Any]:
    """``r(a, s, t)`` as pymdptoolbox reads it: ``R[a][s, t]`` from ``A`` matrices (or an
    ``(A, S, S)`` array), ``R[s, a]`` from ``(S, A)``, ``R[s]`` from ``(S,)``."""
    if _util.is_sparse(reward):
        reward = reward.toarray()
    if isinstance(reward, _np.ndarray) and reward.dtype != object:
        array = _np.asarray(reward)
        if array.ndim == 3:
            return lambda a, s, t: array[a, s, t]
        if array.ndim == 2:
            return lambda a, s, t: array[s, a]
        return lambda a, s, t: array[s]
    if len(reward) == actions and _np.ndim(reward[0]) == 2:
        matrices = [
            _canonical(m) if _util.is_sparse(m) else _np.asarray(m) for m in reward
        ]

        def entry(a: int, s: int, t: int) -> Any:
            matrix = matrices[a]
            if not _util.is_sparse(matrix):
                return matrix[s, t]
            start, end = matrix.indptr[s], matrix.indptr[s + 1]
            k = start + int(_np.searchsorted(matrix.indices[start:end], t))
            if k < end and matrix.indices[k] == t:
                return matrix.data[k]
            return matrix.dtype.type(0)

        return entry
    vector = _np.asarray(reward, dtype=float).reshape(states)
    return lambda a, s, t: vector[s]


def _finite_rewards(reward: Any) -> bool:
    if _util.is_sparse(reward):
        return bool(_np.isfinite(reward.data).all())
    if isinstance(reward, _np.ndarray) and reward.dtype != object:
        return bool(_np.isfinite(reward).all())
    return all(_finite_rewards(_np.asarray(r) if not _util.is_sparse(r) else r) for r in reward)


class QLearning(MDP):
    """Q-learning as pymdptoolbox runs it, on ``numpy.random``.

    One trajectory of ``n_iter`` steps, restarted from a uniformly drawn state every 100 steps
    (and at the start). At step ``n`` the action is greedy on ``Q`` with probability
    ``1 − 1/log(n+2)``, else uniform; the successor is drawn from ``P[a][s, :]`` and the reward
    is ``R[a][s, s']`` (or ``R[s, a]``, ``R[s]``, by the layout of ``R``); then
    ``Q[s, a] += (r + γ max Q[s', :] − Q[s, a]) / sqrt(n+2)``. ``mean_discrepancy`` holds the
    mean ``|ΔQ|`` of every 100 steps. With the same ``numpy.random.seed`` the results are
    pymdptoolbox's, bit for bit.

    Arguments: ``transitions``, ``reward``, ``discount`` (in ``]0, 1]``; pymdptoolbox does not
    check it), ``n_iter`` (at least 10000, the default). After :meth:`run`: ``Q`` ``(S, A)``,
    ``V`` and ``policy`` (tuples), ``mean_discrepancy`` (a list), ``time``. A second
    :meth:`run` goes on from the learned ``Q``, as pymdptoolbox's does.

    >>> import numpy as np, rlcontrol.mdptoolbox.example as example
    >>> np.random.seed(0)
    >>> P, R = example.forest()
    >>> ql = QLearning(P, R, 0.96)
    >>> ql.run()
    >>> ql.policy
    (0, 1, 1)
    """

    def __init__(self, transitions: Any, reward: Any, discount: float, n_iter: int = 10000) -> None:
        self.max_iter = to_int("n_iter", n_iter)
        require(
            self.max_iter >= 10000,
            f"'n_iter' should be greater than 10000 (n_iter = {n_iter}).",
        )
        self.discount = to_float("discount", discount)
        require(
            0.0 < self.discount <= 1.0,
            f"Discount rate must be in ]0; 1] (discount = {self.discount}).",
        )
        _util.check(transitions, reward)
        if not _finite_rewards(reward):
            raise _error.InvalidError("The rewards must be finite (a reward is NaN or infinite).")
        self.S, self.A = dimensions(transitions)
        self.P = tuple(transitions[a] for a in range(self.A))
        self.R = reward
        self.Q = _np.zeros((self.S, self.A))
        self.mean_discrepancy: List[Any] = []
        self.verbose = False
        self.time: Any = None
        self.V: Any = None
        self.policy: Any = None

    def run(self) -> None:
        """Learns ``Q`` from ``n_iter`` steps drawn from ``numpy.random``."""
        started = time.time()
        random = _np.random
        successor = _successor_rule(self.P, self.S)
        reward = _reward_rule(self.R, self.S, self.A)
        q = self.Q
        gamma = self.discount
        states, actions = self.S, self.A
        discrepancy: List[Any] = []
        s = random.randint(0, states)
        for n in range(1, self.max_iter + 1):
            if n % 100 == 0:
                s = random.randint(0, states)
            if random.random() < 1 - 1 / math.log(n + 2):
                a = int(q[s, :].argmax())
            else:
                a = random.randint(0, actions)
            t = successor(a, s, random.random())
            delta = reward(a, s, t) + gamma * q[t, :].max() - q[s, a]
            change = (1 / math.sqrt(n + 2)) * delta
            q[s, a] = q[s, a] + change
            s = t
            discrepancy.append(_np.absolute(change))
            if len(discrepancy) == 100:
                self.mean_discrepancy.append(_np.mean(discrepancy))
                discrepancy = []
        self._finish(q.max(axis=1), q.argmax(axis=1), started)
