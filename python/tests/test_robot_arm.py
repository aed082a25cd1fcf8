"""The robot arm from Python: a system with two inputs (torques), whose discrete actions are
pairs. Fits, learners, the planner and the environments take the pairs as rows of numbers and
return action values `(M, 2)` and trajectory actions `(K, 2)`; the CLI's fit is reproduced
bit for bit, an environment step is the library's step, and what one input only allows fails
with one line."""

import pickle
import struct

import numpy as np
import pytest

import rlcontrol
import rlcontrol.envs
import rlcontrol.vector

#: The arm's default torque pairs: {−1.5, 0, 1.5} × {−1, 0, 1}.
PAIRS = [[a, b] for a in (-1.5, 0.0, 1.5) for b in (-1.0, 0.0, 1.0)]

#: A small triangular grid (3 centres per state variable: 81 centres).
GRID = {"kind": "triangular", "centres": [3, 3, 3, 3]}

#: Three chosen pairs.
CHOSEN = [[-1.5, -1.0], [0.0, 0.0], [1.5, 1.0]]


def bits(values):
    """The exact bits of floats, so that equal means equal to the last bit."""
    return [struct.pack("<d", float(v)) for v in np.ravel(values)]


@pytest.fixture(scope="module")
def arm():
    return rlcontrol.systems.build("robot-arm")


@pytest.fixture(scope="module")
def fit(arm):
    """Fuzzy Q-iteration over the three chosen pairs on the small grid."""
    return rlcontrol.FuzzyQIteration().solve(arm, actions=CHOSEN, approximator=GRID)


def one_line(error):
    message = str(error.value)
    assert message and "\n" not in message, message
    return message


def test_the_arm_lists_its_pairs(arm):
    assert arm.actions == PAIRS
    assert arm.state_bounds[0].shape == (4,)


@pytest.mark.parametrize(
    "arguments, actions",
    [([], None), (["--actions=-1.5:-1,0:0,1.5:1"], CHOSEN)],
    ids=["default-pairs", "chosen-pairs"],
)
def test_fuzzy_q_iteration_is_the_clis_bit_for_bit(cli, arm, arguments, actions):
    report = cli("fit", "robot-arm", "--algorithm", "fuzzy-q-iteration", "--centres", "3,3,3,3", *arguments)
    fit = rlcontrol.FuzzyQIteration().solve(arm, actions=actions, approximator=GRID)
    assert report["actions"] == (PAIRS if actions is None else CHOSEN)
    assert fit.iterations == report["iterations"]
    assert bits(fit.residuals) == bits(report["residuals"])
    assert fit.termination == report["termination"]
    assert fit.parameters == report["parameters"] == 81 * len(report["actions"])
    assert fit.q.action_values.shape == (len(report["actions"]), 2)
    assert fit.q.action_values.tolist() == report["actions"]
    # The greedy trajectory from the test state: the CLI's return and final state.
    assert arm.test_state.tolist() == report["x0"]
    trajectory = fit.rollout(arm, steps=report["evaluation_steps"])
    assert trajectory.discounted_return == report["return_from_x0"]
    assert bits(fit.rollout(arm).states[-1]) == bits(report["test_final_state"])


def test_given_pairs_round_trip_as_rows(arm, fit):
    assert fit.q.action_values.shape == (3, 2)
    assert fit.q.action_values.tolist() == CHOSEN
    assert fit.q.num_actions == 3
    # The same pairs as a NumPy array give the same fit.
    again = rlcontrol.FuzzyQIteration().solve(arm, actions=np.array(CHOSEN), approximator=GRID)
    assert again.q == fit.q and bits(again.residuals) == bits(fit.residuals)
    # The greedy policy applies pairs: (N, 2) for a batch, (2,) for one state.
    states = np.array([arm.test_state, np.zeros(4), [0.5, -1.0, -0.5, 2.0]])
    applied = fit.policy(states)
    assert applied.shape == (3, 2)
    indices = fit.policy.indices(states)
    assert applied.tolist() == [CHOSEN[j] for j in indices]
    assert fit.policy(arm.test_state).shape == (2,)
    # Q at chosen actions, by index or by pair.
    by_index = fit.q(states, indices)
    assert np.array_equal(by_index, fit.q(states, applied))
    assert np.array_equal(by_index, fit.q(states).max(axis=1))
    # A pickled Q-function keeps its pairs.
    restored = pickle.loads(pickle.dumps(fit.q))
    assert restored == fit.q and restored.action_values.tolist() == CHOSEN
    assert "(-1.5, -1)" in repr(fit.q)


def test_a_rollout_applies_pairs(arm, fit):
    trajectory = fit.rollout(arm, steps=7)
    assert trajectory.states.shape == (8, 4)
    assert trajectory.actions.shape == (7, 2)
    assert all(u in CHOSEN for u in trajectory.actions.tolist())
    # Each applied pair is the greedy one in the state it was applied in.
    assert np.array_equal(trajectory.actions, fit.policy(trajectory.states[:-1]))


def test_an_environment_step_is_the_librarys_step(arm, fit):
    """The environments replay a greedy rollout of the library state by state, bit for bit:
    continuous torques, discrete pairs, and a vector of copies."""
    trajectory = fit.rollout(arm, steps=6)
    env = rlcontrol.envs.SystemEnv("robot-arm")
    assert env.action_space.shape == (2,)
    assert env.action_space.low.tolist() == [-1.5, -1.0]
    assert env.action_space.high.tolist() == [1.5, 1.0]
    discrete = rlcontrol.envs.SystemEnv("robot-arm", discrete_actions=True, action_values=CHOSEN)
    assert discrete.action_space.n == 3 and discrete.action_values == CHOSEN
    start = trajectory.states[0]
    env.reset(options={"state": start})
    discrete.reset(options={"state": start})
    for k, u in enumerate(trajectory.actions):
        observation, reward, terminated, truncated, _ = env.step(u)
        assert bits(observation) == bits(trajectory.states[k + 1]), k
        assert reward == trajectory.rewards[k] and not terminated and not truncated
        observation, reward, _, _, _ = discrete.step(CHOSEN.index(u.tolist()))
        assert bits(observation) == bits(trajectory.states[k + 1]), k
        assert reward == trajectory.rewards[k]
    # A pickled environment of pairs continues as the original.
    copy = pickle.loads(pickle.dumps(discrete))
    assert copy.action_values == CHOSEN
    assert bits(copy.step(2)[0]) == bits(discrete.step(2)[0])
    vector = rlcontrol.vector.RustVectorEnv("robot-arm", 3)
    assert vector.single_action_space.shape == (2,)
    vector.reset(seed=0)
    core = vector._core
    for i in range(3):
        core.reset(i, state=start)
    observations, rewards, _, _, _ = vector.step(np.array([trajectory.actions[0]] * 3))
    assert observations.shape == (3, 4)
    assert all(bits(row) == bits(trajectory.states[1]) for row in observations)
    assert rewards.tolist() == [trajectory.rewards[0]] * 3


def test_the_registered_arm_has_nine_discrete_pairs():
    import gymnasium as gym

    env = gym.make("rlcontrol/RobotArm-v0", discrete_actions=True)
    assert env.action_space == gym.spaces.Discrete(9)
    assert env.unwrapped.action_values == PAIRS
    assert gym.make("rlcontrol/RobotArm-v0").action_space.shape == (2,)
    observation, _ = env.reset(seed=1)
    assert observation.shape == (4,)
    assert env.unwrapped.evaluation_states.shape == (49, 4)
    observation, reward, _, _, _ = env.step(8)
    assert np.isfinite(reward) and env.observation_space.contains(observation)


def test_planning_on_the_arm(arm):
    planner = rlcontrol.OptimisticPlanning(expansions=20)
    decision = planner.decide(arm, arm.test_state)
    assert 0 <= decision.action < 9 and decision.values.shape == (9,)
    chosen = planner.control(arm, steps=3, actions=CHOSEN)
    assert chosen.actions.shape == (3,) and chosen.values.shape == (3, 3)
    assert chosen.states.shape == (3, 4)


def test_online_learners_and_samples_on_the_arm(arm):
    run = rlcontrol.QLearning().learn(arm, trials=2, max_steps=20, reference=0.0, approximator=GRID)
    assert run.q.action_values.tolist() == PAIRS
    assert run.trajectory.actions.shape == (run.trajectory.rewards.shape[0], 2)
    assert all(u in PAIRS for u in run.trajectory.actions.tolist())
    pairs = rlcontrol.QLearning().learn(
        arm, trials=1, max_steps=10, reference=0.0, approximator=GRID, actions=CHOSEN
    )
    assert pairs.q.action_values.tolist() == CHOSEN
    samples = rlcontrol.collect_samples(arm, 300, seed=2, actions=CHOSEN)
    assert samples.action_values.tolist() == CHOSEN and samples.states.shape == (300, 4)
    lspi = rlcontrol.Lspi(max_iterations=3).fit(samples, approximator={"kind": "rbf", "centres": [2, 2, 2, 2]}, system=arm)
    assert lspi.q.action_values.shape == (3, 2)
    assert lspi.rollout(arm, steps=4).actions.shape == (4, 2)
    # Samples of pairs: indices, or the pairs themselves, with the pairs as action values.
    by_pair = rlcontrol.Samples(
        samples.states, samples.action_values[samples.actions], samples.rewards,
        samples.next_states, samples.terminal, action_values=CHOSEN,
    )
    assert by_pair == samples and pickle.loads(pickle.dumps(samples)) == samples


def test_what_one_input_only_allows_fails_in_one_line(arm, tmp_path):
    errors = rlcontrol.InvalidInputError
    solve = rlcontrol.FuzzyQIteration().solve
    with pytest.raises(errors, match="actions") as ragged:
        solve(arm, actions=[[1.5, 1.0], [0.0]], approximator=GRID)
    assert "same" in one_line(ragged)
    with pytest.raises(errors, match="actions") as mixed:
        solve(arm, actions=[1.5, [0.0, 0.0]], approximator=GRID)
    one_line(mixed)
    with pytest.raises(errors, match="actions must be finite") as infinite:
        solve(arm, actions=[[1.5, np.nan]], approximator=GRID)
    one_line(infinite)
    with pytest.raises(errors, match="actions") as scalars:
        solve(arm, actions=[-1.5, 0.0, 1.5], approximator=GRID)
    assert "2 coordinates" in one_line(scalars)
    with pytest.raises(errors, match="outside") as outside:
        solve(arm, actions=[[2.0, 0.0]], approximator=GRID)
    one_line(outside)
    with pytest.raises(errors, match=r"one input; this system has 2") as actor:
        rlcontrol.ActorCritic().learn(arm, trials=1, max_steps=5, reference=0.0)
    one_line(actor)
    samples = rlcontrol.collect_samples(arm, 20, seed=0, actions=CHOSEN)
    with pytest.raises(errors, match="sample files") as written:
        samples.write(tmp_path / "arm.csv")
    one_line(written)
    assert not (tmp_path / "arm.csv").exists()
    with pytest.raises(errors, match="sample files") as read:
        rlcontrol.Samples.read(tmp_path / "arm.csv", CHOSEN)
    one_line(read)
    env = rlcontrol.envs.SystemEnv("robot-arm")
    env.reset(seed=0)
    with pytest.raises(errors, match="expected 2") as single:
        env.step(1.0)
    one_line(single)
    with pytest.raises(errors, match="actions") as ragged_env:
        rlcontrol.envs.SystemEnv("robot-arm", discrete_actions=True, action_values=[[1.5, 1.0], [0.0]])
    one_line(ragged_env)


def test_one_input_systems_keep_their_shapes():
    motor = rlcontrol.systems.build("dc-motor")
    fit = rlcontrol.FuzzyQIteration().solve(motor, actions=[-10, 0, 10], approximator={"kind": "triangular", "centres": [5, 5]})
    assert fit.q.action_values.shape == (3,)
    assert fit.rollout(motor, steps=3).actions.shape == (3,)
    assert isinstance(fit.policy(motor.test_state), float)
    assert rlcontrol.envs.SystemEnv("dc-motor", discrete_actions=True).action_values == [-10.0, -5.0, 0.0, 5.0, 10.0]


@pytest.mark.parametrize("learner", ["Sarsa", "QLambda", "ExperienceReplay", "ApproxDyna", "OnlineLspi"])
def test_every_q_based_online_learner_takes_pairs(arm, learner):
    basis = {"kind": "rbf", "centres": [2, 2, 2, 2]} if learner == "OnlineLspi" else GRID
    run = getattr(rlcontrol, learner)().learn(
        arm, trials=2, max_steps=20, reference=0.0, approximator=basis, actions=CHOSEN
    )
    assert run.q.action_values.tolist() == CHOSEN
    assert run.trajectory.actions.shape == (run.trajectory.rewards.shape[0], 2)
    assert np.array_equal(run.trajectory.actions, run.policy(run.trajectory.states[:-1]))


def test_sample_fits_and_policy_search_on_pairs(arm):
    samples = rlcontrol.collect_samples(arm, 400, seed=1, actions=CHOSEN)
    for method, keywords in [
        (rlcontrol.FittedQIteration(max_iterations=3), {"approximator": "llr"}),
        (rlcontrol.FittedQIteration(max_iterations=3), {"approximator": "extra-trees"}),
        (rlcontrol.ApproximatePolicyIteration(max_iterations=3), {"approximator": {"kind": "rbf", "centres": [2, 2, 2, 2]}}),
    ]:
        fit = method.fit(samples, system=arm, **keywords)
        assert fit.q.action_values.tolist() == CHOSEN
        assert fit.rollout(arm, steps=3).actions.shape == (3, 2)
    search = rlcontrol.CrossEntropyPolicySearch(
        rbfs=2, population=10, max_iterations=2, steps=20, monte_carlo_runs=1
    ).solve(arm, actions=CHOSEN)
    assert search.q.kind == "rbf-policy" and search.q.action_values.tolist() == CHOSEN
    assert search.policy(arm.test_state).tolist() in CHOSEN
    # Curves of several runs keep the pairs in every run's trajectory.
    curves = rlcontrol.QLearning().run_experiment(arm, trials=2, runs=2, max_steps=10, reference=0.0, approximator=GRID)
    assert all(run.trajectory.actions.shape[1] == 2 for run in curves.runs)
