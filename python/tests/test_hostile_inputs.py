"""Inputs that used to give silently wrong results, crashes or messages that name nothing:
one test per root cause, each asserting the correct result or a typed error naming the
argument."""

import os
import subprocess
import sys

import numpy as np
import pytest

import rlcontrol


def test_modified_policy_iteration_says_how_far_its_values_are():
    """The span rule stops with V off V* by a constant (pymdptoolbox's V too); the result's
    estimate between Puterman's bounds is within its error bound of the exact values."""
    forest = rlcontrol.systems.build("forest:states=3")
    r = rlcontrol.ModifiedPolicyIteration(tolerance=1e-12).solve(forest)
    exact = rlcontrol.PolicyIteration(evaluation="exact").solve(forest)
    assert r.termination == "converged"
    assert np.max(np.abs(r.v_estimate - exact.v)) <= r.error_bound + 1e-9
    assert np.max(np.abs(r.v_estimate - exact.v)) < 1e-6
    assert np.max(np.abs(r.v - exact.v)) > 1e-3  # what the span rule alone gives


def test_policy_search_needs_a_horizon_of_at_least_one():
    with pytest.raises(rlcontrol.InvalidInputError, match="horizon"):
        rlcontrol.PolicySearch(horizon=0).solve(rlcontrol.systems.build("cleaning-robot"))


def test_recorded_iterates_stop_at_the_memory_limit_with_an_error_naming_the_setting():
    code = (
        "import rlcontrol\n"
        "model = rlcontrol.systems.build('random:states=200')\n"
        "try:\n"
        "    rlcontrol.QIteration(record_iterates=True, tolerance=0, max_iterations=10**9).solve(model)\n"
        "except rlcontrol.Error as e:\n"
        "    print(type(e).__name__, e)\n"
    )
    env = dict(os.environ, RLCONTROL_MEMORY_LIMIT="2M")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "record_iterates" in out.stdout and "too large" in out.stdout, out.stdout
