"""``rlcontrol.gym.to_mdp``: a toy-text environment's model ``P`` as a finite MDP for the exact
solvers."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._rlcontrol import FiniteMdp, InvalidInputError


def to_mdp(env: Any, gamma: float = 0.99) -> FiniteMdp:
    """The finite MDP of a toy-text environment's model ``env.unwrapped.P``
    (``{s: {a: [(p, s', r, done)]}}``, as FrozenLake, Taxi and CliffWalking have it).

    A transition that ends the episode (``done``) goes to one added absorbing state of reward
    0, the last one (index ``S``; named ``"end"``), so the MDP's values are the episodic ones
    whatever the environment's states after the end; without such transitions the MDP has
    the environment's ``S`` states. Expected rewards are ``Σ p r`` per state and action.
    """
    model = getattr(env.unwrapped, "P", None)
    if not isinstance(model, dict) or not model:
        raise InvalidInputError("the environment has no toy-text model P ({s: {a: [(p, s', r, done)]}})")
    num_states = len(model)
    num_actions = len(model[0]) if 0 in model else 0
    if sorted(model) != list(range(num_states)) or num_actions == 0:
        raise InvalidInputError("P must map the states 0 … S-1 to their actions 0 … A-1")
    ends = any(done for s in model.values() for row in s.values() for (_, _, _, done) in row)
    size = num_states + 1 if ends else num_states
    P = np.zeros((num_actions, size, size), dtype=np.float64)
    R = np.zeros((size, num_actions), dtype=np.float64)
    for s, by_action in model.items():
        if sorted(by_action) != list(range(num_actions)):
            raise InvalidInputError(f"state {s} of P does not have the actions 0 … {num_actions - 1}")
        for a, row in by_action.items():
            for p, s_next, r, done in row:
                target = num_states if done else int(s_next)
                P[a, s, target] += float(p)
                R[s, a] += float(p) * float(r)
    if ends:
        P[:, num_states, num_states] = 1.0
    names = [str(s) for s in range(num_states)] + (["end"] if ends else [])
    return FiniteMdp.from_arrays(
        P, R, gamma, terminal=[num_states] if ends else None, state_names=names
    )
