"""The solvers against MDPToolbox itself, on its own example models and layouts."""

import warnings

import mdptoolbox.example
import mdptoolbox.mdp
import numpy as np
import pytest
import scipy.sparse

import rlcontrol

# MDPToolbox's checks compare sparse matrices with 0, which SciPy warns about.
pytestmark = pytest.mark.filterwarnings("ignore::scipy.sparse.SparseEfficiencyWarning")

GAMMA = 0.9
EPSILON = 0.001
# MDPToolbox stops value iteration when the span of the change is below ε(1−γ)/γ.
THRESHOLD = EPSILON * (1 - GAMMA) / GAMMA


def models():
    np.random.seed(3)
    dense = mdptoolbox.example.rand(30, 3)
    np.random.seed(5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", scipy.sparse.SparseEfficiencyWarning)
        sparse = mdptoolbox.example.rand(40, 2, is_sparse=True)
    return {
        "forest": mdptoolbox.example.forest(S=10),
        "forest-sparse": mdptoolbox.example.forest(S=10, is_sparse=True),
        "rand": dense,
        "rand-sparse": sparse,
    }


MODELS = models()


def run(model):
    model.run()
    return model


@pytest.fixture(params=sorted(MODELS), ids=str)
def pair(request):
    P, R = MODELS[request.param]
    return P, R, rlcontrol.FiniteMdp.from_arrays(P, R, GAMMA)


def test_policy_iteration(pair):
    P, R, mdp = pair
    theirs = run(mdptoolbox.mdp.PolicyIteration(P, R, GAMMA, eval_type=0))
    # MDPToolbox starts from the policy greedy on the expected rewards.
    ours = rlcontrol.PolicyIteration(evaluation="exact", initial_policy=mdp.R.argmax(axis=1)).solve(mdp)
    assert ours.policy.tolist() == list(theirs.policy)
    np.testing.assert_allclose(ours.v, theirs.V, rtol=0, atol=1e-10)
    assert ours.iterations == theirs.iter


def test_value_iteration(pair):
    P, R, mdp = pair
    theirs = run(mdptoolbox.mdp.ValueIteration(P, R, GAMMA, epsilon=EPSILON))
    ours = rlcontrol.ValueIteration(stopping="span", tolerance=THRESHOLD).solve(mdp)
    assert ours.iterations == theirs.iter
    assert ours.policy.tolist() == list(theirs.policy)
    np.testing.assert_allclose(ours.v, theirs.V, rtol=0, atol=1e-12)


def dense(matrices):
    """A list of sparse matrices as one dense array (or the array as it is)."""
    if isinstance(matrices, (list, tuple)):
        return np.array([m.toarray() for m in matrices])
    return matrices


def test_gauss_seidel_value_iteration(pair):
    P, R, mdp = pair
    # MDPToolbox's Gauss-Seidel sweep reads dense arrays only.
    theirs = run(mdptoolbox.mdp.ValueIterationGS(dense(P), dense(R), GAMMA, epsilon=EPSILON))
    ours = rlcontrol.ValueIteration(stopping="span", sweep="gauss-seidel", tolerance=THRESHOLD).solve(mdp)
    assert ours.iterations == theirs.iter
    assert ours.policy.tolist() == list(theirs.policy)
    np.testing.assert_allclose(ours.v, theirs.V, rtol=0, atol=1e-12)


def test_modified_policy_iteration(pair):
    P, R, mdp = pair
    theirs = run(mdptoolbox.mdp.PolicyIterationModified(P, R, GAMMA, epsilon=EPSILON))
    ours = rlcontrol.ModifiedPolicyIteration(tolerance=THRESHOLD, evaluation_tolerance=THRESHOLD).solve(mdp)
    assert ours.iterations == theirs.iter
    assert ours.policy.tolist() == list(theirs.policy)
    np.testing.assert_allclose(ours.v, theirs.V, rtol=0, atol=1e-12)


def test_relative_value_iteration(pair):
    P, R, mdp = pair
    theirs = run(mdptoolbox.mdp.RelativeValueIteration(P, R, epsilon=EPSILON))
    ours = rlcontrol.RelativeValueIteration(tolerance=EPSILON).solve(mdp)
    assert ours.iterations == theirs.iter
    assert ours.policy.tolist() == list(theirs.policy)
    np.testing.assert_allclose(ours.v, theirs.V, rtol=0, atol=1e-12)
    assert abs(ours.average_reward - theirs.average_reward) < 1e-12


def test_finite_horizon(pair):
    P, R, mdp = pair
    theirs = run(mdptoolbox.mdp.FiniteHorizon(P, R, GAMMA, N=4))
    ours = rlcontrol.FiniteHorizon(horizon=4).solve(mdp)
    # MDPToolbox stores stages as columns.
    np.testing.assert_allclose(ours.v, theirs.V.T, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(ours.policy, theirs.policy.T)
    assert (ours.stages, ours.termination) == (4, "converged")
