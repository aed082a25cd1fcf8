"""rlcontrol's systems as Gymnasium environments: Gymnasium's own checker, seeding, spaces,
terminated against truncated, the library's dynamics bit for bit, the toy-text model,
pictures, pickling and deep copies."""

import copy
import math
import pickle
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import rlcontrol  # noqa: E402
from rlcontrol.envs import ENVIRONMENTS, SystemEnv, ids  # noqa: E402

#: Every registered id with the variants its keywords give.
VARIANTS = [(env_id, {}) for env_id in ids()] + [
    ("rlcontrol/DCMotor-v0", {"discrete_actions": True}),
    ("rlcontrol/PendulumSwingUp-v0", {"discrete_actions": True}),
    ("rlcontrol/CarOnHill-v0", {"discrete_actions": True}),
    ("rlcontrol/Gridworld-v0", {"map": "S..#\n.#..\n...G"}),
    ("rlcontrol/RandomMDP-v0", {"states": 12, "actions": 3}),
]


def strict_warnings(env_id=""):
    """Every warning of the checker fails the test but its advice to normalize a Box action
    space to [-1, 1] (a voltage range is physical; Gymnasium's Pendulum-v1 gets it too) and,
    for the drop-in of CartPole-v1, the infinite velocity bounds of Gymnasium's own space."""
    warnings.simplefilter("error")
    warnings.filterwarnings("ignore", message=".*symmetric and normalized space")
    if env_id.endswith("/CartPole-v1"):
        warnings.filterwarnings("ignore", message=".*Box observation space m.*infinity")


def rollout(env, actions_seed, steps, reset_seed=None):
    """Observations, rewards and flags of `steps` random steps (resetting after an end)."""
    space = copy.deepcopy(env.action_space)
    space.seed(actions_seed)
    out = []
    if reset_seed is not None:
        env.reset(seed=reset_seed)
    for _ in range(steps):
        observation, reward, terminated, truncated, _ = env.step(space.sample())
        out.append((np.array(observation).tolist(), reward, terminated, truncated))
        if terminated or truncated:
            observation, _ = env.reset()
            out.append((np.array(observation).tolist(), None, None, None))
    return out


def test_every_environment_is_registered():
    assert set(ids()) == {f"rlcontrol/{name}" for name in ENVIRONMENTS}
    for env_id in ids():
        assert env_id in gym.registry
    assert gym.registry["rlcontrol/DCMotor-v0"].max_episode_steps == 300
    assert gym.registry["rlcontrol/CleaningRobot-v0"].max_episode_steps == 1000


@pytest.mark.parametrize("env_id, kwargs", VARIANTS)
def test_gymnasium_checker_passes(env_id, kwargs):
    env = gym.make(env_id, render_mode="rgb_array", **kwargs)
    with warnings.catch_warnings():
        strict_warnings(env_id)
        check_env(env.unwrapped)
    # Also after a seeded reset and a few steps (the checker reseeds).
    env.reset(seed=3)
    for _ in range(5):
        env.step(env.action_space.sample())
    with warnings.catch_warnings():
        strict_warnings(env_id)
        check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("env_id, kwargs", VARIANTS)
def test_same_seed_same_episode(env_id, kwargs):
    a, b = gym.make(env_id, **kwargs), gym.make(env_id, **kwargs)
    first_a, _ = a.reset(seed=11)
    first_b, _ = b.reset(seed=11)
    assert np.array_equal(first_a, first_b)
    assert rollout(a, 5, 60) == rollout(b, 5, 60)
    # Reseeding gives the same episode again.
    again, _ = a.reset(seed=11)
    assert np.array_equal(again, first_a)


def test_seeds_give_different_first_states():
    env = gym.make("rlcontrol/DCMotor-v0")
    firsts = {tuple(env.reset(seed=s)[0]) for s in range(10)}
    assert len(firsts) == 10
    # Unseeded environments start from different states (seeds from the operating system).
    starts = {tuple(gym.make("rlcontrol/DCMotor-v0").reset()[0]) for _ in range(5)}
    assert len(starts) == 5


def test_spaces_bounds_and_dtypes():
    motor = gym.make("rlcontrol/DCMotor-v0")
    box = motor.observation_space
    assert isinstance(box, gym.spaces.Box) and box.dtype == np.float64 and box.shape == (2,)
    assert box.low.tolist() == [-math.pi, -16 * math.pi]
    assert box.high.tolist() == [math.pi, 16 * math.pi]
    action = motor.action_space
    assert isinstance(action, gym.spaces.Box) and action.dtype == np.float64
    assert action.shape == (1,) and action.low.tolist() == [-10.0] and action.high.tolist() == [10.0]
    discrete = gym.make("rlcontrol/DCMotor-v0", discrete_actions=True)
    assert discrete.action_space == gym.spaces.Discrete(5)
    assert discrete.unwrapped.action_values == [-10.0, -5.0, 0.0, 5.0, 10.0]
    chosen = gym.make("rlcontrol/DCMotor-v0", discrete_actions=True, action_values=[-3, 3])
    assert chosen.action_space == gym.spaces.Discrete(2)
    pendulum = gym.make("rlcontrol/PendulumSwingUp-v0", discrete_actions=True)
    assert pendulum.unwrapped.action_values == [-3.0, 0.0, 3.0]
    robot = gym.make("rlcontrol/CleaningRobot-v0")
    assert robot.observation_space == gym.spaces.Discrete(6)
    assert robot.action_space == gym.spaces.Discrete(2)
    forest = gym.make("rlcontrol/Forest-v0", states=7)
    assert forest.observation_space == gym.spaces.Discrete(7)
    observation, _ = forest.reset(seed=0)
    assert isinstance(observation, int) and forest.observation_space.contains(observation)


def test_motor_steps_are_the_linear_model_bit_for_bit():
    env = gym.make("rlcontrol/DCMotor-v0", initial="test")
    x, _ = env.reset(seed=0)
    assert x.tolist() == [-math.pi, 0.0]
    a, b = [[1.0, 0.0049], [0.0, 0.9540]], [0.0021, 0.8505]
    rng = np.random.default_rng(4)
    for _ in range(200):
        u = float(rng.uniform(-12.0, 12.0))  # outside ±10 V is saturated
        sat = min(max(u, -10.0), 10.0)
        angle = a[0][0] * x[0] + a[0][1] * x[1] + b[0] * sat
        velocity = a[1][0] * x[0] + a[1][1] * x[1] + b[1] * sat
        expected = [min(max(angle, -math.pi), math.pi), min(max(velocity, -16 * math.pi), 16 * math.pi)]
        reward = -(5.0 * x[0] * x[0] + 0.01 * x[1] * x[1] + 0.01 * sat * sat)
        x_next, r, terminated, truncated, info = env.step(np.array([u]))
        assert x_next.dtype == np.float64 and x_next.tolist() == expected
        assert r == reward and not terminated and not truncated and info == {}
        x = x_next


def test_terminated_is_kept_apart_from_truncated():
    robot = gym.make("rlcontrol/CleaningRobot-v0")
    robot.reset(seed=0, options={"state": 4})
    observation, reward, terminated, truncated, _ = robot.step(1)  # right from 4: the terminal 5
    assert (observation, reward, terminated, truncated) == (5, 5.0, True, False)
    # The step limit truncates without terminating.
    short = gym.make("rlcontrol/CleaningRobot-v0", max_episode_steps=3)
    short.reset(seed=0, options={"state": 2})
    flags = [short.step(a)[2:4] for a in (0, 1, 0)]  # 1, 2, 1: never terminal
    assert flags == [(False, False), (False, False), (False, True)]
    motor = gym.make("rlcontrol/DCMotor-v0")
    motor.reset(seed=1)
    ends = [motor.step(np.array([0.0]))[2:4] for _ in range(300)]
    assert ends[-1] == (False, True) and not any(t or u for t, u in ends[:-1])


def test_reset_options_choose_first_states():
    motor = gym.make("rlcontrol/DCMotor-v0")
    x, _ = motor.reset(seed=0, options={"initial": "test"})
    assert x.tolist() == [-math.pi, 0.0]
    x, _ = motor.reset(options={"state": [0.5, -1.0]})
    assert x.tolist() == [0.5, -1.0]
    evaluation = {tuple(s) for s in motor.unwrapped.evaluation_states.tolist()}
    assert len(evaluation) == 45
    for _ in range(5):
        x, _ = motor.reset(options={"initial": "evaluation"})
        assert tuple(x.tolist()) in evaluation
    pendulum = gym.make("rlcontrol/PendulumSwingUp-v0")
    assert pendulum.reset(seed=0)[0].tolist() == [-math.pi, 0.0]  # hanging down at rest
    robot = gym.make("rlcontrol/CleaningRobot-v0")
    assert {robot.reset(seed=s)[0] for s in range(40)} == {1, 2, 3, 4}


@pytest.mark.parametrize(
    "make, error",
    [
        (lambda: SystemEnv("dc-motor", render_mode="human"), "render_mode"),
        (lambda: gym.make("rlcontrol/Forest-v0", discrete_actions=True), "discrete_actions"),
        (lambda: gym.make("rlcontrol/Forest-v0", action_values=[1.0]), "actions"),
        (lambda: gym.make("rlcontrol/DCMotor-v0", discrete_actions=True, action_values=[]), "actions"),
        (lambda: gym.make("rlcontrol/Forest-v0", no_such=1), "no_such"),
        (lambda: gym.make("rlcontrol/DCMotor-v0", initial="random"), "initial"),
    ],
)
def test_bad_keywords_are_invalid_input(make, error):
    with pytest.raises(rlcontrol.InvalidInputError, match=error):
        make()


def test_bad_actions_and_states_are_invalid_input():
    robot = gym.make("rlcontrol/CleaningRobot-v0").unwrapped
    robot.reset(seed=0)
    with pytest.raises(rlcontrol.InvalidInputError, match="outside Discrete"):
        robot.step(2)
    with pytest.raises(rlcontrol.InvalidInputError, match="outside Discrete"):
        robot.reset(options={"state": 6})
    with pytest.raises(rlcontrol.InvalidInputError, match="unknown reset option"):
        robot.reset(options={"start": 1})
    motor = gym.make("rlcontrol/DCMotor-v0").unwrapped
    motor.reset(seed=0)
    with pytest.raises(rlcontrol.InvalidInputError, match="finite"):
        motor.step(np.array([np.nan]))
    with pytest.raises(rlcontrol.InvalidInputError, match="outside"):
        motor.reset(options={"state": [4.0, 0.0]})


def test_finite_models_expose_p_like_toy_text():
    env = gym.make("rlcontrol/StochasticCleaningRobot-v0").unwrapped
    mdp = env.to_mdp()
    P, R = mdp.P, mdp.R
    assert set(env.P) == set(range(6))
    terminal = set(int(s) for s in mdp.terminal)
    for s in range(6):
        assert set(env.P[s]) == {0, 1}
        for a in range(2):
            total = 0.0
            for p, s_next, r, done in env.P[s][a]:
                assert p == P[a, s, s_next]
                assert done == (s_next in terminal)
                total += p
            assert math.isclose(total, 1.0, rel_tol=0, abs_tol=1e-12)
    # The model's expected rewards are those of the FiniteMdp.
    for s in range(6):
        for a in range(2):
            expected = sum(p * r for p, _, r, _ in env.P[s][a])
            assert math.isclose(expected, R[s, a], abs_tol=1e-12)


def test_pictures_are_rgb_arrays():
    for env_id, kwargs in VARIANTS:
        env = gym.make(env_id, render_mode="rgb_array", **kwargs)
        env.reset(seed=0)
        picture = env.render()
        assert picture.dtype == np.uint8 and picture.ndim == 3 and picture.shape[2] == 3
    motor = gym.make("rlcontrol/DCMotor-v0", render_mode="rgb_array")
    motor.reset(seed=0, options={"state": [0.0, 0.0]})
    up = motor.render()
    motor.reset(options={"state": [math.pi / 2, 0.0]})
    assert not np.array_equal(up, motor.render())  # the mark moves with the angle
    plain = gym.make("rlcontrol/DCMotor-v0")
    plain.reset(seed=0)
    with pytest.warns(UserWarning, match="render mode"):
        assert plain.render() is None


@pytest.mark.parametrize("env_id, kwargs", VARIANTS)
def test_pickled_and_copied_environments_continue_identically(env_id, kwargs):
    env = gym.make(env_id, **kwargs)
    env.reset(seed=21)
    rollout(env, 1, 17)
    twins = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    expected = rollout(env, 2, 80)
    for twin in twins:
        assert rollout(twin, 2, 80) == expected


def test_a_system_env_takes_a_finite_mdp():
    P = np.array([[[0.5, 0.5], [0.0, 1.0]], [[1.0, 0.0], [0.2, 0.8]]])
    R = np.array([[1.0, 0.0], [0.0, 2.0]])
    mdp = rlcontrol.FiniteMdp.from_arrays(P, R, 0.9)
    env = SystemEnv(mdp)
    assert env.observation_space == gym.spaces.Discrete(2)
    env.reset(seed=0)
    assert env.to_mdp() == mdp
    twin = pickle.loads(pickle.dumps(env))
    assert rollout(twin, 0, 30) == rollout(env, 0, 30)
