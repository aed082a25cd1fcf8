"""Example MDPs as pymdptoolbox's ``mdptoolbox.example`` builds them: :func:`forest`,
:func:`rand` and :func:`small`, returning ``(P, R)`` arrays in the same layouts and dtypes.

:func:`rand` draws from NumPy's global generator (``numpy.random``) with the same calls in the
same order as pymdptoolbox, so after the same ``numpy.random.seed(k)`` both give the same
arrays (pymdptoolbox marks the successor it adds to an empty row of ``mask`` in the user's
array; here that happens in a copy, with the same draws).
"""

from __future__ import annotations

from typing import Any, List, Optional, Tuple

import numpy as _np

from . import error as _error

__all__ = ["forest", "rand", "small"]


def _require(condition: bool, message: str) -> None:
    if not condition:
        raise _error.ArgumentError(message)


def forest(
    S: int = 3, r1: float = 4, r2: float = 2, p: float = 0.1, is_sparse: bool = False
) -> Tuple[Any, Any]:
    """The forest management problem: states ``0 … S−1`` are the forest's age classes, action 0
    waits and action 1 cuts.

    Waiting moves the forest one class older (staying in the oldest) with probability ``1−p``
    and burns it back to state 0 with probability ``p``; cutting always returns it to state 0.
    Rewards: waiting in the oldest state earns ``r1``, cutting earns 1 in states ``1 … S−2``
    and ``r2`` in the oldest, everything else 0.

    Returns ``(P, R)``: ``P`` a float64 array ``(2, S, S)`` (``is_sparse=False``) or a list of
    two SciPy CSR matrices (the first float64, the second int64, as pymdptoolbox gives them),
    and ``R`` a float64 array ``(S, 2)``. Needs ``S > 1``, ``r1 > 0``, ``r2 > 0`` and
    ``0 ≤ p ≤ 1`` (else :class:`~rlcontrol.mdptoolbox.error.ArgumentError`).

    >>> P, R = forest()
    >>> R.tolist()
    [[0.0, 0.0], [0.0, 1.0], [4.0, 2.0]]
    """
    _require(S > 1, f"The number of states S must be greater than 1 (S = {S}).")
    _require(r1 > 0 and r2 > 0, f"The rewards must be non-negative (r1 = {r1}, r2 = {r2}).")
    _require(0 <= p <= 1, f"The probability p must be in [0; 1] (p = {p}).")
    states = _np.arange(S)
    older = _np.minimum(states + 1, S - 1)
    if is_sparse:
        import scipy.sparse as sparse

        # Every row: p to state 0, 1 − p to the next older state (the oldest stays).
        rows = _np.concatenate([states, states])
        columns = _np.concatenate([_np.zeros(S, dtype=int), older])
        values = [p] * S + [1 - p] * S
        wait = sparse.coo_matrix((values, (rows, columns)), shape=(S, S)).tocsr()
        cut = sparse.coo_matrix(
            ([1] * S, (states, _np.zeros(S, dtype=int))), shape=(S, S)
        ).tocsr()
        P: Any = [wait, cut]
    else:
        P = _np.zeros((2, S, S))
        P[0, states[:-1], states[1:]] = 1 - p
        P[0, S - 1, S - 1] = 1 - p
        P[0, :, 0] = p
        P[1, :, 0] = 1
    R = _np.zeros((S, 2))
    R[S - 1, 0] = r1
    R[1:, 1] = 1
    R[S - 1, 1] = r2
    return P, R


def _mask_row(mask: Any, action: int, state: int) -> Any:
    """The mask of one row: a view into the private copy of the mask, so that a successor
    added to an empty row stays for the next actions (pymdptoolbox adds it to the user's
    mask, which the later actions then read)."""
    return mask[action, state] if mask.ndim == 3 else mask[state]


def _rand_dense(states: int, actions: int, mask: Optional[Any]) -> Tuple[Any, Any]:
    random = _np.random
    P = _np.zeros((actions, states, states))
    R = _np.zeros((actions, states, states))
    for action in range(actions):
        for state in range(states):
            if mask is None:
                # Each successor is kept when its draw exceeds one more draw.
                row = random.random(states)
                cut = random.random()
                row = _np.where(row <= cut, 0.0, 1.0)
            else:
                row = _mask_row(mask, action, state)
            if row.sum() == 0:
                row[random.randint(0, states)] = 1
            weights = row * random.random(states)
            P[action][state] = weights / weights.sum()
            R[action][state] = row * (2 * random.random(states) - _np.ones(states, dtype=int))
    return P, R


def _rand_sparse(states: int, actions: int, mask: Optional[Any]) -> Tuple[List[Any], List[Any]]:
    import scipy.sparse as sparse

    random = _np.random
    P: List[Any] = []
    R: List[Any] = []
    for action in range(actions):
        pointers = [0]
        columns: List[Any] = []
        probabilities: List[Any] = []
        rewards: List[Any] = []
        for state in range(states):
            if mask is None:
                row = random.random(states)
                row = _np.where(row <= 2 / 3.0, 0.0, 1.0)
            else:
                row = _mask_row(mask, action, state)
            count = int(row.sum())
            if count == 0:
                row[random.randint(0, states)] = 1
                count = 1
            successors = row.nonzero()[0]
            weights = random.random(count)
            weights = weights / weights.sum()
            reward = 2 * random.random(count) - _np.ones(count)
            columns.append(successors)
            probabilities.append(weights)
            rewards.append(reward)
            pointers.append(pointers[-1] + len(successors))
        indices = _np.concatenate(columns)
        for values, out in ((probabilities, P), (rewards, R)):
            matrix = sparse.csr_matrix(
                (_np.concatenate(values), indices.copy(), _np.array(pointers)),
                shape=(states, states),
            )
            # pymdptoolbox fills a dictionary-of-keys matrix, which stores no zeros.
            matrix.eliminate_zeros()
            out.append(matrix)
    return P, R


def rand(S: int, A: int, is_sparse: bool = False, mask: Optional[Any] = None) -> Tuple[Any, Any]:
    """A random MDP with ``S`` states and ``A`` actions, drawn from ``numpy.random``.

    Each row keeps a random subset of successors (given by ``mask``, ``(S, S)`` or
    ``(A, S, S)`` of 0 and 1, when set), with random probabilities and rewards in ``[−1, 1)``
    on the kept successors; a row left empty gets one random successor. Returns ``(P, R)``:
    dense float64 arrays ``(A, S, S)`` and ``(A, S, S)``, or (``is_sparse=True``) two lists of
    ``A`` SciPy CSR matrices ``(S, S)``. The draws are pymdptoolbox's, call for call.
    """
    _require(S > 1, f"The number of states S must be greater than 1 (S = {S}).")
    _require(A > 1, f"The number of actions A must be greater than 1 (A = {A}).")
    if mask is not None:
        shape = getattr(mask, "shape", None)
        if shape is None:
            # pymdptoolbox raises a TypeError here.
            raise TypeError("'mask' must be a numpy array or matrix.")
        _require(tuple(shape) in ((S, S), (A, S, S)), "'mask' must have dimensions S×S or A×S×S.")
        # A SciPy sparse mask (pymdptoolbox takes one) as its dense 0/1 array.
        mask = _np.array(mask.toarray() if hasattr(mask, "toarray") else mask, dtype=float)
    if is_sparse:
        return _rand_sparse(S, A, mask)
    return _rand_dense(S, A, mask)


def small() -> Tuple[Any, Any]:
    """A two-state, two-action MDP: ``P = [[[0.5, 0.5], [0.8, 0.2]], [[0, 1], [0.1, 0.9]]]``
    (float64) and ``R = [[5, 10], [−1, 2]]`` (int64, ``(S, A)``)."""
    P = _np.array([[[0.5, 0.5], [0.8, 0.2]], [[0.0, 1.0], [0.1, 0.9]]])
    R = _np.array([[5, 10], [-1, 2]])
    return P, R
