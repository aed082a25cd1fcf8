"""The built-in systems of rlcontrol.

``build("forest:states=10,p=0.2")`` builds a system from its name and ``key=value``
parameters (the others keep their defaults): a :class:`rlcontrol.FiniteMdp` for the finite
systems (cleaning robot, gridworld mazes, MDPToolbox's forest, random sparse MDPs), a
:class:`rlcontrol.System` for the continuous ones (the DC motor, the pendulum swing-up).
``names()`` lists them and ``info(name)`` tells a system's parameters and defaults.
"""

from typing import Any, Dict, List, Union

from ._rlcontrol import FiniteMdp, System, build_system, system_info, system_names

__all__ = ["build", "info", "names"]


def build(spec: str) -> Union[FiniteMdp, System]:
    """The built-in system ``spec`` names: ``"name"`` or ``"name:key=value,..."``.

    An unknown name or parameter, or a bad value, raises ``rlcontrol.InvalidInputError``.
    """
    return build_system(spec)


def names() -> List[str]:
    """The names of the built-in systems, in the catalog's order."""
    return system_names()


def info(name: str) -> Dict[str, Any]:
    """The catalog entry of system ``name``: ``name``, ``summary``, ``kind`` (``"finite"`` or
    ``"continuous"``) and ``parameters`` (each with its ``default`` and ``description``)."""
    return system_info(name)
