"""rlcontrol.gym: the library's learners driving Gymnasium's own environments, checked against
exact answers (to_mdp + Q-iteration), and collect / evaluate / to_mdp themselves. The long
runs (MountainCar, Pendulum at full size) are in benchmarks/python/gym_targets.py."""

import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import rlcontrol  # noqa: E402
import rlcontrol.gym as rg  # noqa: E402


def optimal_actions(q_star, tolerance=1e-9):
    """The set of optimal actions of every state."""
    best = q_star.max(axis=1, keepdims=True)
    return [set(np.flatnonzero(row >= b - tolerance)) for row, b in zip(q_star, best)]


def test_to_mdp_is_the_toy_text_model():
    env = gym.make("FrozenLake-v1", is_slippery=True)
    mdp = rg.to_mdp(env, gamma=0.9)
    P, R = mdp.P, mdp.R
    model = env.unwrapped.P
    assert mdp.num_states == 17 and mdp.num_actions == 4  # 16 cells and the end
    assert [int(s) for s in mdp.terminal] == [16]
    for s in range(16):
        for a in range(4):
            expected = np.zeros(17)
            reward = 0.0
            for p, s_next, r, done in model[s][a]:
                expected[16 if done else s_next] += p
                reward += p * r
            assert np.allclose(P[a, s], expected, atol=1e-12)
            assert math.isclose(R[s, a], reward, abs_tol=1e-12)
    # Values are the episodic ones: reaching the goal is worth 1 and nothing after.
    v = rlcontrol.QIteration(tolerance=1e-12).solve(mdp).v
    assert v[16] == 0.0 and v[15] == 0.0 and 0.0 < v[0] < 1.0


def test_q_learning_on_frozen_lake_finds_the_optimal_policy():
    env = gym.make("FrozenLake-v1", is_slippery=False)
    gamma = 0.95
    # Gymnasium's FrozenLake tutorial's α and γ; a behaviour exploring half of the time, as
    # Q-learning (off-policy) allows, visits every state often enough to learn all of them.
    learned = rg.learn(env, "q-learning", seed=0, episodes=2000, gamma=gamma, alpha=0.8, epsilon=0.5, random_ties=True)
    assert learned.q.shape == (16, 4) and learned.returns.shape == (2000,)
    assert learned.steps == int(learned.lengths.sum())
    exact = rlcontrol.QIteration(tolerance=1e-12).solve(rg.to_mdp(env, gamma=gamma))
    best = optimal_actions(np.asarray(exact.q)[:16])
    wrong = [s for s in range(16) if learned.policy.index(s) not in best[s]]
    assert wrong == []
    assert np.max(np.abs(learned.q - np.asarray(exact.q)[:16])) < 1e-6
    result = rg.evaluate(env, learned.policy, episodes=5, seed=0)
    assert result.returns.tolist() == [1.0] * 5 and result.lengths.tolist() == [6] * 5


#: Gymnasium 1.4 registers Taxi-v4 only (v3 is deprecated there).
TAXI = "Taxi-v3" if "Taxi-v3" in gym.registry else "Taxi-v4"


def test_taxi_greedy_return_is_within_half_of_the_optimum():
    env = gym.make(TAXI)
    gamma = 0.99
    learned = rg.learn(env, "q-learning", seed=1, episodes=10000, gamma=gamma, alpha=0.1, epsilon=0.1, random_ties=True)
    exact = rlcontrol.QIteration(tolerance=1e-10).solve(rg.to_mdp(env, gamma=gamma))
    exact_policy = rg.GreedyPolicy(np.asarray(exact.q), list(range(6)), tabular=True)
    optimum = rg.evaluate(env, exact_policy, episodes=1000, seed=0)
    ours = rg.evaluate(env, learned.policy, episodes=1000, seed=0)
    assert optimum.terminated.all()
    assert ours.mean_return >= optimum.mean_return - 0.5, (ours.mean_return, optimum.mean_return)


def test_the_rust_learner_drives_the_python_environment():
    calls = {"reset": 0, "step": 0}

    class Counting(gym.Wrapper):
        def reset(self, **kwargs):
            calls["reset"] += 1
            return self.env.reset(**kwargs)

        def step(self, action):
            calls["step"] += 1
            return self.env.step(action)

    env = Counting(gym.make("CliffWalking-v1"))
    learned = rg.learn(env, "sarsa", seed=3, episodes=30, max_steps=500, alpha=0.5, epsilon=0.1, random_ties=True)
    assert calls == {"reset": 30, "step": learned.steps}
    again = rg.learn(
        Counting(gym.make("CliffWalking-v1")), "sarsa", seed=3, episodes=30, max_steps=500, alpha=0.5, epsilon=0.1, random_ties=True
    )
    assert np.array_equal(again.q, learned.q) and np.array_equal(again.returns, learned.returns)


@pytest.mark.parametrize("algorithm", rg.ON_BOXES)
def test_every_online_learner_runs_on_tables_and_boxes(algorithm):
    # The Monte Carlo methods (tables only, no alpha) are in test_sb3.py.
    table = rg.learn(gym.make("CliffWalking-v1"), algorithm, seed=0, episodes=5, max_steps=200, alpha=0.5)
    assert table.q.shape == (48, 4) and np.all(np.isfinite(table.q))
    car = gym.make("MountainCar-v0")
    approx = rg.learn(car, algorithm, seed=0, episodes=2, alpha=0.05, basis={"kind": "tiles", "tiles": [8, 8], "tilings": 4})
    values = approx.q(np.array([-0.5, 0.0]))
    assert values.shape == (3,) and approx.policy(np.array([-0.5, 0.0], dtype=np.float32)) in (0, 1, 2)


def test_the_cleaning_robot_q_table_converges_to_q_star():
    env = gym.make("rlcontrol/CleaningRobot-v0")
    robot = rlcontrol.systems.build("cleaning-robot")
    learned = rg.learn(env, "q-learning", seed=0, episodes=400, gamma=robot.gamma, alpha=0.5, epsilon=0.5)
    exact = np.asarray(rlcontrol.QIteration(tolerance=0.0).solve(robot).q)
    assert np.max(np.abs(learned.q - exact)) < 1e-6


def test_collect_gives_random_transitions():
    env = gym.make("MountainCar-v0")
    samples = rg.collect(env, 500, seed=4)
    assert samples.x.shape == (500, 2) and samples.x_next.shape == (500, 2)
    assert samples.u.dtype == np.int64 and set(samples.u.tolist()) == {0, 1, 2}
    assert samples.r.tolist() == [-1.0] * 500 and not samples.terminal.any()
    # Consecutive samples chain (one episode of 200 steps, then a reset).
    assert np.array_equal(samples.x[1:200], samples.x_next[:199])
    assert not np.array_equal(samples.x[200], samples.x_next[199])
    again = rg.collect(env, 500, seed=4)
    assert np.array_equal(again.x, samples.x) and np.array_equal(again.u, samples.u)
    pendulum = rg.collect(gym.make("Pendulum-v1"), 10, seed=0, actions=5)
    assert [float(a[0]) for a in pendulum.actions] == [-2.0, -1.0, 0.0, 1.0, 2.0]


def test_mountain_car_sarsa_with_tile_coding_reaches_the_goal():
    """Sutton and Barto's Example 10.1 settings (8 tilings of 8 x 8 tiles over the observation
    box, α = 0.5/8, ε = 0, Q starting at 0), γ = 0.99 (the library needs γ < 1): the greedy
    policy reaches the goal within 200 steps from at least 95% of 100 random starts."""
    env = gym.make("MountainCar-v0")
    learned = rg.learn(
        env, "sarsa", seed=0, episodes=500, gamma=0.99, alpha=0.5 / 8, epsilon=0.0,
        basis={"kind": "tiles", "tiles": [8, 8], "tilings": 8},
    )
    assert learned.q.kind == "linear" and learned.q.num_actions == 3 and learned.q.dimension == 2
    result = rg.evaluate(env, learned.policy, episodes=100, seed=1000)
    assert result.terminated.mean() >= 0.95, result.lengths


def test_mountain_car_fitted_q_iteration_reaches_the_goal():
    """A smaller version of benchmarks/python/gym_targets.py: fitted Q-iteration with extremely
    randomized trees (Ernst et al., 2005) on random-action samples from starts anywhere on the
    track, with 10000 samples, 5 trees and 60 iterations instead of 30000, 20 and 150 (which
    reach the goal from every start but take minutes). This size reaches it from about a third
    of the starts, where the random policy reaches it from none."""
    env = gym.make("MountainCar-v0")
    samples = rg.collect(env, 10000, seed=0, max_steps=50, reset_options={"low": -1.2, "high": 0.5})
    learned = rg.learn(
        env,
        "fitted-q-iteration",
        gamma=0.99,
        samples=samples,
        basis={"kind": "extra-trees", "trees": 5},
        max_iterations=60,
    )
    assert learned.q.kind == "extra-trees" and learned.iterations == 60
    result = rg.evaluate(env, learned.policy, episodes=20, seed=1000)
    rng = np.random.default_rng(0)
    random = rg.evaluate(env, lambda _: int(rng.integers(3)), episodes=20, seed=1000)
    assert random.terminated.sum() == 0
    assert result.terminated.mean() >= 0.25, result.lengths


def test_lspi_fits_a_linear_q_function_to_collected_samples():
    env = gym.make("MountainCar-v0")
    samples = rg.collect(env, 3000, seed=2, max_steps=50, reset_options={"low": -1.2, "high": 0.5})
    learned = rg.learn(env, "lspi", gamma=0.99, samples=samples, basis={"kind": "rbf", "centres": [5, 5]}, ridge=1e-6)
    assert learned.iterations >= 1 and learned.termination in rlcontrol.TERMINATIONS
    q = learned.q
    assert q.kind == "linear" and q.theta.shape == (3 * 25,)
    batch = q(samples.x[:7])
    assert batch.shape == (7, 3)
    assert np.array_equal(batch[2], q(samples.x[2]))
    assert q.greedy(samples.x[:7]).tolist() == [int(np.argmax(row)) for row in batch]
    with pytest.raises(rlcontrol.InvalidInputError, match="shape"):
        q(np.zeros(3))


def test_bad_input_is_invalid_input():
    with pytest.raises(rlcontrol.InvalidInputError, match="unknown algorithm"):
        rg.learn(gym.make("FrozenLake-v1"), "monte-carlo")
    with pytest.raises(rlcontrol.InvalidInputError, match="Box action space needs actions"):
        rg.learn(gym.make("Pendulum-v1"), "q-learning")
    with pytest.raises(rlcontrol.InvalidInputError, match="unknown field"):
        rg.learn(gym.make("FrozenLake-v1"), "q-learning", episodes=1, alhpa=0.1)
    with pytest.raises(rlcontrol.InvalidInputError, match="gamma"):
        rg.learn(gym.make("FrozenLake-v1"), "q-learning", gamma=1.5)
    with pytest.raises(rlcontrol.InvalidInputError, match="finite"):
        rg.learn(gym.make("CartPole-v1"), "q-learning", episodes=1, low=[-1] * 4, high=[1, np.inf, 1, 1])
    for bad in (1.7, -1, True):
        with pytest.raises(rlcontrol.InvalidInputError, match="seed"):
            rg.learn(gym.make("FrozenLake-v1"), "q-learning", episodes=1, seed=bad)
    with pytest.raises(rlcontrol.InvalidInputError, match="episodes = -3"):
        rg.learn(gym.make("FrozenLake-v1"), "q-learning", episodes=-3)
    with pytest.raises(rlcontrol.InvalidInputError, match="TimeLimit"):
        rg.learn(gym.make("FrozenLake-v1", max_episode_steps=None).unwrapped, "q-learning")
    with pytest.raises(rlcontrol.InvalidInputError, match="toy-text model"):
        rg.to_mdp(gym.make("MountainCar-v0"))


def test_an_exception_of_the_environment_stops_the_run():
    class Failing(gym.Wrapper):
        def __init__(self, env):
            super().__init__(env)
            self.steps = 0

        def step(self, action):
            self.steps += 1
            if self.steps == 25:
                raise RuntimeError("the plant tripped")
            return self.env.step(action)

    env = Failing(gym.make("FrozenLake-v1"))
    with pytest.raises(RuntimeError, match="the plant tripped"):
        rg.learn(env, "q-learning", episodes=1000)
    assert env.steps == 25  # nothing stepped after the exception

    class EarlyCut(gym.Wrapper):
        def step(self, action):
            observation, reward, terminated, _, info = self.env.step(action)
            return observation, reward, terminated, True, info

    with pytest.raises(rlcontrol.InvalidInputError, match="truncated its episode after 1 steps"):
        rg.learn(EarlyCut(gym.make("CliffWalking-v1")), "q-learning", episodes=3, max_steps=50)


def test_unbounded_observations_get_the_range_the_random_policy_visits():
    """Gymnasium's CartPole-v1 declares its velocities unbounded: the basis is laid over what
    the random policy visits, so Q depends on the velocities; a seed beyond 64 bits is taken
    (as Gymnasium takes it) and reproducible."""
    env = gym.make("CartPole-v1")
    learned = rg.learn(env, "q-learning", episodes=5, seed=2**70)
    again = rg.learn(gym.make("CartPole-v1"), "q-learning", episodes=5, seed=2**70)
    slow, fast = np.array([0.0, 0.0, 0.0, 0.0]), np.array([0.0, 1.5, 0.0, -1.5])
    assert not np.array_equal(learned.q(slow), learned.q(fast))
    assert np.array_equal(learned.q(fast), again.q(fast))


def test_a_gigantic_discrete_observation_space_is_refused_before_allocating():
    """A Q-table of 10**12 (or 2**62 x 4, whose size overflows 64 bits) states is refused by
    name, not allocated (an abort) nor wrapped to an empty table."""

    class Huge(gym.Env):
        def __init__(self, n):
            self.observation_space = gym.spaces.Discrete(n)
            self.action_space = gym.spaces.Discrete(4)

        def reset(self, *, seed=None, options=None):
            super().reset(seed=seed)
            return 0, {}

        def step(self, action):
            return 0, 0.0, True, False, {}

    for n in (10**12, 2**62):
        with pytest.raises(rlcontrol.InvalidInputError, match="states = .* too large"):
            rg.learn(Huge(n), "q-learning", episodes=1, max_steps=1)
