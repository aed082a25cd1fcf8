"""rlcontrol.mdptoolbox, the drop-in for pymdptoolbox, against pymdptoolbox: the values its
documentation states, its own results on random MDPs (dense and sparse, several discounts),
its errors, its verbose output, and the Python examples."""

import contextlib
import io
import pathlib
import subprocess
import sys
import warnings

import mdptoolbox.example
import mdptoolbox.mdp
import numpy as np
import pytest
import scipy.sparse

import rlcontrol
import rlcontrol.mdptoolbox as ours
import rlcontrol.mdptoolbox.error
import rlcontrol.mdptoolbox.example
import rlcontrol.mdptoolbox.mdp
import rlcontrol.mdptoolbox.util

theirs = mdptoolbox

# pymdptoolbox's checks compare sparse matrices with 0, which SciPy warns about; γ = 1 warns.
pytestmark = [
    pytest.mark.filterwarnings("ignore::scipy.sparse.SparseEfficiencyWarning"),
    pytest.mark.filterwarnings("ignore:check conditions of convergence:RuntimeWarning"),
]

ROOT = pathlib.Path(__file__).resolve().parents[2]


def ran(model):
    model.run()
    return model


def assert_close(values, expected, atol):
    np.testing.assert_allclose(np.asarray(values, dtype=float), expected, rtol=0, atol=atol)


# --- the values of pymdptoolbox's documentation -------------------------------------------


def test_the_documented_examples():
    P, R = ours.example.forest()
    np.testing.assert_array_equal(
        P,
        [[[0.1, 0.9, 0], [0.1, 0, 0.9], [0.1, 0, 0.9]], [[1, 0, 0], [1, 0, 0], [1, 0, 0]]],
    )
    np.testing.assert_array_equal(R, [[0, 0], [0, 1], [4, 2]])
    Psp, Rsp = ours.example.forest(is_sparse=True)
    assert len(Psp) == 2 and [m.nnz for m in Psp] == [6, 3]
    assert [m.dtype for m in Psp] == [np.float64, np.int64] and Psp[0].format == "csr"
    assert (Psp[0].todense() == P[0]).all() and (Rsp == R).all()
    P, R = ours.example.small()
    np.testing.assert_array_equal(P, [[[0.5, 0.5], [0.8, 0.2]], [[0, 1], [0.1, 0.9]]])
    assert R.tolist() == [[5, 10], [-1, 2]]
    np.random.seed(0)
    P, R = ours.example.rand(4, 3)
    assert_close(P[0, 0], [0.21977283, 0.14889403, 0.30343592, 0.32789723], 5e-9)
    assert_close(P[2, 3], [0, 0, 1, 0], 0)
    assert_close(R[1, 1], [0.47852716, -0.92162442, -0.43438607, -0.75960688], 5e-9)
    np.random.seed(0)
    Psp, Rsp = ours.example.rand(100, 5, is_sparse=True)
    assert (len(Psp), len(Rsp)) == (5, 5)
    assert Psp[0].nnz == Rsp[0].nnz == 3296 and Psp[1].nnz == Rsp[1].nnz


@pytest.mark.parametrize("sparse", [False, True])
def test_value_iteration_documented(sparse):
    P, R = ours.example.forest()
    vi = ours.mdp.ValueIteration(P, R, 0.96)
    assert vi.verbose is False
    ran(vi)
    assert_close(vi.V, [5.93215488, 9.38815488, 13.38815488], 5e-9)
    assert (vi.policy, vi.iter) == ((0, 0, 0), 4)
    P, R = ours.example.small()
    if sparse:
        P = [scipy.sparse.csr_matrix(p) for p in P]
    vi = ran(ours.mdp.ValueIteration(P, R, 0.9))
    assert_close(vi.V, [40.048625392716815, 33.65371175967546], 1e-12)
    assert (vi.policy, vi.iter) == ((1, 0), 26)


def test_the_other_solvers_documented():
    P, R = ours.example.forest()
    vigs = ran(ours.mdp.ValueIterationGS(P, R, 0.9))
    assert_close(vigs.V, [25.5833879767579, 28.830654635546928, 32.83065463554693], 1e-12)
    assert vigs.policy == (0, 0, 0)
    pi = ran(ours.mdp.PolicyIteration(P, R, 0.9))
    assert_close(pi.V, [26.244000000000014, 29.484000000000016, 33.484000000000016], 1e-12)
    assert pi.policy == (0, 0, 0)
    pim = ran(ours.mdp.PolicyIterationModified(P, R, 0.9))
    assert_close(pim.V, [21.81408652334702, 25.054086523347017, 29.054086523347017], 1e-12)
    assert pim.policy == (0, 0, 0)
    rvi = ran(ours.mdp.RelativeValueIteration(P, R))
    assert abs(rvi.average_reward - 3.2399999999999993) < 1e-12
    assert (rvi.policy, rvi.iter) == ((0, 0, 0), 4)
    fh = ran(ours.mdp.FiniteHorizon(P, R, 0.9, 3))
    expected = [[2.6973, 0.81, 0, 0], [5.9373, 3.24, 1, 0], [9.9373, 7.24, 4, 0]]
    assert_close(fh.V, expected, 5e-5)
    np.testing.assert_array_equal(fh.policy, [[0, 0, 0], [0, 0, 1], [0, 0, 0]])
    P, R = ours.example.small()
    rvi = ran(ours.mdp.RelativeValueIteration(P, R))
    assert_close(rvi.V, [10.0, 3.885235246411831], 1e-12)
    assert abs(rvi.average_reward - 3.8852352464118312) < 1e-12
    assert (rvi.policy, rvi.iter) == ((1, 0), 29)
    np.random.seed(0)
    P, R = ours.example.rand(10, 3)
    assert len(ran(ours.mdp.PolicyIteration(P, R, 0.9)).policy) == 10


def test_q_learning_documented():
    np.random.seed(0)
    P, R = ours.example.forest()
    ql = ran(ours.mdp.QLearning(P, R, 0.96))
    expected = [[11.198909, 10.34652034], [10.74229967, 11.74105792], [2.86980001, 12.25973286]]
    assert_close(ql.Q, expected, 5e-9)
    assert_close(ql.V, [11.198908998901134, 11.741057920409865, 12.259732864170232], 1e-12)
    assert ql.policy == (0, 1, 1) and len(ql.mean_discrepancy) == 100
    P, R = ours.example.small()
    np.random.seed(0)
    ql = ran(ours.mdp.QLearning(P, R, 0.9))
    assert_close(ql.Q, [[33.33010866, 40.82109565], [34.37431041, 29.67236845]], 5e-9)
    assert_close(ql.V, [40.82109564847122, 34.37431040682546], 1e-12)
    assert ql.policy == (1, 0)


def test_linear_programming_against_exact_policy_iteration():
    # pymdptoolbox documents no LP values (and needs cvxopt); the reference is the exact
    # values of the optimal policy.
    np.random.seed(7)
    for P, R in [ours.example.forest(), ours.example.small(), ours.example.rand(40, 3)]:
        lp = ran(ours.mdp.LP(P, R, 0.9))
        pi = ran(ours.mdp.PolicyIteration(P, R, 0.9))
        assert lp.policy == pi.policy
        assert_close(lp.V, pi.V, 1e-9)
    assert ours.mdp._LP is ours.mdp.LP


def test_check_documented():
    P, R = ours.example.rand(100, 5)
    assert ours.util.check(P, R) is None
    with pytest.raises(ours.error.StochasticError):
        ours.util.check(np.random.rand(5, 100, 100), R)
    assert ours.util.getSpan(np.array([1.0, 4.0, -2.0])) == 6.0


def test_attributes_after_construction():
    P, R = ours.example.forest(S=10, is_sparse=True)
    vi = ours.mdp.ValueIteration(P, R, 0.9)
    reference = theirs.mdp.ValueIteration(P, R, 0.9)
    assert (vi.S, vi.A, vi.discount, vi.epsilon, vi.iter, vi.time) == (10, 2, 0.9, 0.01, 0, None)
    assert vi.max_iter == reference.max_iter and vi.thresh == reference.thresh
    assert vi.P[0] is P[0] and len(vi.R) == 2
    np.testing.assert_array_equal(vi.R[1], reference.R[1])
    ran(vi)
    assert isinstance(vi.V, tuple) and isinstance(vi.policy, tuple) and vi.time >= 0
    pi = ours.mdp.PolicyIteration(P, R, 0.9, eval_type="iterative")
    assert pi.eval_type == "iterative" and pi.policy.tolist() == [0] + [1] * 8 + [0]
    assert "P: " in repr(pi)
    fh = ours.mdp.FiniteHorizon(P, R, 0.9, 4, h=1.0)
    assert not hasattr(fh, "iter") and fh.V.shape == (10, 5) and (fh.V[:, 4] == 1).all()


# --- agreement with pymdptoolbox itself ---------------------------------------------------


def random_models():
    """Dense random MDPs of pymdptoolbox's generator, as drawn and (up to 200 states, where
    pymdptoolbox's checks of sparse matrices become slow) as lists of CSR matrices, and its
    sparse generator's models (slow to draw, so smaller)."""
    models = {}
    for states, seed in [(10, 1), (10, 2), (60, 3), (200, 4), (500, 5)]:
        np.random.seed(seed)
        P, R = theirs.example.rand(states, 3)
        models[f"dense-{states}-{seed}"] = (P, R)
        if states > 200:
            continue
        models[f"csr-{states}-{seed}"] = (
            [scipy.sparse.csr_matrix(p) for p in P],
            [scipy.sparse.csr_matrix(r) for r in R],
        )
    for states, seed in [(20, 6), (80, 7)]:
        np.random.seed(seed)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", scipy.sparse.SparseEfficiencyWarning)
            models[f"sparse-{states}-{seed}"] = theirs.example.rand(states, 4, is_sparse=True)
    models["forest-100"] = theirs.example.forest(S=100)
    models["forest-100-sparse"] = theirs.example.forest(S=100, is_sparse=True)
    models["small"] = theirs.example.small()
    return models


MODELS = random_models()

def states_of(P):
    return P.shape[1] if isinstance(P, np.ndarray) else P[0].shape[0]


SOLVERS = {
    "ValueIteration": lambda mdp, P, R, gamma: mdp.ValueIteration(P, R, gamma),
    "ValueIteration-epsilon": lambda mdp, P, R, gamma: mdp.ValueIteration(P, R, gamma, 1e-6),
    "PolicyIteration-matrix": lambda mdp, P, R, gamma: mdp.PolicyIteration(P, R, gamma),
    "PolicyIteration-iterative": lambda mdp, P, R, gamma: mdp.PolicyIteration(
        P, R, gamma, eval_type=1
    ),
    # Stopped by the iteration limit: the last evaluated policy and its values are kept.
    "PolicyIteration-limit": lambda mdp, P, R, gamma: mdp.PolicyIteration(
        P, R, gamma, policy0=[0] * states_of(P), max_iter=2
    ),
    "PolicyIterationModified": lambda mdp, P, R, gamma: mdp.PolicyIterationModified(
        P, R, gamma
    ),
    "FiniteHorizon": lambda mdp, P, R, gamma: mdp.FiniteHorizon(P, R, gamma, 6),
}


def assert_same_solution(ours_model, their_model, atol=1e-10):
    if isinstance(their_model.policy, tuple):
        assert isinstance(ours_model.policy, tuple) and ours_model.policy == their_model.policy
    else:  # FiniteHorizon's arrays
        np.testing.assert_array_equal(ours_model.policy, their_model.policy)
    assert_close(ours_model.V, np.asarray(their_model.V, dtype=float), atol)
    assert getattr(ours_model, "iter", None) == getattr(their_model, "iter", None)


# Every solver at three discounts; the variants of a setting (a smaller epsilon, the iteration
# limit) and the largest model (where pymdptoolbox takes seconds) at one.
VARIANTS = ("ValueIteration-epsilon", "PolicyIteration-limit")
CASES = [
    (model, solver, gamma)
    for model in sorted(MODELS)
    for solver in sorted(SOLVERS)
    for gamma in ([0.9] if solver in VARIANTS or model == "dense-500-5" else [0.5, 0.9, 0.99])
]


@pytest.mark.parametrize("model, solver, gamma", CASES)
def test_discounted_solvers_agree_with_pymdptoolbox(model, solver, gamma):
    P, R = MODELS[model]
    make = SOLVERS[solver]
    assert_same_solution(ran(make(ours.mdp, P, R, gamma)), ran(make(theirs.mdp, P, R, gamma)))


@pytest.mark.parametrize("model", ["dense-60-3", "csr-60-3", "sparse-20-6", "forest-100-sparse"])
def test_iteration_bound_is_pymdptoolbox(model):
    P, R = MODELS[model]
    states = states_of(P)
    start = np.linspace(-1.0, 2.0, states)
    for gamma, epsilon, initial in [(0.5, 0.01, 0), (0.9, 1e-4, 0), (0.99, 0.01, list(start))]:
        mine = ours.mdp.ValueIteration(P, R, gamma, epsilon, initial_value=initial)
        reference = theirs.mdp.ValueIteration(P, R, gamma, epsilon, initial_value=initial)
        assert mine.max_iter == reference.max_iter > 1
        assert mine.thresh == reference.thresh
    mdp = rlcontrol.FiniteMdp.from_arrays(P, R, 1.0)
    with pytest.raises(rlcontrol.InvalidInputError, match="gamma"):
        rlcontrol._rlcontrol.value_iteration_bound(mdp, 0.01)
    with pytest.raises(rlcontrol.InvalidInputError, match="epsilon"):
        rlcontrol._rlcontrol.value_iteration_bound(mdp.with_gamma(0.9), 0.0)


@pytest.mark.parametrize("model", sorted(MODELS))
def test_relative_value_iteration_agrees_with_pymdptoolbox(model):
    P, R = MODELS[model]
    mine = ran(ours.mdp.RelativeValueIteration(P, R))
    reference = ran(theirs.mdp.RelativeValueIteration(P, R))
    assert_same_solution(mine, reference)
    assert abs(mine.average_reward - reference.average_reward) < 1e-10


@pytest.mark.parametrize("gamma", [0.5, 0.9, 0.99])
@pytest.mark.parametrize("model", ["dense-10-1", "dense-60-3", "small", "forest-100"])
def test_gauss_seidel_agrees_with_pymdptoolbox(model, gamma):
    # pymdptoolbox's Gauss-Seidel loop is Python over every state: small models only.
    P, R = MODELS[model]
    reference = ran(theirs.mdp.ValueIterationGS(P, R, gamma))
    assert_same_solution(ran(ours.mdp.ValueIterationGS(P, R, gamma)), reference)
    # pymdptoolbox's sweep fails on sparse rows; this one gives the dense model's answer.
    sparse = [scipy.sparse.csr_matrix(p) for p in P]
    assert_same_solution(ran(ours.mdp.ValueIterationGS(sparse, R, gamma)), reference)


UNDISCOUNTED = {
    "forest": theirs.example.forest(),
    "forest-10-sparse": theirs.example.forest(S=10, is_sparse=True),
    "small": theirs.example.small(),
    "dense-10-1": MODELS["dense-10-1"],
}


@pytest.mark.parametrize("model", sorted(UNDISCOUNTED))
def test_undiscounted_models_agree_with_pymdptoolbox(model):
    P, R = UNDISCOUNTED[model]
    for make in [
        lambda mdp: mdp.ValueIteration(P, R, 1),
        lambda mdp: mdp.PolicyIterationModified(P, R, 1),
        lambda mdp: mdp.FiniteHorizon(P, R, 1, 5),
    ]:
        assert_same_solution(ran(make(ours.mdp)), ran(make(theirs.mdp)))
    if model != "forest-10-sparse":  # pymdptoolbox's Gauss-Seidel fails on sparse rows
        assert_same_solution(
            ran(ours.mdp.ValueIterationGS(P, R, 1)), ran(theirs.mdp.ValueIterationGS(P, R, 1))
        )
    # Iterative evaluation never meets its threshold (1−γ)/γ·ε = 0: 10000 sweeps per policy,
    # values of order 10⁴, agreeing to rounding relative to their size.
    mine = ran(ours.mdp.PolicyIteration(P, R, 1, eval_type=1))
    reference = ran(theirs.mdp.PolicyIteration(P, R, 1, eval_type=1))
    assert (mine.policy, mine.iter) == (reference.policy, reference.iter)
    np.testing.assert_allclose(mine.V, reference.V, rtol=1e-12, atol=0)
    # Exact evaluation of a policy that never terminates: I − P_h is singular.
    with pytest.raises(np.linalg.LinAlgError):
        ran(theirs.mdp.PolicyIteration(P, R, 1))
    with pytest.raises(ours.error.SingularError) as raised:
        ran(ours.mdp.PolicyIteration(P, R, 1))
    assert isinstance(raised.value, (np.linalg.LinAlgError, rlcontrol.SingularError))


def test_undiscounted_construction_warns():
    P, R = ours.example.forest()
    with pytest.warns(RuntimeWarning, match="convergence can not be assumed"):
        ours.mdp.ValueIteration(P, R, 1)


# pymdptoolbox reads sparse rows entry by entry in Python: small sparse models only.
QLEARNING_MODELS = {
    "small": MODELS["small"],
    "forest-10-sparse": UNDISCOUNTED["forest-10-sparse"],
    "dense-10-1": MODELS["dense-10-1"],
    "dense-60-3": MODELS["dense-60-3"],
    "csr-10-2": MODELS["csr-10-2"],
}


@pytest.mark.parametrize(
    "model, seed",
    [
        ("small", 0),
        ("small", 3),
        ("forest-10-sparse", 1),
        ("dense-10-1", 2),
        ("dense-60-3", 4),
        ("csr-10-2", 5),
    ],
)
def test_q_learning_is_pymdptoolbox_bit_for_bit(model, seed):
    P, R = QLEARNING_MODELS[model]
    np.random.seed(seed)
    mine = ran(ours.mdp.QLearning(P, R, 0.9))
    after_mine = np.random.random()
    np.random.seed(seed)
    reference = ran(theirs.mdp.QLearning(P, R, 0.9))
    after_reference = np.random.random()
    np.testing.assert_array_equal(mine.Q, reference.Q)
    assert (mine.V, mine.policy) == (reference.V, reference.policy)
    np.testing.assert_array_equal(mine.mean_discrepancy, reference.mean_discrepancy)
    # The same draws were taken from the global generator.
    assert after_mine == after_reference


@pytest.mark.parametrize("sparse", [False, True])
def test_random_examples_are_pymdptoolbox_draw_for_draw(sparse):
    mask = np.ones((30, 30))
    mask[4] = 0  # an empty row: one random successor is added
    for kwargs in [{}, {"mask": mask}]:
        np.random.seed(11)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", scipy.sparse.SparseEfficiencyWarning)
            copies = {key: value.copy() for key, value in kwargs.items()}
            P0, R0 = theirs.example.rand(30, 3, is_sparse=sparse, **copies)
        np.random.seed(11)
        P1, R1 = ours.example.rand(30, 3, is_sparse=sparse, **kwargs)
        for a in range(3):
            for x, y in [(P0[a], P1[a]), (R0[a], R1[a])]:
                if sparse:
                    assert y.format == "csr" and x.nnz == y.nnz and (x != y).nnz == 0
                else:
                    np.testing.assert_array_equal(x, y)
    assert (mask[4] == 0).all()  # the user's mask is not modified


@pytest.mark.parametrize("states", [2, 7])
def test_forest_is_pymdptoolbox(states):
    for sparse in [False, True]:
        P0, R0 = theirs.example.forest(S=states, r1=3, r2=5, p=0.2, is_sparse=sparse)
        P1, R1 = ours.example.forest(S=states, r1=3, r2=5, p=0.2, is_sparse=sparse)
        np.testing.assert_array_equal(R0, R1)
        for a in range(2):
            x, y = P0[a], P1[a]
            if sparse:
                assert x.dtype == y.dtype and (x != y).nnz == 0
            else:
                np.testing.assert_array_equal(x, y)


# --- verbose output -----------------------------------------------------------------------


def printed(model):
    model.setVerbose()
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        model.run()
    return out.getvalue().splitlines()


@pytest.mark.parametrize(
    "make",
    [
        lambda mdp, P, R: mdp.ValueIteration(P, R, 0.9),
        lambda mdp, P, R: mdp.ValueIterationGS(P, R, 0.9),
        lambda mdp, P, R: mdp.PolicyIteration(P, R, 0.9),
        lambda mdp, P, R: mdp.PolicyIterationModified(P, R, 0.9),
        lambda mdp, P, R: mdp.RelativeValueIteration(P, R),
        lambda mdp, P, R: mdp.FiniteHorizon(P, R, 0.9, 3),
    ],
    ids=["vi", "vigs", "pi", "pim", "rvi", "fh"],
)
def test_verbose_output_is_pymdptoolbox(make):
    P, R = MODELS["dense-60-3"]
    mine, reference = printed(make(ours.mdp, P, R)), printed(make(theirs.mdp, P, R))
    assert len(mine) == len(reference) > 1
    for line, expected in zip(mine, reference):
        words, expected_words = line.split("\t"), expected.split("\t")
        try:
            value, expected_value = float(words[-1]), float(expected_words[-1])
        except ValueError:
            assert line == expected
        else:  # the variation, which may differ in its last digits
            assert words[:-1] == expected_words[:-1] and abs(value - expected_value) < 1e-9
    silent = ours.mdp.ValueIteration(P, R, 0.9)
    silent.setVerbose()
    silent.setSilent()
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        silent.run()
    assert out.getvalue() == ""


# --- errors -------------------------------------------------------------------------------


def malformed():
    P, R = theirs.example.forest()
    not_stochastic = P.copy()
    not_stochastic[0, 1, 0] = 0.3
    negative = np.array([[[1.5, -0.5], [0, 1]], [[1, 0], [0, 1]]])
    nan_probability = P.copy()
    nan_probability[1, 2, 0] = np.nan
    nan_reward = R.copy()
    nan_reward[1, 1] = np.nan
    square = [np.full((3, 4), 0.25), np.full((3, 4), 0.25)]
    return {
        "not-stochastic": (not_stochastic, R, "StochasticError"),
        "not-stochastic-sparse": (
            [scipy.sparse.csr_matrix(p) for p in not_stochastic],
            R,
            "StochasticError",
        ),
        "negative": (negative, np.zeros((2, 2)), "NonNegativeError"),
        "not-square": (square, np.zeros((3, 2)), "SquareError"),
        "nan-probability": (nan_probability, R, "StochasticError"),
        "states-disagree": (P, np.zeros((4, 2)), "InvalidError"),
        "actions-disagree": (P, np.zeros((3, 3)), "InvalidError"),
        "P-two-dimensional": (P[0], R, "InvalidError"),
        "R-four-dimensional": (P, np.zeros((2, 3, 3, 1)), "InvalidError"),
        # pymdptoolbox fails later with a ValueError of its iteration bound.
        "nan-reward": (P, nan_reward, None),
    }


MALFORMED = malformed()


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_arrays_raise_pymdptoolbox_classes(case):
    P, R, name = MALFORMED[case]
    if name is not None:
        with pytest.raises(getattr(theirs.error, name)):
            theirs.mdp.ValueIteration(P, R, 0.9)
    expected = getattr(ours.error, name or "InvalidError")
    for make in [
        lambda: ours.mdp.ValueIteration(P, R, 0.9),
        lambda: ours.mdp.PolicyIteration(P, R, 0.9),
        lambda: ours.mdp.QLearning(P, R, 0.9),
    ]:
        with pytest.raises(expected) as raised:
            make()
        error = raised.value
        assert isinstance(error, ours.error.Error)
        assert isinstance(error, rlcontrol.InvalidInputError)
        assert isinstance(error, ValueError) and str(error) and "\n" not in str(error)
    if name is not None:
        with pytest.raises(expected):
            ours.util.check(P, R)


EXAMPLES = {theirs.mdp: theirs.example, ours.mdp: ours.example}


@pytest.mark.parametrize(
    "make",
    [
        lambda mdp, P, R: mdp.ValueIteration(P, R, 0),
        lambda mdp, P, R: mdp.ValueIteration(P, R, 1.5),
        lambda mdp, P, R: mdp.ValueIteration(P, R, float("nan")),
        lambda mdp, P, R: mdp.PolicyIteration(P, R, -0.1),
        lambda mdp, P, R: mdp.FiniteHorizon(P, R, 2, 3),
        lambda mdp, P, R: mdp.ValueIteration(P, R, 0.9, epsilon=0),
        lambda mdp, P, R: mdp.ValueIterationGS(P, R, 0.9, max_iter=0),
        lambda mdp, P, R: mdp.RelativeValueIteration(P, R, epsilon=-1),
        lambda mdp, P, R: mdp.FiniteHorizon(P, R, 0.9, 0),
        lambda mdp, P, R: mdp.QLearning(P, R, 0.9, n_iter=9999),
        lambda mdp, P, R: mdp.PolicyIteration(P, R, 0.9, policy0=[0, 1]),
        lambda mdp, P, R: mdp.PolicyIteration(P, R, 0.9, policy0=[0, 0.5, 1]),
        lambda mdp, P, R: mdp.ValueIteration(P, R, 0.9, initial_value=[1, 2]),
        lambda mdp, P, R: EXAMPLES[mdp].forest(S=1),
        lambda mdp, P, R: EXAMPLES[mdp].rand(3, 1),
    ],
)
def test_bad_arguments_raise_assertion_errors_as_pymdptoolbox(make):
    P, R = theirs.example.forest()
    with pytest.raises(AssertionError):
        make(theirs.mdp, P, R)
    with pytest.raises(ours.error.ArgumentError) as raised:
        make(ours.mdp, P, R)
    error = raised.value
    assert isinstance(error, (AssertionError, ValueError, rlcontrol.InvalidInputError))
    assert isinstance(error, ours.error.Error) and "\n" not in str(error)


@pytest.mark.parametrize(
    "make, words",
    [
        (lambda mdp, P, R: mdp.PolicyIteration(P, R, 0.9, eval_type="exact"), "eval_type"),
        (lambda mdp, P, R: mdp.FiniteHorizon(P, R, 0.9, 3, h=[1, 2]), "length S"),
    ],
)
def test_bad_arguments_raise_value_errors_as_pymdptoolbox(make, words):
    P, R = ours.example.forest()
    with pytest.raises(ValueError):
        make(theirs.mdp, P, R)
    with pytest.raises(ours.error.ArgumentError, match=words):
        make(ours.mdp, P, R)


def test_errors_are_caught_as_pymdptoolbox_code_catches_them():
    P, R = ours.example.forest()
    P[0, 0, 0] = 0.5
    try:
        ours.mdp.ValueIteration(P, R, 0.9)
    except ours.error.Error as error:  # pymdptoolbox's user code
        assert error.message == "The transition probability matrix is not stochastic."
    else:
        pytest.fail("no error")
    with pytest.raises(rlcontrol.Error):  # rlcontrol's user code
        ours.mdp.ValueIteration(P, R, 0.9)


def test_linear_program_failure_is_an_error():
    P, R = ours.example.forest()
    with pytest.raises(ours.error.Error, match="linear program"):
        ran(ours.mdp.LP(P, R, 1))


# --- the Python examples ------------------------------------------------------------------


@pytest.mark.parametrize("name", ["own_mdp.py", "pymdptoolbox_switch.py"])
def test_python_examples_run(name):
    done = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "python" / name)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip()


def test_pymdptoolbox_s_private_policy_helpers_give_its_values():
    """`_computePpolicyPRpolicy`, `_evalPolicyIterative`, `_evalPolicyMatrix` and
    `_bellmanOperator`, which pymdptoolbox's own tests call, agree with pymdptoolbox."""
    for sparse in (False, True):
        P, R = theirs.example.forest(S=5, is_sparse=sparse)
        a = theirs.mdp.PolicyIteration(P, R, 0.9)
        b = ours.mdp.PolicyIteration(P, R, 0.9)
        (Pa, Ra), (Pb, Rb) = a._computePpolicyPRpolicy(), b._computePpolicyPRpolicy()
        np.testing.assert_array_equal(Pa, Pb)
        np.testing.assert_array_equal(np.asarray(Ra).ravel(), np.asarray(Rb).ravel())
        for helper in ("_evalPolicyIterative", "_evalPolicyMatrix"):
            getattr(a, helper)()
            getattr(b, helper)()
            assert_close(b.V, np.asarray(a.V).ravel(), 1e-10)
            policy_a, value_a = a._bellmanOperator()
            policy_b, value_b = b._bellmanOperator()
            assert policy_b.tolist() == np.asarray(policy_a).tolist()
            assert_close(value_b, value_a, 1e-10)


def test_a_reward_per_state_is_one_vector_for_every_action_as_pymdptoolbox_keeps_it():
    P, _ = ours.example.small()
    mdp = ours.mdp.MDP(P, (5, -1), None, None, None)
    assert mdp.R[0] is mdp.R[1] and mdp.R[0].tolist() == [5.0, -1.0]


def test_random_masks_as_pymdptoolbox_takes_them():
    with pytest.raises(TypeError):
        ours.example.rand(S=3, A=2, mask=True)
    mask = scipy.sparse.csr_matrix([[1, 0, 0], [0, 1, 1], [1, 0, 1]])
    for sparse in (False, True):
        P, R = ours.example.rand(S=3, A=2, mask=mask, is_sparse=sparse)
        assert ours.util.check(P, R) is None
