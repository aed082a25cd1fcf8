"""Value iteration (Jacobi and Gauss-Seidel), relative value iteration, modified policy
iteration and finite-horizon backward induction from Python."""

import pickle

import numpy as np
import pytest

import rlcontrol


def test_value_iteration_on_the_robot(robot):
    result = rlcontrol.ValueIteration(tolerance=0.0).solve(robot)
    np.testing.assert_array_equal(result.v, [0.0, 1.0, 1.25, 2.5, 5.0, 0.0])
    assert result.policy[1:5].tolist() == [0, 1, 1, 1]
    np.testing.assert_array_equal(result.residuals, [5.0, 2.5, 0.75, 0.0])
    assert result.termination == "converged"


def test_jacobi_value_iteration_is_q_iteration_bit_for_bit():
    mdp = rlcontrol.systems.build("random:states=500,successors=4,seed=2")
    v = rlcontrol.ValueIteration(tolerance=1e-10).solve(mdp).v
    q = rlcontrol.QIteration(tolerance=1e-10).solve(mdp)
    assert v.tobytes() == q.v.tobytes()


def test_gauss_seidel_needs_fewer_sweeps():
    mdp = rlcontrol.systems.build("forest:states=50")
    jacobi = rlcontrol.ValueIteration(tolerance=1e-8).solve(mdp)
    gauss_seidel = rlcontrol.ValueIteration(tolerance=1e-8, sweep="gauss-seidel").solve(mdp)
    assert gauss_seidel.iterations < jacobi.iterations
    np.testing.assert_allclose(gauss_seidel.v, jacobi.v, rtol=0, atol=1e-6)
    assert gauss_seidel.policy.tolist() == jacobi.policy.tolist()


def test_initial_and_terminal_values(robot):
    start = np.arange(6, dtype=float)
    start[[0, 5]] = 0
    result = rlcontrol.ValueIteration(tolerance=0.0, initial_value=start).solve(robot)
    np.testing.assert_array_equal(result.v, [0.0, 1.0, 1.25, 2.5, 5.0, 0.0])
    with pytest.raises(rlcontrol.InvalidInputError, match="initial_value = 3 values"):
        rlcontrol.ValueIteration(initial_value=[0, 0, 0]).solve(robot)
    with pytest.raises(rlcontrol.InvalidInputError, match="invalid setting initial_value"):
        rlcontrol.ValueIteration(initial_value=[0, float("inf")])


def test_finite_horizon_on_the_robot(robot):
    result = rlcontrol.FiniteHorizon(horizon=2).solve(robot)
    np.testing.assert_array_equal(
        result.v, [[0, 1, 0.5, 2.5, 5, 0], [0, 1, 0, 0, 5, 0], [0, 0, 0, 0, 0, 0]]
    )
    assert result.policy.shape == (2, 6) and result.policy[0, 3] == 1
    assert (result.stages, result.iterations, result.termination) == (2, 2, "converged")


def test_finite_horizon_stopped_early_marks_the_missing_stages(robot):
    result = rlcontrol.FiniteHorizon(horizon=5).solve(robot, observer=lambda k, r: k < 2)
    assert (result.stages, result.termination) == (2, "stopped")
    assert np.isnan(result.v[:3]).all() and not np.isnan(result.v[3:]).any()
    assert (result.policy[:3] == -1).all() and (result.policy[3:] >= 0).all()


def test_relative_value_iteration_finds_the_average_reward():
    # State 0 earns 1 and stays or moves to 1 with probability 1/2; state 1 earns 3 and
    # returns: 2/3 of the time in 0, average reward 2/3 + 3/3 = 5/3, whatever γ.
    P = np.array([[[0.5, 0.5], [1.0, 0.0]]])
    R = np.array([[1.0], [3.0]])
    for gamma in (0.5, 1.0):
        mdp = rlcontrol.FiniteMdp.from_arrays(P, R, gamma)
        result = rlcontrol.RelativeValueIteration().solve(mdp)
        assert abs(result.average_reward - 5 / 3) < 1e-9
        assert result.termination == "converged"


def test_modified_policy_iteration_on_the_robot(robot):
    result = rlcontrol.ModifiedPolicyIteration().solve(robot)
    assert result.policy[1:5].tolist() == [0, 1, 1, 1]
    assert abs(result.v[2] - 1.25) < 1e-9
    assert result.evaluation_sweeps.dtype == np.int64
    assert len(result.evaluation_sweeps) == result.iterations


def test_undiscounted_models():
    robot = rlcontrol.systems.build("cleaning-robot:gamma=1")
    assert robot.gamma == 1.0
    result = rlcontrol.ValueIteration(tolerance=0.0).solve(robot)
    np.testing.assert_array_equal(result.v, [0, 5, 5, 5, 5, 0])
    with pytest.raises(rlcontrol.InvalidInputError, match="horizon"):
        rlcontrol.PolicySearch().solve(robot)
    assert rlcontrol.PolicySearch(horizon=5).solve(robot).horizon == 5


@pytest.mark.parametrize(
    "settings",
    [
        rlcontrol.ValueIteration(stopping="span", sweep="gauss-seidel", initial_value=[1.0, 2.0]),
        rlcontrol.RelativeValueIteration(reference_state=0, tolerance=1e-6),
        rlcontrol.ModifiedPolicyIteration(evaluation_sweeps=3),
        rlcontrol.FiniteHorizon(horizon=4, terminal_values=[0.5, 0.25]),
    ],
    ids=lambda s: type(s).__name__,
)
def test_settings_pickle(settings):
    again = pickle.loads(pickle.dumps(settings))
    assert again == settings and repr(again) == repr(settings)
    assert type(settings)(**settings.to_dict()) == settings


def test_results_pickle(robot):
    for result in [
        rlcontrol.ValueIteration().solve(robot),
        rlcontrol.RelativeValueIteration().solve(robot),
        rlcontrol.ModifiedPolicyIteration().solve(robot),
        rlcontrol.FiniteHorizon().solve(robot),
    ]:
        assert pickle.loads(pickle.dumps(result)) == result


def test_the_cli_gives_the_same_numbers(cli):
    spec = "forest:states=20"
    mdp = rlcontrol.systems.build(spec)
    cases = [
        ("value-iteration", rlcontrol.ValueIteration()),
        ("gauss-seidel", rlcontrol.ValueIteration(sweep="gauss-seidel")),
        ("modified-policy-iteration", rlcontrol.ModifiedPolicyIteration()),
        ("relative-value-iteration", rlcontrol.RelativeValueIteration()),
    ]
    for algorithm, solver in cases:
        report = cli("solve", spec, "--algorithm", algorithm)
        result = solver.solve(mdp)
        assert result.v.tobytes() == np.array(report["v"]).tobytes(), algorithm
        assert result.policy.tolist() == report["policy_indices"], algorithm
        assert result.residuals.tobytes() == np.array(report["residuals"]).tobytes(), algorithm
        assert result.iterations == report["iterations"], algorithm
    report = cli("solve", spec, "--algorithm", "finite-horizon", "--horizon", "6")
    result = rlcontrol.FiniteHorizon(horizon=6).solve(mdp)
    assert result.v.tobytes() == np.array(report["stage_values"]).tobytes()
    assert result.policy.tolist() == report["stage_policy_indices"]
    assert result.evaluations == report["evaluations"]
