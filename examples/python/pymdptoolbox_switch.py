"""From pymdptoolbox to rlcontrol.mdptoolbox: change one import, get the same answers, faster.

    import mdptoolbox                          # before
    import rlcontrol.mdptoolbox as mdptoolbox  # after

This script runs the same code with both (pymdptoolbox only if it is installed) and compares
value iteration on a sparse forest problem and policy iteration on a dense one.

Run: python examples/python/pymdptoolbox_switch.py
"""

import time
import warnings
from typing import Any, Dict, Tuple

import numpy as np

import rlcontrol.mdptoolbox

toolboxes: Dict[str, Any] = {"rlcontrol.mdptoolbox": rlcontrol.mdptoolbox}
try:
    import mdptoolbox.example
    import mdptoolbox.mdp

    toolboxes["pymdptoolbox"] = mdptoolbox
except ImportError:
    print("pymdptoolbox is not installed: only rlcontrol.mdptoolbox runs")


def solve(toolbox: Any) -> Tuple[Any, Any]:
    """The code a pymdptoolbox user already has, run with `toolbox` as `mdptoolbox`."""
    P, R = toolbox.example.forest(S=2000, is_sparse=True)
    vi = toolbox.mdp.ValueIteration(P, R, 0.96)
    vi.run()
    P, R = toolbox.example.forest(S=500)
    pi = toolbox.mdp.PolicyIteration(P, R, 0.96)
    pi.run()
    return vi, pi


results: Dict[str, Tuple[Any, Any]] = {}
for name, toolbox in toolboxes.items():
    start = time.perf_counter()
    with warnings.catch_warnings():
        # pymdptoolbox's checks compare sparse matrices with 0, which SciPy warns about.
        warnings.simplefilter("ignore")
        results[name] = solve(toolbox)
    elapsed = time.perf_counter() - start
    vi, pi = results[name]
    print(f"{name:21s} {elapsed:6.2f} s   value iteration: {vi.iter} iterations, "
          f"policy iteration: {pi.iter} policies")

if len(results) == 2:
    (vi, pi), (vi_0, pi_0) = results["rlcontrol.mdptoolbox"], results["pymdptoolbox"]
    assert vi.policy == vi_0.policy and vi.iter == vi_0.iter
    assert pi.policy == pi_0.policy and pi.iter == pi_0.iter
    gap = max(np.max(np.abs(np.subtract(vi.V, vi_0.V))), np.max(np.abs(np.subtract(pi.V, pi_0.V))))
    print(f"same policies and iteration counts; values agree within {gap:.1e}")
