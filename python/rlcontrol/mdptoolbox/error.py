"""The exceptions of ``rlcontrol.mdptoolbox``: pymdptoolbox's classes, inside rlcontrol's family.

pymdptoolbox raises ``InvalidError`` (a malformed MDP), ``SquareError``, ``StochasticError``
and ``NonNegativeError`` (a transition matrix that is not square, not row-stochastic or has a
negative entry), all subclasses of ``Error``. Here the same classes exist with the same
meaning, and each is also a ``rlcontrol.Error`` — the malformed-input ones a
``rlcontrol.InvalidInputError``, hence a ``ValueError`` — so both ``except
mdptoolbox.error.Error`` and ``except rlcontrol.Error`` catch them.

Two classes are added. :class:`ArgumentError` is what pymdptoolbox signals with a failed
``assert`` (a discount outside ``]0, 1]``, a non-positive ``epsilon``, ``max_iter``, ``N``,
...): it is also an ``AssertionError``, so code written against pymdptoolbox keeps catching it.
:class:`SingularError` is a policy evaluation whose linear system has no unique solution (where
pymdptoolbox's ``numpy.linalg.solve`` raises ``LinAlgError``, which it also is).

Errors raised by rlcontrol itself while building or solving the model (a NaN reward, for
instance) reach the caller as these classes, with rlcontrol's one-line message.
"""

from __future__ import annotations

import contextlib
from typing import Iterator, Optional

import numpy as _np

import rlcontrol as _rlcontrol

__all__ = [
    "ArgumentError",
    "Error",
    "InvalidError",
    "NonNegativeError",
    "SingularError",
    "SquareError",
    "StochasticError",
]


class Error(_rlcontrol.Error):
    """The base class of every exception of ``rlcontrol.mdptoolbox`` (a ``rlcontrol.Error``).

    ``str(error)`` and ``error.message`` are the one-line message.
    """

    #: The message when none is given.
    default_msg = "The MDP could not be solved."

    def __init__(self, msg: Optional[str] = None) -> None:
        message = self.default_msg if msg is None else str(msg)
        super().__init__(message)
        #: The one-line message (pymdptoolbox's attribute name).
        self.message = message

    def __str__(self) -> str:
        return self.message


class InvalidError(Error, _rlcontrol.InvalidInputError):
    """The arrays do not define an MDP: wrong shapes, dimensions that disagree, values that are
    not finite (also a ``rlcontrol.InvalidInputError`` and a ``ValueError``)."""

    default_msg = "The transition probabilities and rewards do not define an MDP."


class NonNegativeError(Error, _rlcontrol.InvalidInputError):
    """A transition probability matrix has a negative entry."""

    default_msg = "The transition probability matrix is negative."


class SquareError(Error, _rlcontrol.InvalidInputError):
    """A transition probability matrix is not square."""

    default_msg = "The transition probability matrix is not square."


class StochasticError(Error, _rlcontrol.InvalidInputError):
    """A row of a transition probability matrix does not sum to one (within ``10 ε_machine``,
    pymdptoolbox's rule); a NaN probability gives this error too."""

    default_msg = "The transition probability matrix is not stochastic."


class ArgumentError(Error, _rlcontrol.InvalidInputError, AssertionError):
    """A bad argument of a solver or an example (a discount outside ``]0, 1]``, a non-positive
    ``epsilon``, ...). pymdptoolbox signals these with ``assert``; this class is also an
    ``AssertionError`` so that code catching that keeps working, and a ``ValueError``."""

    default_msg = "An argument is out of its range."


class SingularError(Error, _rlcontrol.SingularError, _np.linalg.LinAlgError):
    """The linear system of an exact policy evaluation, ``(I − γ P_h) V = R_h``, has no unique
    solution (with ``γ = 1``; also a ``numpy.linalg.LinAlgError``, as pymdptoolbox raises)."""

    default_msg = "The linear system of the policy evaluation is singular."


@contextlib.contextmanager
def translated() -> Iterator[None]:
    """Re-raises rlcontrol's errors as the classes of this module (with the same message).

    ``InvalidInputError`` becomes :class:`InvalidError`, ``SingularError`` becomes
    :class:`SingularError`, any other ``rlcontrol.Error`` becomes :class:`Error`; the errors of
    this module pass unchanged.
    """
    try:
        yield
    except Error:
        raise
    except _rlcontrol.InvalidInputError as error:
        raise InvalidError(str(error)) from error
    except _rlcontrol.SingularError as error:
        raise SingularError(str(error)) from error
    except _rlcontrol.Error as error:
        raise Error(str(error)) from error
