"""Checks of MDP arrays, as pymdptoolbox's ``mdptoolbox.util`` makes them.

:func:`check` accepts the layouts pymdptoolbox accepts — ``P`` as a dense ``(A, S, S)`` array
or a sequence (list, tuple, object array) of ``A`` ``(S, S)`` matrices, dense or SciPy sparse;
``R`` as ``(S, A)``, ``(S,)``, ``(A, S, S)`` or a sequence of ``A`` ``(S, S)`` matrices — and
raises the classes of :mod:`rlcontrol.mdptoolbox.error` with pymdptoolbox's messages: a
transition matrix must be square (``SquareError``), its rows must sum to one within
``10 ε_machine`` (``StochasticError``; NaN rows fail this too) and its entries must be
non-negative (``NonNegativeError``); shapes that do not fit raise ``InvalidError``.

Where pymdptoolbox fails with an unrelated exception (a ``ValueError`` from unpacking the shape
of a 1-D element, an ``IndexError`` on an empty list), these checks raise ``InvalidError``.
"""

from __future__ import annotations

from typing import Any, Tuple

import numpy as _np

from . import error as _error

__all__ = [
    "check",
    "checkSquareStochastic",
    "getSpan",
    "isNonNegative",
    "isSquare",
    "isStochastic",
]

#: pymdptoolbox's messages for malformed arrays.
MESSAGES = {
    "mat_nonneg": "Transition probabilities must be non-negative.",
    "mat_square": "A transition probability matrix must be square, with dimensions S×S.",
    "mat_stoch": "Each row of a transition probability matrix must sum to one (1).",
    "obj_shape": (
        "Object arrays for transition probabilities and rewards must have only 1 dimension: "
        "the number of actions A. Each element of the object array contains an SxS ndarray "
        "or matrix."
    ),
    "obj_square": (
        "Each element of an object array for transition probabilities and rewards must "
        "contain an SxS ndarray or matrix; i.e. P[a].shape = (S, S) or R[a].shape = (S, S)."
    ),
    "P_shape": (
        "The transition probability array must have the shape (A, S, S)  with S : number of "
        "states greater than 0 and A : number of actions greater than 0. i.e. "
        "R.shape = (A, S, S)"
    ),
    "PR_incompat": "Incompatibility between P and R dimensions.",
    "R_shape": (
        "The reward matrix R must be an array of shape (A, S, S) or (S, A) with S : number of "
        "states greater than 0 and A : number of actions greater than 0. i.e. "
        "R.shape = (S, A) or (A, S, S)."
    ),
}

#: The largest deviation of a row sum from 1 that pymdptoolbox accepts.
STOCHASTIC_TOLERANCE = 10 * _np.spacing(_np.float64(1))


def is_sparse(matrix: Any) -> bool:
    """Whether ``matrix`` is a SciPy sparse matrix or array (False when SciPy is missing)."""
    try:
        import scipy.sparse
    except ImportError:  # pragma: no cover - SciPy is a test dependency
        return False
    return bool(scipy.sparse.issparse(matrix))


def _shape_of(matrix: Any) -> Tuple[int, ...]:
    shape = getattr(matrix, "shape", None)
    if shape is None:
        raise AttributeError("no shape")
    return tuple(shape)


def _matrices_dimensions(arrays: Any) -> Tuple[int, int, int]:
    """``(len, rows, columns)`` of a sequence of 2-D matrices that all have the same shape."""
    count = len(arrays)
    if count == 0:
        return 0, 0, 0
    first = _shape_of(arrays[0])
    if len(first) != 2:
        raise _error.InvalidError(MESSAGES["obj_square"])
    for a in range(1, count):
        if _shape_of(arrays[a]) != first:
            raise _error.InvalidError(MESSAGES["obj_square"])
    return count, first[0], first[1]


def _rewards_dimensions(reward: Any, actions: int, states: int) -> Tuple[int, int, int]:
    """``(A, S, S)`` of a reward given as a sequence: ``A`` matrices or ``S`` numbers."""
    try:
        length = len(reward)
    except TypeError:
        raise _error.InvalidError(MESSAGES["R_shape"]) from None
    elements_are_matrices = length > 0 and _np.ndim(reward[0]) == 2
    if length == actions and (elements_are_matrices or length != states):
        try:
            return _matrices_dimensions(reward)
        except AttributeError:
            raise _error.InvalidError(MESSAGES["R_shape"]) from None
    if length == states:
        return actions, length, length
    raise _error.InvalidError(MESSAGES["R_shape"])


def isSquare(matrix: Any) -> bool:
    """Whether ``matrix`` is a square 2-D matrix."""
    try:
        shape = _shape_of(matrix)
    except AttributeError:
        try:
            shape = _np.shape(_np.asarray(matrix))
        except ValueError:
            return False
    return len(shape) == 2 and shape[0] == shape[1]


def _row_sums(matrix: Any) -> Any:
    if not hasattr(matrix, "sum") or not hasattr(matrix, "shape"):
        matrix = _np.asarray(matrix)
    return _np.asarray(matrix.sum(axis=1)).reshape(-1)


def isStochastic(matrix: Any) -> bool:
    """Whether every row of ``matrix`` sums to one within ``10 ε_machine`` (pymdptoolbox's
    rule; a NaN makes the matrix not stochastic)."""
    deviation = _np.abs(_row_sums(matrix) - 1.0)
    return bool(deviation.max() <= STOCHASTIC_TOLERANCE)


def isNonNegative(matrix: Any) -> bool:
    """Whether every entry of ``matrix`` is ``≥ 0`` (for a sparse matrix, every stored entry)."""
    if is_sparse(matrix):
        return bool((matrix.data >= 0).all())
    return bool((_np.asarray(matrix) >= 0).all())


def checkSquareStochastic(matrix: Any) -> None:
    """Raises ``SquareError``, ``StochasticError`` or ``NonNegativeError`` (checked in this
    order) unless ``matrix`` is a square, row-stochastic, non-negative matrix."""
    if not isSquare(matrix):
        raise _error.SquareError
    if not isStochastic(matrix):
        raise _error.StochasticError
    if not isNonNegative(matrix):
        raise _error.NonNegativeError


def check(P: Any, R: Any) -> None:
    """Raises an error of :mod:`rlcontrol.mdptoolbox.error` unless ``P`` and ``R`` define an
    MDP; returns None otherwise.

    ``P``: ``(A, S, S)`` or a sequence of ``A`` ``(S, S)`` matrices (dense or sparse). ``R``:
    ``(S, A)``, ``(S,)``, ``(A, S, S)`` or a sequence of ``A`` ``(S, S)`` matrices. Shapes that
    do not fit raise ``InvalidError``; then every ``P[a]`` must pass
    :func:`checkSquareStochastic`.
    """
    ndim = getattr(P, "ndim", None)
    if ndim == 3:
        actions, states, _ = P.shape
    elif ndim is None or ndim == 1:
        try:
            actions, states, _ = _matrices_dimensions(P)
        except (AttributeError, TypeError):
            raise _error.InvalidError(MESSAGES["P_shape"]) from None
    else:
        raise _error.InvalidError(MESSAGES["P_shape"])
    if actions <= 0:
        raise _error.InvalidError("The number of actions in P must be greater than 0.")
    if states <= 0:
        raise _error.InvalidError("The number of states in P must be greater than 0.")
    ndim = None if is_sparse(R) else getattr(R, "ndim", None)
    if is_sparse(R):
        rows, reward_actions = R.shape
        columns = rows
    elif ndim is None or ndim == 1:
        reward_actions, rows, columns = _rewards_dimensions(R, actions, states)
    elif ndim == 2:
        rows, reward_actions = R.shape
        columns = rows
    elif ndim == 3:
        reward_actions, rows, columns = R.shape
    else:
        raise _error.InvalidError(MESSAGES["R_shape"])
    if rows <= 0:
        message = "The number of states in R must be greater than 0."
    elif reward_actions <= 0:
        message = "The number of actions in R must be greater than 0."
    elif rows != columns:
        message = "The matrix R must be square with respect to states."
    elif states != rows:
        message = "The number of states must agree in P and R."
    elif actions != reward_actions:
        message = "The number of actions must agree in P and R."
    else:
        message = ""
    if message:
        raise _error.InvalidError(message)
    for a in range(actions):
        checkSquareStochastic(P[a])


def getSpan(W: Any) -> Any:
    """The span of ``W``: ``max W − min W``."""
    W = _np.asarray(W)
    return W.max() - W.min()
