"""The solvers of pymdptoolbox's ``mdptoolbox.mdp``, run by rlcontrol's Rust library.

Each class takes pymdptoolbox's constructor arguments with its defaults, checks them and the
arrays as pymdptoolbox does, and :meth:`run` computes what pymdptoolbox computes — the same
stopping rules, iteration counts, tie-breaking (the first best action) and attributes (``V``
and ``policy`` as tuples, ``iter``, ``time``, ``average_reward``, ...) — with the iterations in
Rust:

===========================  ==========================================================
class                        method
===========================  ==========================================================
``ValueIteration``           value iteration, span rule ``ε(1−γ)/γ``, pymdptoolbox's
                             iteration bound as ``max_iter`` when ``γ < 1``
``ValueIterationGS``         the same with in-place (Gauss–Seidel) sweeps
``PolicyIteration``          policy iteration, exact (``eval_type=0``) or iterative
                             (``eval_type=1``) evaluation
``PolicyIterationModified``  modified policy iteration
``RelativeValueIteration``   relative value iteration for the average reward
``FiniteHorizon``            backward induction over ``N`` stages
``QLearning``                pymdptoolbox's Q-learning, on NumPy's global generator
``LP``                       the linear program, by SciPy's HiGHS (pymdptoolbox's ``_LP``
                             uses cvxopt)
===========================  ==========================================================

>>> import rlcontrol.mdptoolbox as mdptoolbox, rlcontrol.mdptoolbox.example
>>> P, R = mdptoolbox.example.forest()
>>> vi = mdptoolbox.mdp.ValueIteration(P, R, 0.96)
>>> vi.run()
>>> vi.policy, vi.iter
((0, 0, 0), 4)
"""

from __future__ import annotations

import time
from typing import Any, Optional

import numpy as _np

import rlcontrol as _rlcontrol

from . import error as _error
from ._base import (
    MDP,
    MSG_STOP_EPSILON_OPTIMAL_POLICY,
    MSG_STOP_MAX_ITER,
    MSG_STOP_UNCHANGING_POLICY,
    UNLIMITED,
    below,
    print_table,
    require,
    to_float,
    to_int,
    vector,
)
from ._lp import LP
from ._qlearning import QLearning

_LP = LP

__all__ = [
    "LP",
    "MDP",
    "FiniteHorizon",
    "PolicyIteration",
    "PolicyIterationModified",
    "QLearning",
    "RelativeValueIteration",
    "ValueIteration",
    "ValueIterationGS",
]


def _stop_message(termination: str, converged: str) -> str:
    return converged if termination == "converged" else MSG_STOP_MAX_ITER


class FiniteHorizon(MDP):
    """Backward induction over ``N`` stages: ``V[:, N] = h``, then for ``n = N−1 … 0``
    ``V[:, n] = max_a (R_a + discount P_a V[:, n+1])`` and ``policy[:, n]`` its first best
    action.

    Arguments: ``transitions``, ``reward``, ``discount`` (see :class:`MDP`), ``N`` (> 0), ``h``
    (the terminal values, a number or one per state; default 0). After :meth:`run`: ``V``, a
    float array ``(S, N+1)``, and ``policy``, an int array ``(S, N)`` (arrays, not tuples, as
    in pymdptoolbox); there is no ``iter``.

    >>> import rlcontrol.mdptoolbox.example as example
    >>> P, R = example.forest()
    >>> fh = FiniteHorizon(P, R, 0.9, 3)
    >>> fh.run()
    >>> fh.V[:, 0].round(4).tolist(), fh.policy[:, 0].tolist()
    ([2.6973, 5.9373, 9.9373], [0, 0, 0])
    """

    def __init__(
        self, transitions: Any, reward: Any, discount: float, N: int, h: Optional[Any] = None
    ) -> None:
        self.N = to_int("N", N)
        require(self.N > 0, f"N must be greater than 0 (N = {self.N}).")
        MDP.__init__(self, transitions, reward, discount, None, None)
        del self.iter
        self.V = _np.zeros((self.S, self.N + 1))
        self.policy = _np.empty((self.S, self.N), dtype=int)
        if h is not None:
            terminal = _np.asarray(h, dtype=float)
            if terminal.ndim == 0:
                terminal = _np.full(self.S, float(terminal))
            self.V[:, self.N] = vector("h", terminal, self.S)

    def run(self) -> None:
        """Computes the stages backwards from ``V[:, N]``."""
        started = time.time()
        terminal = self.V[:, self.N].tolist()
        solver = _rlcontrol.FiniteHorizon(horizon=self.N, terminal_values=terminal)
        result = self._solve(solver)
        self.V[:, :] = result.v.T
        self.policy[:, :] = result.policy.T
        if self.verbose:
            for stage in range(self.N - 1, -1, -1):
                print("stage: %s, policy: %s" % (stage, self.policy[:, stage].tolist()))
        self.time = time.time() - started


class PolicyIteration(MDP):
    """Policy iteration: evaluate the policy, then improve it greedily on one Bellman backup
    of its values (the first best action), until the policy does not change or ``max_iter``
    policies have been evaluated.

    Arguments: ``transitions``, ``reward``, ``discount`` (see :class:`MDP`); ``policy0``, the
    first policy (default: the one greedy on the expected rewards); ``max_iter`` (default
    1000); ``eval_type``: 0 or ``"matrix"`` solves ``(I − γ P_h) V = R_h`` (a sparse LU here,
    ``numpy.linalg.solve`` in pymdptoolbox), 1 or ``"iterative"`` sweeps from ``V = 0`` until the
    change is below ``(1−γ)/γ · 10⁻⁴`` in max-norm or 10000 sweeps. At the iteration limit the
    last evaluated policy and its values are kept. After :meth:`run`: ``V``, ``policy``,
    ``iter``, ``time``.

    >>> import rlcontrol.mdptoolbox.example as example
    >>> P, R = example.forest()
    >>> pi = PolicyIteration(P, R, 0.9)
    >>> pi.run()
    >>> [round(v, 3) for v in pi.V], pi.policy
    ([26.244, 29.484, 33.484], (0, 0, 0))
    """

    def __init__(
        self,
        transitions: Any,
        reward: Any,
        discount: float,
        policy0: Optional[Any] = None,
        max_iter: int = 1000,
        eval_type: Any = 0,
    ) -> None:
        MDP.__init__(self, transitions, reward, discount, None, max_iter)
        if policy0 is None:
            self.policy = self._mdp.R.argmax(axis=1)
        else:
            policy = _np.asarray(policy0)
            require(
                policy.shape in ((self.S,), (self.S, 1), (1, self.S)),
                "'policy0' must a vector with length S.",
            )
            policy = policy.reshape(self.S)
            message = "'policy0' must be a vector of integers between 0 and A-1."
            require(policy.dtype.kind in "iuf" and not _np.mod(policy, 1).any(), message)
            require(bool((policy >= 0).all() and (policy < self.A).all()), message)
            self.policy = policy.astype(int)
        self.V = _np.zeros(self.S)
        if eval_type in (0, "matrix"):
            self.eval_type = "matrix"
        elif eval_type in (1, "iterative"):
            self.eval_type = "iterative"
        else:
            raise _error.ArgumentError(
                "'eval_type' should be '0' for matrix evaluation or '1' for iterative "
                "evaluation. The strings 'matrix' and 'iterative' can also be used."
            )

    def _settings(self) -> "_rlcontrol.PolicyIteration":
        common = dict(
            initial_policy=[int(a) for a in _np.asarray(self.policy).tolist()],
            max_iterations=self.max_iter,
            improvement="first-best-on-values",
        )
        if self.eval_type == "matrix":
            return _rlcontrol.PolicyIteration(evaluation="exact", **common)
        gamma = self.discount
        return _rlcontrol.PolicyIteration(
            evaluation="iterative",
            evaluation_tolerance=below(((1 - gamma) / gamma) * 0.0001),
            max_sweeps=10000,
            evaluation_residual="v",
            accept_sweep_limit=True,
            **common,
        )

    # ---- pymdptoolbox's private helpers, on the library's solvers ----

    def _computePpolicyPRpolicy(self) -> Any:
        """The transition matrix ``(S, S)`` and reward vector ``(S,)`` of ``self.policy``:
        row ``s`` of ``P[policy[s]]`` and ``R[policy[s]][s]`` (a sparse reward row when the
        rewards are sparse, as pymdptoolbox gives it)."""
        policy = _np.asarray(self.policy).reshape(self.S)
        Ppolicy = _np.empty((self.S, self.S))
        Rpolicy = _np.zeros(self.S)
        for action in range(self.A):
            rows = (policy == action).nonzero()[0]
            if rows.size == 0:
                continue
            block = self.P[action][rows, :]
            Ppolicy[rows, :] = block.toarray() if hasattr(block, "toarray") else block
            Rpolicy[rows] = _np.asarray(self.R[action]).reshape(self.S)[rows]
        if any(hasattr(r, "toarray") for r in self.R):
            import scipy.sparse as sparse

            return Ppolicy, sparse.csr_matrix(Rpolicy)
        return Ppolicy, Rpolicy

    def _evaluation(self, solver: Any) -> None:
        """``self.V`` as the library's policy evaluation of ``self.policy`` gives it."""
        policy = [int(a) for a in _np.asarray(self.policy).reshape(self.S).tolist()]
        with _error.translated():
            result = solver.solve(self._mdp, _np.asarray(policy))
        self.V = _np.asarray(result.v)

    def _evalPolicyIterative(self, V0: Any = 0, epsilon: float = 0.0001, max_iter: int = 10000) -> None:
        """``self.V`` by sweeps ``V ← R_h + γ P_h V`` from ``V0 = 0`` until a sweep changes
        ``V`` by less than ``(1−γ)/γ · epsilon`` in max-norm or ``max_iter`` sweeps
        (pymdptoolbox's private helper, run by the library's iterative policy evaluation; a
        ``V0`` other than 0 is not supported)."""
        require(_np.all(_np.asarray(V0) == 0), "the drop-in's _evalPolicyIterative starts from V0 = 0.")
        gamma = self.discount
        self._evaluation(
            _rlcontrol.PolicyEvaluation(
                method="iterative",
                tolerance=below(((1 - gamma) / gamma) * to_float("epsilon", epsilon)),
                max_sweeps=to_int("max_iter", max_iter),
                residual="v",
            )
        )

    def _evalPolicyMatrix(self) -> None:
        """``self.V`` solving ``(I − γ P_h) V = R_h`` (pymdptoolbox's private helper, by the
        library's exact evaluation, a sparse LU)."""
        self._evaluation(_rlcontrol.PolicyEvaluation(method="exact"))

    def run(self) -> None:
        """Runs policy iteration from ``policy0``."""
        started = time.time()
        result = self._solve(self._settings())
        last = result.policies[-1]
        self.iter = result.iterations
        if self.verbose:
            rows = zip(range(1, result.iterations + 1), result.policy_changes.tolist())
            stop = _stop_message(result.termination, MSG_STOP_UNCHANGING_POLICY)
            print_table("  Iteration\t\tNumber of different actions", rows, stop)
        self._finish(result.q[_np.arange(self.S), last], last, started)


class PolicyIterationModified(PolicyIteration):
    """Modified policy iteration: from ``V = min R / (1−γ)`` (0 when ``γ = 1``), each iteration
    takes one Bellman backup ``W`` with its first best policy; it stops when
    ``span(W − V) < ε(1−γ)/γ`` (``ε`` when ``γ = 1``), else evaluates the policy from ``W`` by at
    most ``max_iter`` sweeps, until the max-norm change is below ``(1−γ)/γ · ε``.

    Arguments: ``transitions``, ``reward``, ``discount``, ``epsilon`` (default 0.01),
    ``max_iter`` (the sweeps of each evaluation, default 10). As in pymdptoolbox the iterations
    themselves have no limit (Ctrl-C stops a run). After :meth:`run`: ``V``, ``policy``,
    ``iter``, ``time``.

    >>> import rlcontrol.mdptoolbox.example as example
    >>> P, R = example.forest()
    >>> pim = PolicyIterationModified(P, R, 0.9)
    >>> pim.run()
    >>> [round(v, 3) for v in pim.V], pim.policy
    ([21.814, 25.054, 29.054], (0, 0, 0))
    """

    def __init__(
        self,
        transitions: Any,
        reward: Any,
        discount: float,
        epsilon: float = 0.01,
        max_iter: int = 10,
    ) -> None:
        PolicyIteration.__init__(self, transitions, reward, discount, None, max_iter, 1)
        self.epsilon = to_float("epsilon", epsilon)
        require(self.epsilon > 0, f"'epsilon' must be greater than 0 (epsilon = {epsilon}).")
        gamma = self.discount
        if gamma != 1:
            self.thresh = self.epsilon * (1 - gamma) / gamma
            lowest = float(self._mdp.R.min())
            self.V = 1 / (1 - gamma) * lowest * _np.ones((self.S,))
        else:
            self.thresh = self.epsilon
            self.V = _np.zeros(self.S)
        self._initial_value = self.V.copy()

    def run(self) -> None:
        """Runs modified policy iteration from the initial ``V``."""
        started = time.time()
        gamma = self.discount
        solver = _rlcontrol.ModifiedPolicyIteration(
            tolerance=below(self.thresh),
            evaluation_tolerance=below(((1 - gamma) / gamma) * self.epsilon),
            evaluation_sweeps=self.max_iter,
            max_iterations=UNLIMITED,
            initial_value=self._initial_value.tolist(),
        )
        result = self._solve(solver)
        self.iter = result.iterations
        if self.verbose:
            rows = enumerate(result.residuals.tolist(), 1)
            print_table("  \tIteration\t\tV-variation", rows, None)
        self._finish(result.v, result.policy, started)


class RelativeValueIteration(MDP):
    """Relative value iteration for the average reward (undiscounted): ``W = T V − g`` with
    the gain ``g`` the last state's value, until ``span(W − V) < epsilon`` or ``max_iter``
    iterations; ``average_reward = g + min(W − V)``.

    Arguments: ``transitions``, ``reward``, ``epsilon`` (default 0.01), ``max_iter`` (default
    1000). After :meth:`run`: ``V``, ``policy``, ``average_reward``, ``gain``, ``iter``,
    ``time``.

    >>> import rlcontrol.mdptoolbox.example as example
    >>> P, R = example.forest()
    >>> rvi = RelativeValueIteration(P, R)
    >>> rvi.run()
    >>> round(rvi.average_reward, 12), rvi.policy, rvi.iter
    (3.24, (0, 0, 0), 4)
    """

    def __init__(
        self, transitions: Any, reward: Any, epsilon: float = 0.01, max_iter: int = 1000
    ) -> None:
        MDP.__init__(self, transitions, reward, None, epsilon, max_iter)
        self.discount = 1
        self.V = _np.zeros(self.S)
        self.gain = 0.0
        self.average_reward: Optional[float] = None

    def run(self) -> None:
        """Runs relative value iteration from ``V = 0``, ``g = 0``."""
        started = time.time()
        solver = _rlcontrol.RelativeValueIteration(
            tolerance=below(self.epsilon), max_iterations=self.max_iter
        )
        result = self._solve(solver)
        self.iter = result.iterations
        self.average_reward = result.average_reward
        self.gain = float(result.v[self.S - 1])
        if self.verbose:
            rows = enumerate(result.residuals.tolist(), 1)
            stop = _stop_message(result.termination, MSG_STOP_EPSILON_OPTIMAL_POLICY)
            print_table("  Iteration\t\tU variation", rows, stop)
        self._finish(result.v, result.policy, started)


class ValueIteration(MDP):
    """Value iteration: ``V ← max_a (R_a + γ P_a V)`` from ``initial_value`` until the span of
    the change is below ``ε(1−γ)/γ`` (``ε`` when ``γ = 1``) or ``max_iter`` iterations.

    Arguments: ``transitions``, ``reward``, ``discount`` (see :class:`MDP`), ``epsilon``
    (default 0.01), ``max_iter`` (default 1000; when ``γ < 1`` it is replaced by
    pymdptoolbox's bound on the iterations an ``ε``-optimal policy needs, Puterman's
    Theorem 6.6.6, as pymdptoolbox does), ``initial_value`` (0, or one value per state; a list
    or an array). After :meth:`run`: ``V``, ``policy``, ``iter``, ``time``. Where
    pymdptoolbox's bound is undefined (a first change of span 0, or rows that all reach the
    same states with the same probabilities), pymdptoolbox fails and the bound here is 1.

    >>> import rlcontrol.mdptoolbox.example as example
    >>> P, R = example.small()
    >>> vi = ValueIteration(P, R, 0.9)
    >>> vi.run()
    >>> [round(v, 6) for v in vi.V], vi.policy, vi.iter
    ([40.048625, 33.653712], (1, 0), 26)
    """

    _sweep = "jacobi"

    def __init__(
        self,
        transitions: Any,
        reward: Any,
        discount: float,
        epsilon: float = 0.01,
        max_iter: int = 1000,
        initial_value: Any = 0,
    ) -> None:
        MDP.__init__(self, transitions, reward, discount, epsilon, max_iter)
        if _np.ndim(initial_value) == 0 and initial_value == 0:
            self.V = _np.zeros(self.S)
        else:
            self.V = vector("The initial value", initial_value, self.S)
        self._initial_value = self.V.copy()
        if self.discount < 1:
            self._boundIter(self.epsilon)
            self.thresh = self.epsilon * (1 - self.discount) / self.discount
        else:
            self.thresh = self.epsilon

    def _boundIter(self, epsilon: float) -> None:
        """Sets ``max_iter`` to pymdptoolbox's bound of the iterations (``γ < 1``)."""
        with _error.translated():
            self.max_iter = _rlcontrol._rlcontrol.value_iteration_bound(
                self._mdp, epsilon, self._initial_value
            )

    def run(self) -> None:
        """Runs value iteration from ``initial_value``."""
        started = time.time()
        solver = _rlcontrol.ValueIteration(
            tolerance=below(self.thresh),
            stopping="span",
            max_iterations=self.max_iter,
            sweep=self._sweep,
            initial_value=self._initial_value.tolist(),
        )
        result = self._solve(solver)
        self.iter = result.iterations
        if self.verbose:
            rows = enumerate(result.residuals.tolist(), 1)
            stop = _stop_message(result.termination, MSG_STOP_EPSILON_OPTIMAL_POLICY)
            print_table("  Iteration\t\tV-variation", rows, stop)
        self._finish(result.v, result.policy, started)


class ValueIterationGS(ValueIteration):
    """Value iteration with Gauss–Seidel sweeps: the states in index order, each ``V(s)``
    overwritten at once; the same stopping rule and bound as :class:`ValueIteration`, then one
    more in-place pass that gives ``V`` and ``policy``.

    Arguments: as :class:`ValueIteration`, but ``max_iter`` defaults to 10 (it is replaced by
    the bound when ``γ < 1``). After :meth:`run`: ``V``, ``policy``, ``iter``, ``time``.

    >>> import rlcontrol.mdptoolbox.example as example
    >>> P, R = example.forest()
    >>> vigs = ValueIterationGS(P, R, 0.9)
    >>> vigs.run()
    >>> [round(v, 6) for v in vigs.V], vigs.policy
    ([25.583388, 28.830655, 32.830655], (0, 0, 0))
    """

    _sweep = "gauss-seidel"

    def __init__(
        self,
        transitions: Any,
        reward: Any,
        discount: float,
        epsilon: float = 0.01,
        max_iter: int = 10,
        initial_value: Any = 0,
    ) -> None:
        ValueIteration.__init__(
            self, transitions, reward, discount, epsilon, max_iter, initial_value
        )
