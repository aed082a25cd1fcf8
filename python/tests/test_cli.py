"""Python gives the CLI's numbers bit for bit on the same model."""

import numpy as np
import pytest

import rlcontrol


def bits(values):
    return np.asarray(values, dtype=np.float64).tobytes()


def same_solution(result, report):
    assert bits(result.q) == bits(report["q"])
    assert bits(result.v) == bits(report["v"])
    assert result.policy.tolist() == report["policy_indices"]
    assert bits(result.residuals) == bits(report["residuals"])
    assert result.iterations == report["iterations"]
    assert result.evaluations == report["evaluations"]
    assert result.termination == report["termination"]


@pytest.mark.parametrize("spec", ["forest:states=30", "random:states=300,successors=3", "gridworld"])
def test_q_iteration(cli, spec):
    report = cli("solve", spec)
    result = rlcontrol.QIteration().solve(rlcontrol.systems.build(spec))
    same_solution(result, report)
    assert result.error_bound == report["error_bound"]


def test_policy_iteration(cli):
    spec = "stochastic-cleaning-robot"
    report = cli("solve", spec, "--algorithm", "policy-iteration")
    result = rlcontrol.PolicyIteration().solve(rlcontrol.systems.build(spec))
    same_solution(result, report)
    assert result.evaluation_sweeps.tolist() == report["evaluation_sweeps"]
    assert result.policy_changes.tolist() == report["policy_changes"]


def test_policy_search(cli):
    report = cli("solve", "cleaning-robot", "--algorithm", "policy-search")
    result = rlcontrol.PolicySearch().solve(rlcontrol.systems.build("cleaning-robot"))
    same_solution(result, report)
    assert bits(result.returns) == bits(report["returns"])
    assert result.horizon == report["horizon"] == 10


def test_a_model_written_from_numpy_arrays(cli, tmp_path):
    rng = np.random.default_rng(7)
    P = rng.random((3, 40, 40)) * (rng.random((3, 40, 40)) < 0.2)
    P[:, np.arange(40), np.arange(40)] += 0.1
    P /= P.sum(axis=2, keepdims=True)
    R = rng.standard_normal((40, 3))
    mdp = rlcontrol.FiniteMdp.from_arrays(P, R, 0.95)
    path = tmp_path / "model.json"
    mdp.write(path)
    report = cli("solve", str(path), "--tolerance", "1e-11")
    same_solution(rlcontrol.QIteration(tolerance=1e-11).solve(mdp), report)
