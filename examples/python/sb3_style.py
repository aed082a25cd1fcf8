"""stable-baselines3's workflow on rlcontrol's learners: learn, save, load, predict, evaluate.

Tabular Q-learning (the library's, in Rust, stepping Gymnasium's environment) on FrozenLake
without slipping, with SB3's names: ``Model(env, algorithm, **settings)``,
``model.learn(total_timesteps=..., callback=...)``, ``model.save`` / ``Model.load`` (a JSON
file: settings, actions and the Q-table as exact floats), ``model.predict`` on one observation
and on a batch, and ``evaluate_policy``'s ``(mean, std)``. A callback stops the run once half
of the last 100 episodes reached the goal (the learner explores with ε = 0.1 all along; its
greedy policy is the optimal one by then); the CSV logger writes one row per episode.

Run: python examples/python/sb3_style.py [--out sb3_style]   (a folder for the files)
"""

import argparse
import os
from typing import Any, List

import gymnasium
import numpy as np

import rlcontrol.gym as rg

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
parser.add_argument("--out", default="sb3_style", help="the folder of the model file and progress.csv")
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)


class HalfOf100Episodes(rg.BaseCallback):
    """Stops the run once half of the last 100 episodes reached the goal (return 1)."""

    def __init__(self) -> None:
        super().__init__()
        self.recent: List[float] = []

    def _on_step(self) -> bool:
        self.recent = (self.recent + [self.locals["episode_return"]])[-100:]
        return not (len(self.recent) == 100 and sum(self.recent) >= 50)


env = gymnasium.make("FrozenLake-v1", is_slippery=False)
model = rg.Model(env, "q-learning", seed=0, alpha=0.5, epsilon=0.1, random_ties=True)
logger = rg.configure(args.out, ["csv"])
model.set_logger(logger)
model.learn(total_timesteps=50_000, callback=HalfOf100Episodes())
logger.close()
learned = model.learned
assert learned is not None
print(
    f"learned: {len(learned.returns if learned.returns is not None else [])} episodes, "
    f"{model.num_timesteps} steps, stopped by {learned.stopped_by}"
)

path = os.path.join(args.out, "frozen_lake.json")
model.save(path)
loaded = rg.Model.load(path, env=env)
same = np.asarray(loaded.q).tobytes() == np.asarray(model.q).tobytes()
print(f"saved and loaded {path}: the same Q-table bit for bit: {same}")

observation, _ = env.reset(seed=0)
action, _ = loaded.predict(observation)
batch: Any = loaded.predict(np.arange(16))[0]
print(f"predict({observation}) = {action}; greedy actions of all 16 states: {batch.tolist()}")

mean, std = rg.evaluate_policy(loaded, env, n_eval_episodes=20)
print(f"evaluate_policy over 20 episodes: mean return {mean:.2f} ± {std:.2f}")
assert same and mean == 1.0
