"""rlcontrol.vector: N copies stepped in Rust equal Gymnasium's SyncVectorEnv over the single
environments bit for bit (seeds, next-step autoreset, terminated and truncated flags)."""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import rlcontrol  # noqa: E402
import rlcontrol.vector  # noqa: E402

CASES = [
    ("DCMotor-v0", {}, 25),
    ("DCMotor-v0", {"discrete_actions": True}, 40),
    ("PendulumSwingUp-v0", {"discrete_actions": True}, 30),
    ("PendulumSwingUp-v0", {}, 30),
    ("CleaningRobot-v0", {}, 6),
    ("StochasticCleaningRobot-v0", {}, 5),
    ("Forest-v0", {"states": 5}, 7),
    ("RandomMDP-v0", {"states": 20, "actions": 3}, 9),
    ("Gridworld-v0", {"map": "S.#\n..G"}, 8),
]


def sync(name, num_envs, limit, kwargs):
    return gym.vector.SyncVectorEnv(
        [lambda: gym.make(f"rlcontrol/{name}", max_episode_steps=limit, **kwargs)] * num_envs,
        autoreset_mode=gym.vector.AutoresetMode.NEXT_STEP,
    )


def assert_same_runs(ours, theirs, steps, seed):
    o1, info1 = ours.reset(seed=seed)
    o2, info2 = theirs.reset(seed=seed)
    assert o1.dtype == o2.dtype and o1.shape == o2.shape and np.array_equal(o1, o2)
    assert info1 == {}
    space = theirs.action_space
    space.seed(seed + 1000)
    ends = 0
    for _ in range(steps):
        actions = space.sample()
        a, b = ours.step(actions), theirs.step(actions)
        for x, y in zip(a[:4], b[:4]):
            assert x.dtype == y.dtype and x.shape == y.shape
            assert np.array_equal(x, y)
        ends += int(np.sum(a[2] | a[3]))
    return ends


@pytest.mark.parametrize("name, kwargs, limit", CASES)
@pytest.mark.parametrize("num_envs", [1, 4])
def test_equals_sync_vector_env_bit_for_bit(name, kwargs, limit, num_envs):
    ours = rlcontrol.vector.make(name, num_envs=num_envs, max_episode_steps=limit, **kwargs)
    theirs = sync(name, num_envs, limit, kwargs)
    assert ours.single_observation_space == theirs.single_observation_space
    assert ours.single_action_space == theirs.single_action_space
    assert ours.observation_space == theirs.observation_space
    assert ours.action_space == theirs.action_space
    ends = assert_same_runs(ours, theirs, 120, seed=7)
    assert ends > 0  # episodes ended and copies were reset on the next step
    # Reseeding restarts both identically.
    assert_same_runs(ours, theirs, 30, seed=99)


def test_terminated_and_truncated_and_next_step_autoreset():
    env = rlcontrol.vector.make("CleaningRobot-v0", num_envs=2, max_episode_steps=2)
    env.reset(seed=0)
    env._core.reset(0, state=4)
    env._core.reset(1, state=2)
    obs, rewards, terminated, truncated, _ = env.step(np.array([1, 0]))  # 4 → 5; 2 → 1
    assert obs.tolist() == [5, 1] and rewards.tolist() == [5.0, 0.0]
    assert terminated.tolist() == [True, False] and truncated.tolist() == [False, False]
    obs, rewards, terminated, truncated, _ = env.step(np.array([0, 1]))  # reset; 1 → 2 (limit)
    assert obs[0] in (1, 2, 3, 4) and obs[1] == 2
    assert rewards.tolist() == [0.0, 0.0]
    assert terminated.tolist() == [False, False] and truncated.tolist() == [False, True]
    obs, rewards, terminated, truncated, _ = env.step(np.array([0, 0]))  # copy 1 is reset
    assert obs[1] in (1, 2, 3, 4) and rewards[1] == 0.0 and not terminated[1] and not truncated[1]


def test_the_default_limit_is_the_registered_one():
    env = rlcontrol.vector.make("rlcontrol/DCMotor-v0", num_envs=3)
    env.reset(seed=1)
    actions = np.zeros((3, 1))
    for _ in range(299):
        assert not env.step(actions)[3].any()
    assert env.step(actions)[3].all()


def test_reset_mask_seed_lists_and_buffers():
    env = rlcontrol.vector.make("DCMotor-v0", num_envs=3)
    first, _ = env.reset(seed=[5, None, 7])
    single = [gym.make("rlcontrol/DCMotor-v0") for _ in range(2)]
    assert np.array_equal(first[0], single[0].reset(seed=5)[0])
    assert np.array_equal(first[2], single[1].reset(seed=7)[0])
    env.step(np.ones((3, 1)))
    before, *_ = env.step(np.ones((3, 1)))
    after, _ = env.reset(options={"reset_mask": np.array([False, True, False])})
    assert np.array_equal(after[[0, 2]], before[[0, 2]])
    assert not np.array_equal(after[1], before[1])
    shared = rlcontrol.vector.make("DCMotor-v0", num_envs=2, copy=False)
    a, _ = shared.reset(seed=0)
    b, *_ = shared.step(np.zeros((2, 1)))
    assert a is b  # the environment's own buffer


def test_unseeded_vectors_differ():
    a = rlcontrol.vector.make("DCMotor-v0", num_envs=2).reset()[0]
    b = rlcontrol.vector.make("DCMotor-v0", num_envs=2).reset()[0]
    assert not np.array_equal(a, b)


def test_bad_input_is_invalid_input():
    with pytest.raises(rlcontrol.InvalidInputError, match="unknown environment"):
        rlcontrol.vector.make("LunarLander-v3")
    with pytest.raises(rlcontrol.InvalidInputError, match="num_envs"):
        rlcontrol.vector.make("DCMotor-v0", num_envs=0)
    env = rlcontrol.vector.make("CleaningRobot-v0", num_envs=2)
    env.reset(seed=0)
    with pytest.raises(rlcontrol.InvalidInputError, match="outside Discrete"):
        env.step(np.array([0, 2]))
    with pytest.raises(rlcontrol.InvalidInputError, match="3 actions for 2"):
        env.step(np.array([0, 1, 0]))
    with pytest.raises(rlcontrol.InvalidInputError, match="reset_mask"):
        env.reset(options={"reset_mask": [True]})
    motor = rlcontrol.vector.make("DCMotor-v0", num_envs=2)
    motor.reset(seed=0)
    with pytest.raises(rlcontrol.InvalidInputError, match="finite"):
        motor.step(np.array([[0.0], [np.inf]]))


def test_pictures_one_per_copy():
    env = rlcontrol.vector.make("PendulumSwingUp-v0", num_envs=2, render_mode="rgb_array")
    env.reset(seed=0)
    pictures = env.render()
    assert len(pictures) == 2 and all(p.dtype == np.uint8 and p.ndim == 3 for p in pictures)


def test_hostile_steps_and_sizes_are_refused_by_name():
    """As Gymnasium's SyncVectorEnv: no step before reset; a discrete action is an index
    (1.7 and NaN are refused, not truncated); a bool is not a number of copies; seeds are
    non-negative integers (beyond 64 bits folded, as Gymnasium takes them)."""
    vector = rlcontrol.vector.make("DCMotor-v0", num_envs=2, discrete_actions=True)
    with pytest.raises(gym.error.ResetNeeded):
        vector.step(np.array([0, 1]))
    vector.reset(seed=0)
    for bad in ([1.7, 0.9], [np.nan, 0.0]):
        with pytest.raises(rlcontrol.InvalidInputError, match="environment 0 is not an index"):
            vector.step(np.array(bad))
    vector.step(np.array([1.0, 4.0]))  # whole numbers are indices
    with pytest.raises(rlcontrol.InvalidInputError, match="num_envs = True"):
        rlcontrol.vector.make("DCMotor-v0", True)
    with pytest.raises(rlcontrol.InvalidInputError, match="seed = -1"):
        vector.reset(seed=[0, -1])
    first, _ = vector.reset(seed=2**64 + 5)
    again, _ = vector.reset(seed=2**64 + 5)
    assert np.array_equal(first, again)
