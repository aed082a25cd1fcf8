"""Finite MDPs from NumPy and SciPy arrays in MDPToolbox's layouts."""

import mdptoolbox.example
import numpy as np
import pytest
import scipy.sparse as sp

import rlcontrol

S = 10


@pytest.fixture(scope="module")
def catalog_forest():
    return rlcontrol.systems.build(f"forest:states={S}")


@pytest.fixture(scope="module")
def q_star(catalog_forest):
    return rlcontrol.QIteration(tolerance=1e-12).solve(catalog_forest).q


@pytest.fixture(scope="module")
def forest_arrays():
    """MDPToolbox's forest: P (A, S, S) and R (S, A)."""
    return mdptoolbox.example.forest(S=S)


def transition_rewards(P, R):
    """R as (A, S, S): the reward of (s, a) on every successor."""
    return np.repeat(R.T[:, :, None], P.shape[2], axis=2)


def solve(mdp):
    return rlcontrol.QIteration(tolerance=1e-12).solve(mdp).q


def test_dense_arrays_give_the_catalog_model(forest_arrays, catalog_forest, q_star):
    P, R = forest_arrays
    mdp = rlcontrol.FiniteMdp.from_arrays(P, R, 0.9)
    assert (mdp.num_states, mdp.num_actions, mdp.gamma) == (S, 2, 0.9)
    assert mdp.num_transitions == catalog_forest.num_transitions
    np.testing.assert_allclose(solve(mdp), q_star, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(mdp.P, P)
    np.testing.assert_allclose(mdp.R, R, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(catalog_forest.P, P)


@pytest.mark.parametrize("layout", ["S,A", "S", "A,S,S", "list of dense", "list of sparse"])
def test_every_reward_layout(forest_arrays, q_star, layout):
    P, R = forest_arrays
    if layout == "S":
        # A reward per state, whatever the action: a model of its own, checked against (S, A).
        r = R[:, 0]
        expected = solve(rlcontrol.FiniteMdp.from_arrays(P, np.column_stack([r, r]), 0.9))
        np.testing.assert_allclose(
            solve(rlcontrol.FiniteMdp.from_arrays(P, r, 0.9)), expected, rtol=0, atol=1e-12
        )
        return
    rewards = {
        "S,A": R,
        "A,S,S": transition_rewards(P, R),
        "list of dense": list(transition_rewards(P, R)),
        "list of sparse": [sp.csr_matrix(m) for m in transition_rewards(P, R) * (P > 0)],
    }[layout]
    mdp = rlcontrol.FiniteMdp.from_arrays(P, rewards, 0.9)
    np.testing.assert_allclose(solve(mdp), q_star, rtol=0, atol=1e-12)


@pytest.mark.parametrize("kind", ["csr", "csc", "coo", "csr_array", "dense list", "tuple", "object array"])
def test_per_action_matrices(forest_arrays, q_star, kind):
    P, R = forest_arrays
    matrices = {
        "csr": [sp.csr_matrix(p) for p in P],
        "csc": [sp.csc_matrix(p) for p in P],
        "coo": [sp.coo_matrix(p) for p in P],
        "csr_array": [sp.csr_array(p) for p in P],
        "dense list": [p for p in P],
        "tuple": tuple(p for p in P),
        "object array": np.array([sp.csr_matrix(p) for p in P] + [None], dtype=object)[:2],
    }[kind]
    mdp = rlcontrol.FiniteMdp.from_arrays(matrices, R, 0.9)
    np.testing.assert_allclose(solve(mdp), q_star, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(mdp.P, P)


def test_mdptoolbox_sparse_forest(q_star):
    P, R = mdptoolbox.example.forest(S=S, is_sparse=True)
    mdp = rlcontrol.FiniteMdp.from_arrays(P, R, 0.9)
    np.testing.assert_allclose(solve(mdp), q_star, rtol=0, atol=1e-12)


def test_sparse_with_duplicates_and_unsorted_indices_is_summed(forest_arrays, q_star):
    P, R = forest_arrays
    matrices = []
    for p in P:
        indptr, indices, data = [0], [], []
        for s in range(S):
            # Every entry of the row as two halves, the columns in decreasing order.
            for t in np.flatnonzero(p[s])[::-1]:
                indices += [t, t]
                data += [p[s, t] / 2, p[s, t] / 2]
            indptr.append(len(indices))
        m = sp.csr_matrix((np.array(data), np.array(indices), np.array(indptr)), shape=(S, S))
        assert not m.has_canonical_format
        matrices.append(m)
    mdp = rlcontrol.FiniteMdp.from_arrays(matrices, R, 0.9)
    np.testing.assert_allclose(solve(mdp), q_star, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(mdp.P, P)
    # The caller's matrices are left as they were.
    assert not matrices[0].has_canonical_format and matrices[0].nnz == 2 * np.count_nonzero(P[0])


@pytest.mark.parametrize("dtype", [np.float32, np.int64, np.int32, np.uint8])
def test_other_element_types(dtype):
    # A deterministic chain: integer probabilities are exact.
    P = np.zeros((2, 4, 4))
    for s in range(4):
        P[0, s, s] = 1
        P[1, s, min(s + 1, 3)] = 1
    R = np.array([[0, 1], [0, 1], [0, 1], [5, 5]])
    expected = solve(rlcontrol.FiniteMdp.from_arrays(P, R.astype(float), 0.9))
    got = solve(rlcontrol.FiniteMdp.from_arrays(P.astype(dtype), R.astype(dtype), 0.9))
    np.testing.assert_array_equal(got, expected)


def test_float32_probabilities_are_renormalized(forest_arrays, q_star):
    P, R = forest_arrays
    mdp = rlcontrol.FiniteMdp.from_arrays(P.astype(np.float32), R, 0.9)
    np.testing.assert_allclose(mdp.P.sum(axis=2), 1.0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(solve(mdp), q_star, rtol=0, atol=1e-5)


def test_non_contiguous_readonly_and_big_endian_arrays(forest_arrays, q_star):
    P, R = forest_arrays
    # A transposed view of a transposed copy: the same values with other strides.
    strided = np.ascontiguousarray(P.transpose(0, 2, 1)).transpose(0, 2, 1)
    assert not strided.flags.c_contiguous
    readonly = R.copy()
    readonly.flags.writeable = False
    mdp = rlcontrol.FiniteMdp.from_arrays(strided, readonly, 0.9)
    np.testing.assert_allclose(solve(mdp), q_star, rtol=0, atol=1e-12)
    swapped = P.astype(P.dtype.newbyteorder(">"))
    mdp = rlcontrol.FiniteMdp.from_arrays(swapped, R.tolist(), 0.9)
    np.testing.assert_allclose(solve(mdp), q_star, rtol=0, atol=1e-12)
    # Every other row and column of a bigger array.
    big = np.zeros((2, 2 * S, 2 * S))
    big[:, ::2, ::2] = P
    mdp = rlcontrol.FiniteMdp.from_arrays(big[:, ::2, ::2], R, 0.9)
    np.testing.assert_allclose(solve(mdp), q_star, rtol=0, atol=1e-12)


def test_nested_lists_convert(robot):
    P = robot.P.tolist()
    R = robot.R.tolist()
    mdp = rlcontrol.FiniteMdp.from_arrays(P, R, 0.5, terminal=[0, 5])
    np.testing.assert_array_equal(solve(mdp), solve(robot))
    assert list(mdp.terminal) == [0, 5]


def test_names_and_terminal_states():
    P = np.array([[[1.0, 0.0], [0.0, 1.0]], [[0.0, 1.0], [0.0, 1.0]]])
    R = np.array([[0.0, 1.0], [0.0, 0.0]])
    mdp = rlcontrol.FiniteMdp.from_arrays(
        P, R, 0.9, terminal=np.array([1]), state_names=["start", "done"], action_names=["stay", "go"]
    )
    assert mdp.state_names == ["start", "done"]
    assert mdp.action_names == ["stay", "go"]
    assert list(mdp.terminal) == [1] and list(mdp.initial_states) == [0]
    assert mdp.is_deterministic
    assert mdp.with_gamma(0.5).gamma == 0.5 and mdp.gamma == 0.9
    assert "states=2" in repr(mdp)


def test_the_arrays_are_not_modified(forest_arrays):
    P, R = forest_arrays
    before = (P.copy(), R.copy())
    rlcontrol.FiniteMdp.from_arrays(P.astype(np.float32), R, 0.9)
    rlcontrol.FiniteMdp.from_arrays(P, R, 0.9)
    np.testing.assert_array_equal(P, before[0])
    np.testing.assert_array_equal(R, before[1])
