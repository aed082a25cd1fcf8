"""Steps per second of rlcontrol's vector environment (N copies stepped in one Rust call)
against Gymnasium's SyncVectorEnv over Gymnasium's own Pendulum-v1 and over the same
rlcontrol environment, for N = 1, 16, 256. A benchmark, not a test: it prints a table.

    .venv/bin/python benchmarks/python/vector_env.py [--seconds 1.0]

A step of N copies counts N environment steps. Actions are drawn before timing (uniform over
each action box), so the time is the environments' and the vectorization's alone.
"""

import argparse
import platform
import time

import gymnasium as gym
import numpy as np

import rlcontrol
import rlcontrol.vector


def rate(env, seconds, seed=0):
    """Environment steps per second of `env` (a VectorEnv) over about `seconds`."""
    env.reset(seed=seed)
    space = env.action_space
    space.seed(seed)
    actions = [np.asarray(space.sample()) for _ in range(64)]
    calls = 0
    start = time.perf_counter()
    while True:
        for a in actions:
            env.step(a)
        calls += len(actions)
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return calls * env.num_envs / elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="time per measurement")
    args = parser.parse_args()
    print(f"rlcontrol {rlcontrol.__version__}, gymnasium {gym.__version__}, numpy {np.__version__}, "
          f"Python {platform.python_version()}, {platform.machine()}")
    print(f"{'N':>5} {'rlcontrol.vector':>18} {'Sync(Pendulum-v1)':>18} {'Sync(rlcontrol)':>16} "
          f"{'ratio vs Pendulum-v1':>21} {'ratio vs Sync(ours)':>20}")
    for n in (1, 16, 256):
        ours = rate(rlcontrol.vector.make("PendulumSwingUp-v0", num_envs=n), args.seconds)
        theirs = rate(
            gym.vector.SyncVectorEnv([lambda: gym.make("Pendulum-v1")] * n,
                                     autoreset_mode=gym.vector.AutoresetMode.NEXT_STEP),
            args.seconds,
        )
        sync_ours = rate(
            gym.vector.SyncVectorEnv([lambda: gym.make("rlcontrol/PendulumSwingUp-v0")] * n,
                                     autoreset_mode=gym.vector.AutoresetMode.NEXT_STEP),
            args.seconds,
        )
        print(f"{n:>5} {ours:>16,.0f}/s {theirs:>16,.0f}/s {sync_ours:>14,.0f}/s "
              f"{ours / theirs:>20.1f}x {ours / sync_ours:>19.1f}x")


if __name__ == "__main__":
    main()
