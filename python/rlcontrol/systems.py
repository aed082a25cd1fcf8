"""The built-in systems of rlcontrol.

``build("forest:states=10,p=0.2")`` builds a system from its name and ``key=value``
parameters (the others keep their defaults): a :class:`rlcontrol.FiniteMdp` for the finite
systems (cleaning robot, gridworld mazes, MDPToolbox's forest, random sparse MDPs), a
:class:`rlcontrol.System` for the continuous ones (the DC motor, the pendulum swing-up).
``names()`` lists them and ``info(name)`` tells a system's parameters and defaults.
"""

from typing import Any, Dict, List, Literal, Union, overload

from ._rlcontrol import FiniteMdp, System, build_system, system_info, system_names

__all__ = ["CONTINUOUS", "FINITE", "build", "info", "names"]

#: The names of the finite systems (``build`` gives a :class:`rlcontrol.FiniteMdp`).
FiniteName = Literal["cleaning-robot", "stochastic-cleaning-robot", "gridworld", "forest", "random"]
#: The names of the continuous systems (``build`` gives a :class:`rlcontrol.System`).
ContinuousName = Literal[
    "dc-motor",
    "pendulum",
    "car-on-hill",
    "mountain-car",
    "cart-pole",
    "acrobot",
    "double-integrator",
    "robot-arm",
]
FINITE = FiniteName.__args__  # type: ignore[attr-defined]
CONTINUOUS = ContinuousName.__args__  # type: ignore[attr-defined]


@overload
def build(spec: FiniteName) -> FiniteMdp: ...
@overload
def build(spec: ContinuousName) -> System: ...
@overload
def build(spec: str) -> Union[FiniteMdp, System]: ...
def build(spec: str) -> Union[FiniteMdp, System]:
    """The built-in system ``spec`` names: ``"name"`` or ``"name:key=value,..."``.

    A bare finite name (``"cleaning-robot"``) is typed as a :class:`FiniteMdp`, a bare
    continuous one (``"dc-motor"``) as a :class:`System`, so type checkers follow the
    README's flow; with parameters the type is the union. An unknown name or parameter, or a
    bad value, raises ``rlcontrol.InvalidInputError``.
    """
    return build_system(spec)


def names() -> List[str]:
    """The names of the built-in systems, in the catalog's order."""
    return system_names()


def info(name: str) -> Dict[str, Any]:
    """The catalog entry of system ``name``: ``name``, ``summary``, ``kind`` (``"finite"`` or
    ``"continuous"``) and ``parameters`` (each with its ``default`` and ``description``)."""
    return system_info(name)
