"""The targets of rlcontrol.gym on Gymnasium's own environments, at full size, with their
seeds and wall times (python/tests/test_gym.py runs smaller versions):

- FrozenLake-v1 (is_slippery=False): tabular Q-learning's greedy policy against the optimal
  actions of to_mdp + Q-iteration;
- Taxi-v3: the greedy policy's mean return over 1000 start states against the exact optimum's
  over the same starts (within 0.5);
- MountainCar-v0: fitted Q-iteration (extremely randomized trees), the share of
  100 random starts from which the greedy policy reaches the goal within 200 steps (≥ 95%);
- MountainCar-v0 online: SARSA with tile coding (Sutton and Barto's Example 10.1), the same;
- Pendulum-v1 with 5 torques {-2, -1, 0, 1, 2}: fitted Q-iteration (extremely randomized
  trees), the mean return over 100
  episodes (≥ -200);
- the learners' per-step cost on a Python environment against a pure-Gymnasium loop.

    .venv/bin/python benchmarks/python/gym_targets.py [--only NAME]
"""

import argparse
import time

import gymnasium as gym
import numpy as np

import rlcontrol
import rlcontrol.gym as rg


def timed(f):
    start = time.perf_counter()
    value = f()
    return value, time.perf_counter() - start


def frozen_lake():
    env = gym.make("FrozenLake-v1", is_slippery=False)
    gamma, seed = 0.95, 0
    learned, seconds = timed(lambda: rg.learn(env, "q-learning", seed=seed, episodes=2000, gamma=gamma, alpha=0.8, epsilon=0.5, random_ties=True))
    q_star = np.asarray(rlcontrol.QIteration(tolerance=1e-12).solve(rg.to_mdp(env, gamma=gamma)).q)[:16]
    best = q_star.max(axis=1)
    wrong = [s for s in range(16) if q_star[s, learned.policy.index(s)] < best[s] - 1e-9]
    print(f"FrozenLake-v1 (not slippery): Q-learning seed {seed}, 2000 episodes (alpha 0.8, epsilon 0.5, random ties, "
          f"gamma {gamma}), {learned.steps} steps in {seconds:.2f} s; states with a non-optimal greedy action: "
          f"{len(wrong)} of 16 -> {'reached' if not wrong else 'NOT reached'}")


def taxi():
    name = "Taxi-v3" if "Taxi-v3" in gym.registry else "Taxi-v4"  # Gymnasium 1.4 has v4 only
    env = gym.make(name)
    gamma, seed = 0.99, 1
    learned, seconds = timed(lambda: rg.learn(env, "q-learning", seed=seed, episodes=10000, gamma=gamma, alpha=0.1, epsilon=0.1, random_ties=True))
    exact = rlcontrol.QIteration(tolerance=1e-10).solve(rg.to_mdp(env, gamma=gamma))
    optimal = rg.GreedyPolicy(np.asarray(exact.q), list(range(6)), tabular=True)
    optimum = rg.evaluate(env, optimal, episodes=1000, seed=0).mean_return
    ours = rg.evaluate(env, learned.policy, episodes=1000, seed=0).mean_return
    print(f"{name}: Q-learning seed {seed}, 10000 episodes (alpha 0.1, epsilon 0.1, random ties, gamma {gamma}), "
          f"{learned.steps} steps in {seconds:.2f} s; mean return over the starts of seeds 0-999: "
          f"greedy {ours:.3f}, exact optimum {optimum:.3f}, gap {optimum - ours:.3f} -> "
          f"{'reached' if optimum - ours <= 0.5 else 'NOT reached'} (target 0.5)")


def mountain_car():
    env = gym.make("MountainCar-v0")
    seed, count, trees = 0, 30000, 20
    samples, collect_s = timed(lambda: rg.collect(env, count, seed=seed, max_steps=50,
                                                  reset_options={"low": -1.2, "high": 0.5}))
    learned, fit_s = timed(lambda: rg.learn(env, "fitted-q-iteration", gamma=0.99, samples=samples,
                                            basis={"kind": "extra-trees", "trees": trees}, max_iterations=150))
    result = rg.evaluate(env, learned.policy, episodes=100, seed=1000)
    share = result.terminated.mean()
    print(f"MountainCar-v0: fitted Q-iteration with extra-trees ({trees} trees per action, Ernst et al. 2005), "
          f"gamma 0.99, {count} random-action samples (seed {seed}, episodes of at most 50 steps from positions "
          f"uniform in [-1.2, 0.5]) collected in {collect_s:.1f} s, fitted in {fit_s:.1f} s ({learned.iterations} "
          f"iterations, {learned.termination}); goal within 200 steps from {share:.0%} of 100 random starts "
          f"(reset seeds 1000-1099, mean {result.lengths.mean():.1f} steps) -> "
          f"{'reached' if share >= 0.95 else 'NOT reached'} (target 95%)")


def mountain_car_online():
    env = gym.make("MountainCar-v0")
    seed = 0
    learned, seconds = timed(lambda: rg.learn(env, "sarsa", seed=seed, episodes=500, gamma=0.99, alpha=0.5 / 8,
                                              epsilon=0.0, basis={"kind": "tiles", "tiles": [8, 8], "tilings": 8}))
    result = rg.evaluate(env, learned.policy, episodes=100, seed=1000)
    share = result.terminated.mean()
    print(f"MountainCar-v0: SARSA with tile coding (8 tilings of 8 x 8, alpha 0.5/8, epsilon 0, Sutton and Barto "
          f"Ex. 10.1; gamma 0.99), seed {seed}, 500 episodes, {learned.steps} steps in {seconds:.1f} s; goal within "
          f"200 steps from {share:.0%} of 100 random starts (reset seeds 1000-1099, mean {result.lengths.mean():.1f} "
          f"steps)")


def pendulum():
    env = gym.make("Pendulum-v1")
    seed, count, trees = 0, 60000, 20
    samples, collect_s = timed(lambda: rg.collect(env, count, seed=seed, actions=5, max_steps=20,
                                                  reset_options={"x_init": np.pi, "y_init": 8.0}))
    learned, fit_s = timed(lambda: rg.learn(env, "fitted-q-iteration", gamma=0.98, samples=samples, actions=5,
                                            basis={"kind": "extra-trees", "trees": trees}, max_iterations=100))
    result = rg.evaluate(env, learned.policy, episodes=100, seed=0)
    mean = result.mean_return
    print(f"Pendulum-v1, 5 torques: fitted Q-iteration with extra-trees ({trees} trees per action), gamma 0.98, "
          f"{count} random-action samples (seed {seed}, episodes of 20 steps from theta in [-pi, pi], "
          f"thetadot in [-8, 8]) collected in {collect_s:.1f} s, fitted in {fit_s:.1f} s ({learned.iterations} "
          f"iterations, {learned.termination}); mean return over 100 episodes (reset seeds 0-99): {mean:.1f} -> "
          f"{'reached' if mean >= -200 else 'NOT reached'} (target -200)")


def overhead():
    for name in ("FrozenLake-v1", "CartPole-v1"):
        env = gym.make(name) if name != "FrozenLake-v1" else gym.make(name, is_slippery=False)
        kwargs = {} if name == "FrozenLake-v1" else {"low": [-2.4, -3.0, -0.21, -3.5], "high": [2.4, 3.0, 0.21, 3.5],
                                                      "basis": {"kind": "tiles", "tiles": [6, 6, 6, 6], "tilings": 4}}
        learned, seconds = timed(lambda: rg.learn(env, "q-learning", seed=0, episodes=300, alpha=0.1, epsilon=0.1, **kwargs))
        steps = learned.steps
        space = env.action_space
        space.seed(0)
        actions = [space.sample() for _ in range(steps)]
        def loop():
            env.reset(seed=0)
            for a in actions:
                _, _, terminated, truncated, _ = env.step(a)
                if terminated or truncated:
                    env.reset()
        _, pure = timed(loop)
        print(f"{name}: rlcontrol.gym.learn (Q-learning, Rust agent driving the Python env) "
              f"{seconds / steps * 1e6:.2f} us/step over {steps} steps; pure Gymnasium loop (random actions, "
              f"same steps) {pure / steps * 1e6:.2f} us/step; overhead {(seconds - pure) / steps * 1e6:+.2f} us/step")


TARGETS = {"frozen-lake": frozen_lake, "taxi": taxi, "mountain-car": mountain_car, "mountain-car-online": mountain_car_online, "pendulum": pendulum, "overhead": overhead}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=sorted(TARGETS), help="run one target")
    args = parser.parse_args()
    print(f"rlcontrol {rlcontrol.__version__}, gymnasium {gym.__version__}")
    for name, run in TARGETS.items():
        if args.only in (None, name):
            _, seconds = timed(run)
            print(f"  ({name}: {seconds:.1f} s wall)")


if __name__ == "__main__":
    main()
