"""Seeds and counts given from Python, checked once for every front end of the package.

Gymnasium takes any non-negative integer as a seed; the library's generators take 64 bits.
A seed below ``2**64`` is used as it is; a larger one is folded to 64 bits by NumPy's
``SeedSequence`` (as NumPy folds any seed into its generator's state), so that every seed
Gymnasium accepts is accepted here too and gives a reproducible run.
"""

from __future__ import annotations

import numbers
from typing import Any, Optional

import numpy as np

from ._rlcontrol import InvalidInputError

#: The library's seeds are 64-bit.
SEED_LIMIT = 2**64


def seed_value(seed: Any, name: str = "seed") -> int:
    """``seed`` as the library's 64-bit seed, or an error naming ``name`` and what is accepted."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise InvalidInputError(f"{name} = {seed!r}: expected a non-negative integer")
    seed = int(seed)
    if seed < 0:
        raise InvalidInputError(f"{name} = {seed}: expected a non-negative integer")
    if seed >= SEED_LIMIT:
        return int(np.random.SeedSequence(seed).generate_state(1, np.uint64)[0])
    return seed


def count_value(value: Any, name: str, minimum: int = 1, maximum: Optional[int] = None) -> int:
    """A count (episodes, trials, steps, copies) as an ``int`` in ``[minimum, maximum]``, or an
    error naming ``name`` and the range."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidInputError(f"{name} = {value!r}: expected an integer of at least {minimum}")
    value = int(value)
    if value < minimum or (maximum is not None and value > maximum):
        upper = "" if maximum is None else f" and at most {maximum}"
        raise InvalidInputError(f"{name} = {value}: expected an integer of at least {minimum}{upper}")
    return value


def real_value(value: Any, name: str) -> float:
    """``value`` as a float (a real number, not a bool or a string), or an error naming
    ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidInputError(f"{name} = {value!r}: expected a real number")
    return float(value)
