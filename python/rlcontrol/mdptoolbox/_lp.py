"""The linear program of a discounted MDP, solved by SciPy's HiGHS.

pymdptoolbox's ``_LP`` solves ``min Σ_s V(s)`` subject to ``V ≥ R_a + γ P_a V`` for every
action with cvxopt; here the same program goes to ``scipy.optimize.linprog`` (HiGHS, sparse
constraints), and, as in pymdptoolbox, one Bellman backup of the solution gives ``V`` and the
first best ``policy``.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as _np

import rlcontrol as _rlcontrol

from . import error as _error
from . import util as _util
from ._base import MDP


class LP(MDP):
    """A discounted MDP solved as a linear program (``scipy.optimize.linprog``, HiGHS).

    ``min Σ_s V(s)`` subject to ``(γ P_a − I) V ≤ −R_a`` for every action ``a``, ``V`` free;
    then ``V`` and ``policy`` from one Bellman backup of the solution. Arguments:
    ``transitions``, ``reward``, ``discount`` (see :class:`MDP`). After :meth:`run`: ``V``,
    ``policy``, ``time``. Needs SciPy (pymdptoolbox's ``_LP`` needs cvxopt); a program HiGHS
    cannot solve (with ``discount = 1`` it is usually infeasible or unbounded) raises
    :class:`~rlcontrol.mdptoolbox.error.Error` with HiGHS's message.

    >>> import rlcontrol.mdptoolbox.example as example
    >>> P, R = example.forest()
    >>> lp = LP(P, R, 0.9)
    >>> lp.run()
    >>> [round(v, 6) for v in lp.V], lp.policy
    ([26.244, 29.484, 33.484], (0, 0, 0))
    """

    def __init__(self, transitions: Any, reward: Any, discount: float) -> None:
        try:
            import scipy.optimize  # noqa: F401
            import scipy.sparse  # noqa: F401
        except ImportError:
            raise ImportError(
                "The python module scipy is required to use linear programming functionality."
            ) from None
        MDP.__init__(self, transitions, reward, discount, None, None)

    def run(self) -> None:
        """Solves the linear program, then takes one Bellman backup of its solution."""
        import scipy.optimize
        import scipy.sparse

        started = time.time()
        identity = scipy.sparse.identity(self.S, format="csr")
        blocks = []
        for a in range(self.A):
            matrix = self.P[a] if _util.is_sparse(self.P[a]) else _np.asarray(self.P[a])
            blocks.append(self.discount * scipy.sparse.csr_matrix(matrix) - identity)
        constraints = scipy.sparse.vstack(blocks, format="csr")
        bounds = -_np.concatenate(self.R)
        solution = scipy.optimize.linprog(
            _np.ones(self.S),
            A_ub=constraints,
            b_ub=bounds,
            bounds=(None, None),
            method="highs",
        )
        if solution.status != 0 or solution.x is None:
            raise _error.Error(f"The linear program of the MDP has no solution: {solution.message}")
        backup = _rlcontrol.ValueIteration(max_iterations=1, initial_value=solution.x.tolist())
        result = self._solve(backup)
        self._finish(result.v, result.policy, started)
