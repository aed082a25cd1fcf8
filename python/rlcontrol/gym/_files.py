"""The file of a learned model (:meth:`rlcontrol.gym.Learned.save`, :meth:`rlcontrol.gym.Model.save`):
JSON, never pickle.

::

    {
      "format": "rlcontrol.gym model",     # refused unless this
      "version": 1,                         # refused unless a version this package reads
      "algorithm": "q-learning",
      "settings": {...},                    # the learner's settings as the library used them
      "gamma": 0.99, "seed": 0, "exploration_rate": 0.05,
      "observation_space": {"kind": "Discrete", "n": 16, "start": 0}
                        | {"kind": "Box", "shape": [2], "dtype": "float32", "low": [...], "high": [...]},
      "action_space": (the same forms),
      "actions": [0, 1, 2, 3],              # what each action index passes to env.step
      "q": {"kind": "table", "values": [[...], ...]}          # the (S, A) Q-table, exact floats
         | {"kind": "function", "function": {...}},           # the library's serde form
      "training": {"returns": [...], "lengths": [...], "steps": 1972, ...},
      "model": {"algorithm": ..., "seed": ..., "settings": {...}}   # Model.save only
    }

Floats are written by ``repr`` (Python's ``json``), which reads back to the same double; the
Q-function's form is the library's serde JSON (``FittedQ``: a linear approximator's basis and
``θ``), written and read by ``serde_json`` with exact round trips. A non-finite float outside
the Q-function (an unbounded observation bound, say) is written as the string ``"inf"``,
``"-inf"`` or ``"nan"``.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Dict, List, Optional, Union

import numpy as np
from gymnasium import spaces

from .._rlcontrol import InvalidInputError, _restore_learned

#: The ``format`` of the files this module writes.
FORMAT = "rlcontrol.gym model"
#: The version written; the versions read.
VERSION = 1
READS = (1,)

PathLike = Union[str, "os.PathLike[str]"]


def _number(value: float) -> Union[float, str]:
    value = float(value)
    if math.isfinite(value):
        return value
    return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")


def floats(values: Any) -> Any:
    """Nested lists of floats (non-finite ones as strings) from an array or a number."""
    array = np.asarray(values, dtype=np.float64)
    if array.ndim == 0:
        return _number(float(array))
    return [floats(row) for row in array] if array.ndim > 1 else [_number(v) for v in array.tolist()]


def read_floats(values: Any) -> np.ndarray:
    """The float64 array of :func:`floats`' nested lists."""

    def one(v: Any) -> Any:
        if isinstance(v, list):
            return [one(x) for x in v]
        if isinstance(v, str):
            return float(v)
        return v

    return np.asarray(one(values), dtype=np.float64)


def space_to_json(space: Any) -> Optional[Dict[str, Any]]:
    """A ``Discrete`` or ``Box`` space as JSON (None for no space)."""
    if space is None:
        return None
    if isinstance(space, spaces.Discrete):
        return {"kind": "Discrete", "n": int(space.n), "start": int(space.start)}
    if isinstance(space, spaces.Box):
        return {
            "kind": "Box",
            "shape": list(space.shape),
            "dtype": str(space.dtype),
            "low": floats(space.low.ravel()),
            "high": floats(space.high.ravel()),
        }
    raise InvalidInputError(f"the space {space} is neither Discrete nor Box")


def space_from_json(data: Optional[Dict[str, Any]]) -> Any:
    """The space of :func:`space_to_json`."""
    if data is None:
        return None
    if data.get("kind") == "Discrete":
        return spaces.Discrete(int(data["n"]), start=int(data["start"]))
    if data.get("kind") == "Box":
        shape = tuple(int(k) for k in data["shape"])
        dtype = np.dtype(data["dtype"])
        low = read_floats(data["low"]).astype(dtype).reshape(shape)
        high = read_floats(data["high"]).astype(dtype).reshape(shape)
        return spaces.Box(low=low, high=high, shape=shape, dtype=dtype)
    raise InvalidInputError(f"an unknown space in the file: {data!r}")


def actions_to_json(actions: List[Any]) -> List[Any]:
    """What each action index passes to ``env.step``: ints, or nested lists of floats."""
    out: List[Any] = []
    for a in actions:
        if isinstance(a, (int, np.integer)) and not isinstance(a, bool):
            out.append(int(a))
        else:
            out.append(floats(a))
    return out


def actions_from_json(data: List[Any], action_space: Any) -> List[Any]:
    """The actions of :func:`actions_to_json`, as :func:`rlcontrol.gym.action_list` makes them."""
    if isinstance(action_space, spaces.Box):
        return [read_floats(a).astype(action_space.dtype).reshape(action_space.shape) for a in data]
    return [int(a) for a in data]


def write(path: PathLike, document: Dict[str, Any]) -> None:
    """Writes the document (``format`` and ``version`` first)."""
    head = {"format": FORMAT, "version": VERSION}
    text = json.dumps({**head, **document}, indent=1, allow_nan=False)
    with open(os.fspath(path), "w", encoding="utf-8") as f:
        f.write(text + "\n")


def read(path: PathLike) -> Dict[str, Any]:
    """The document in ``path``; refuses a file that is not a model file of a version read."""
    name = os.fspath(path)
    try:
        with open(name, encoding="utf-8") as f:
            document = json.load(f)
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise InvalidInputError(f"{name} is not an rlcontrol.gym model file (not JSON: {e})") from None
    kind = document.get("format") if isinstance(document, dict) else None
    if kind != FORMAT:
        raise InvalidInputError(
            f"{name} is not an rlcontrol.gym model file: its format is {kind!r}, not {FORMAT!r}"
        )
    version = document.get("version")
    if version not in READS:
        raise InvalidInputError(
            f"{name} is an rlcontrol.gym model file of version {version!r}; this rlcontrol reads version "
            + ", ".join(map(str, READS))
        )
    checked: Dict[str, Any] = document
    return checked


def q_to_json(q: Any, tabular: bool) -> Dict[str, Any]:
    """The Q-table (exact floats) or the Q-function (the library's serde form)."""
    if tabular:
        return {"kind": "table", "values": floats(q)}
    return {"kind": "function", "function": q.to_dict()}


def q_from_json(data: Dict[str, Any]) -> Any:
    """The Q-table or Q-function of :func:`q_to_json`."""
    if data.get("kind") == "table":
        values = read_floats(data["values"])
        if values.ndim != 2:
            raise InvalidInputError("the file's Q-table is not a table (S, A)")
        return values
    if data.get("kind") == "function":
        return _restore_learned("QFunction", json.dumps(data["function"], allow_nan=False))
    raise InvalidInputError(f"the file's Q-function has the unknown kind {data.get('kind')!r}")
