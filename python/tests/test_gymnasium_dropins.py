"""The environments registered under Gymnasium's names are drop-ins for Gymnasium's own:
the same spaces and dtypes, and for the same `reset(seed=...)` and actions the same
observations, rewards, terminated and truncated flags, episode after episode (through
`gymnasium.make`, with its time limits)."""

import pickle

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import rlcontrol  # noqa: E402,F401
from rlcontrol import InvalidInputError  # noqa: E402
from rlcontrol.envs import DROP_INS  # noqa: E402

NAMES = sorted(DROP_INS)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_300_random_actions_give_gymnasiums_trajectory(name, seed):
    theirs, ours = gym.make(name), gym.make(f"rlcontrol/{name}")
    assert ours.observation_space == theirs.observation_space
    assert ours.action_space == theirs.action_space
    assert ours.spec.max_episode_steps == theirs.spec.max_episode_steps
    first_theirs, _ = theirs.reset(seed=seed)
    first_ours, _ = ours.reset(seed=seed)
    assert first_ours.dtype == first_theirs.dtype == np.float32
    assert np.array_equal(first_ours, first_theirs)
    actions = np.random.default_rng(seed).integers(0, theirs.action_space.n, size=300)
    episodes = 1
    for k, action in enumerate(actions):
        o_t, r_t, term_t, trunc_t, _ = theirs.step(int(action))
        o_o, r_o, term_o, trunc_o, _ = ours.step(int(action))
        assert o_o.dtype == np.float32
        assert np.array_equal(o_o, o_t), (k, o_o, o_t)
        assert (r_o, term_o, trunc_o) == (r_t, term_t, trunc_t), k
        if term_t or trunc_t:
            # The next episode's first state comes from the same generator in both.
            again_t, _ = theirs.reset()
            again_o, _ = ours.reset()
            assert np.array_equal(again_o, again_t)
            episodes += 1
    if name == "MountainCar-v0":
        assert episodes == 2  # 300 random steps: one truncation at 200
    theirs.close()
    ours.close()


def test_gymnasiums_actions_mean_what_they_mean_there():
    env = gym.make("rlcontrol/CartPole-v1").unwrapped
    env.reset(seed=0)
    x_dot_before = env._core.observation(0)[1]
    env.step(1)  # push right
    assert env._core.observation(0)[1] > x_dot_before
    with pytest.raises(InvalidInputError, match="not in the action space"):
        env.step(2)
    car = gym.make("rlcontrol/MountainCar-v0").unwrapped
    assert car.action_values == [-1.0, 0.0, 1.0]


def test_the_acrobot_observes_cosines_and_sines():
    env = gym.make("rlcontrol/Acrobot-v1")
    observation, _ = env.reset(seed=4)
    assert observation.shape == (6,)
    state = env.unwrapped._core.observation(0)
    assert np.allclose(observation[:4], [np.cos(state[0]), np.sin(state[0]), np.cos(state[1]), np.sin(state[1])], atol=1e-6)


def test_gymnasiums_keywords_and_reset_options():
    # sutton_barto_reward: 0 per step, -1 at the fall, as Gymnasium gives.
    theirs = gym.make("CartPole-v1", sutton_barto_reward=True)
    ours = gym.make("rlcontrol/CartPole-v1", sutton_barto_reward=True)
    theirs.reset(seed=3)
    ours.reset(seed=3)
    rewards = []
    for _ in range(60):
        a, b = theirs.step(1), ours.step(1)
        assert a[1:4] == b[1:4]
        rewards.append(b[1])
        if a[2]:
            break
    assert rewards[-1] == -1.0 and set(rewards[:-1]) == {0.0}
    # Gymnasium's reset bounds.
    first_t, _ = gym.make("MountainCar-v0").reset(seed=1, options={"low": -0.5, "high": -0.45})
    first_o, _ = gym.make("rlcontrol/MountainCar-v0").reset(seed=1, options={"low": -0.5, "high": -0.45})
    assert np.array_equal(first_o, first_t) and -0.5 <= first_o[0] <= -0.45
    with pytest.raises(InvalidInputError, match="goal_velocity"):
        gym.make("rlcontrol/MountainCar-v0", goal_velocity=0.1)
    with pytest.raises(InvalidInputError, match="unknown reset option 'start'"):
        gym.make("rlcontrol/Acrobot-v1").reset(options={"start": 0})


def test_the_library_forms_keep_their_continuous_input():
    for name, low, high in [("CartPoleForce-v0", -10.0, 10.0), ("MountainCarForce-v0", -1.0, 1.0), ("AcrobotTorque-v0", -1.0, 1.0)]:
        env = gym.make(f"rlcontrol/{name}")
        assert isinstance(env.action_space, gym.spaces.Box)
        assert env.action_space.low[0] == low and env.action_space.high[0] == high
        assert env.observation_space.dtype == np.float64
        env.close()


def test_a_pickled_drop_in_continues_as_the_original():
    env = gym.make("rlcontrol/Acrobot-v1").unwrapped
    env.reset(seed=7)
    for _ in range(10):
        env.step(2)
    copy = pickle.loads(pickle.dumps(env))
    for _ in range(20):
        assert np.array_equal(env.step(0)[0], copy.step(0)[0])
    assert np.array_equal(env.reset()[0], copy.reset()[0])
