"""Your own MDP from NumPy arrays, solved with rlcontrol's solvers.

A machine wears out: its condition is 0 (new) to 4 (broken). Each period you keep it running
or replace it. Running earns less as it wears (10, 9, 7, 4, and 0 when broken) and wears it
one step with probability 0.3; replacing costs 12 and gives a new machine for the next
period. Which conditions call for a replacement, with the discount factor 0.95?

Run: python examples/python/own_mdp.py
"""

import numpy as np

import rlcontrol

S, A = 5, 2  # conditions 0..4; actions: 0 keep, 1 replace
KEEP, REPLACE = 0, 1

# P[a, s, s']: MDPToolbox's layout (A, S, S); every row sums to 1.
P = np.zeros((A, S, S))
for s in range(S - 1):
    P[KEEP, s, s] = 0.7
    P[KEEP, s, s + 1] = 0.3
P[KEEP, S - 1, S - 1] = 1.0  # a broken machine stays broken
P[REPLACE, :, 0] = 1.0  # a new machine next period

# R[s, a]: the expected reward of each state-action pair, (S, A).
R = np.zeros((S, A))
R[:, KEEP] = [10, 9, 7, 4, 0]
R[:, REPLACE] = -12

mdp = rlcontrol.FiniteMdp.from_arrays(P, R, gamma=0.95)

# Policy iteration with exact evaluation (a sparse LU solve per policy) ...
exact = rlcontrol.PolicyIteration(evaluation="exact").solve(mdp)
# ... and value iteration to a tight tolerance agree on the policy and the values.
iterated = rlcontrol.ValueIteration(tolerance=1e-10).solve(mdp)
assert exact.policy.tolist() == iterated.policy.tolist()
assert np.allclose(exact.v, iterated.v, rtol=0, atol=1e-8)

names = ["keep", "replace"]
print(f"policy iteration: {exact.iterations} policies, value iteration: {iterated.iterations}")
for s in range(S):
    print(f"condition {s}: {names[exact.policy[s]]:8s} V = {exact.v[s]:8.3f}")
