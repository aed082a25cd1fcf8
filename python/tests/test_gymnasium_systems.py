"""The Gymnasium-constant systems (mountain car, cart-pole, acrobot) against Gymnasium's own
implementation: from the same first state under the same actions, every state, reward and
termination agrees to 1e-12 until the episode ends."""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import rlcontrol  # noqa: E402,F401
import rlcontrol.vector  # noqa: E402,F401
from rlcontrol.envs import SystemEnv  # noqa: E402

#: (rlcontrol system, Gymnasium id, steps): long enough for each to end or run far.
PAIRS = [
    ("mountain-car", "MountainCar-v0", 200),
    ("cart-pole", "CartPole-v1", 500),
    ("cart-pole:integrator=semi-implicit", "CartPole-v1", 500),
    ("acrobot", "Acrobot-v1", 500),
]


def gymnasium_env(gym_id, system):
    env = gym.make(gym_id).unwrapped
    if "semi-implicit" in system:
        # Gymnasium's CartPoleEnv takes its integrator as an attribute, not a keyword.
        env.kinematics_integrator = "semi-implicit"
    return env


def ours(system):
    name, _, parameters = system.partition(":")
    keywords = dict(item.split("=") for item in parameters.split(",") if item)
    return SystemEnv(name, discrete_actions=True, **keywords)


@pytest.mark.parametrize("system, gym_id, steps", PAIRS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_trajectory_matches_gymnasium_step_for_step(system, gym_id, steps, seed):
    theirs = gymnasium_env(gym_id, system)
    theirs.reset(seed=seed)
    start = np.array(theirs.state, dtype=np.float64)
    mine = ours(system)
    observation, _ = mine.reset(options={"state": start})
    assert np.array_equal(observation, start)
    actions = np.random.default_rng(seed).integers(0, theirs.action_space.n, size=steps)
    for k, action in enumerate(actions):
        _, their_reward, their_terminated, _, _ = theirs.step(int(action))
        observation, reward, terminated, _, _ = mine.step(int(action))
        their_state = np.array(theirs.state, dtype=np.float64)
        assert np.allclose(observation, their_state, rtol=0, atol=1e-12), (k, observation, their_state)
        assert reward == float(their_reward), k
        assert terminated == bool(their_terminated), k
        if terminated:
            break
    mine.close()
    theirs.close()


def test_the_catalog_lists_them_with_gymnasiums_actions():
    for name, count in [("mountain-car", 3), ("cart-pole", 2), ("acrobot", 3)]:
        env = SystemEnv(name, discrete_actions=True)
        assert env.action_space.n == count
        env.close()
    assert rlcontrol.systems.build("cart-pole").actions == [-10.0, 10.0]
    assert rlcontrol.systems.build("acrobot").state_bounds[0].shape == (4,)


def test_the_vector_of_a_gymnasium_name_points_to_gymnasium_and_the_library_form():
    with pytest.raises(rlcontrol.InvalidInputError, match="make_vec.*CartPoleForce-v0"):
        rlcontrol.vector.make("CartPole-v1", num_envs=2)


def test_vector_copies_of_a_four_dimensional_system_step_like_single_ones():
    vector = rlcontrol.vector.make("CartPoleForce-v0", num_envs=3, discrete_actions=True)
    observations, _ = vector.reset(seed=5)
    assert observations.shape == (3, 4)
    singles = []
    for i in range(3):
        env = SystemEnv("cart-pole", discrete_actions=True)
        env.reset(options={"state": observations[i]})
        singles.append(env)
    actions = np.array([0, 1, 1])
    stepped, rewards, terminated, _, _ = vector.step(actions)
    for i, env in enumerate(singles):
        observation, reward, done, _, _ = env.step(int(actions[i]))
        assert np.array_equal(stepped[i], observation)
        assert rewards[i] == reward and terminated[i] == done
