"""rlcontrol.gym in stable-baselines3's vocabulary: predict, save/load, evaluate_policy, the step
budget, callbacks, the logger and the progress bar; every tabular learner of the library and
γ = 1 on episodic environments; and `learn` unchanged by all this, bit for bit."""

import hashlib
import json
import sys
import types

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import rlcontrol  # noqa: E402
import rlcontrol.gym as rg  # noqa: E402


def frozen_lake(**kwargs):
    return gym.make("FrozenLake-v1", is_slippery=False, **kwargs)


@pytest.fixture(scope="module")
def lake():
    """Q-learning on the non-slippery FrozenLake, and its environment."""
    env = frozen_lake()
    return env, rg.learn(env, "q-learning", seed=0, episodes=300, alpha=0.5, epsilon=0.3, random_ties=True)


@pytest.fixture(scope="module")
def car():
    """Linear SARSA on MountainCar (a Q-function over tiles), and its environment."""
    env = gym.make("MountainCar-v0")
    basis = {"kind": "tiles", "tiles": [8, 8], "tilings": 4}
    return env, rg.learn(env, "sarsa", seed=0, episodes=3, alpha=0.05, epsilon=0.0, basis=basis)


CAR_POINTS = np.random.default_rng(0).uniform([-1.2, -0.07], [0.6, 0.07], size=(40, 2))


# %% predict


def test_predict_one_observation_and_a_batch_is_the_greedy_policy_on_a_table(lake):
    env, learned = lake
    for x in range(16):
        action, state = learned.predict(x)
        assert state is None and isinstance(action, np.integer) and action == learned.policy(x)
        assert learned.predict(np.int64(x), deterministic=True)[0] == learned.policy(x)
    batch, state = learned.predict(np.arange(16), state="kept", episode_start=np.ones(16, dtype=bool))
    assert state == "kept" and batch.dtype == np.int64 and batch.shape == (16,)
    assert batch.tolist() == [learned.policy(x) for x in range(16)]
    assert batch.tolist() == np.argmax(learned.q, axis=1).tolist()
    # The action goes to env.step as it is.
    observation, _ = env.reset(seed=0)
    env.step(learned.predict(observation)[0])


def test_predict_on_box_observations_and_box_actions(car):
    env, learned = car
    batch, _ = learned.predict(CAR_POINTS)
    assert batch.shape == (40,) and batch.tolist() == [learned.policy(x) for x in CAR_POINTS]
    one, _ = learned.predict(CAR_POINTS[3].astype(np.float32))
    assert one == learned.policy(CAR_POINTS[3])
    with pytest.raises(rlcontrol.InvalidInputError, match="shape"):
        learned.predict(np.zeros(3))
    pendulum = gym.make("Pendulum-v1")
    torque = rg.learn(pendulum, "q-learning", seed=0, episodes=1, actions=3)
    x = np.array([1.0, 0.0, 0.5], dtype=np.float32)
    action, _ = torque.predict(x)
    assert action.shape == (1,) and action.dtype == np.float32 and np.array_equal(action, torque.policy(x))
    actions, _ = torque.predict(np.stack([x, x, -x]))
    assert actions.shape == (3, 1) and np.array_equal(actions[2], torque.policy(-x))


def test_predict_not_deterministic_explores_with_the_exploration_rate(lake):
    _, learned = lake
    greedy = learned.predict(np.zeros(2000, dtype=np.int64))[0]
    learned.exploration_rate = 0.5
    try:
        explored = learned.predict(np.zeros(2000, dtype=np.int64), deterministic=False)[0]
    finally:
        learned.exploration_rate = 0.05
    changed = np.mean(explored != greedy)
    assert 0.3 < changed < 0.45  # half explore, three quarters of those pick another action


# %% save and load


def test_save_and_load_give_the_same_q_table_bit_for_bit(lake, tmp_path):
    env, learned = lake
    path = tmp_path / "lake.json"
    learned.save(path)
    document = json.loads(path.read_text())
    assert document["format"] == "rlcontrol.gym model" and document["version"] == 1
    assert document["algorithm"] == "q-learning" and document["settings"] == learned.settings
    assert document["actions"] == [0, 1, 2, 3] and document["q"]["kind"] == "table"
    assert np.array(document["q"]["values"]).tobytes() == learned.q.tobytes()
    loaded = rg.Learned.load(path, env=env)
    assert loaded.q.tobytes() == learned.q.tobytes()
    assert loaded.returns.tobytes() == learned.returns.tobytes()
    assert np.array_equal(loaded.lengths, learned.lengths) and loaded.steps == learned.steps
    assert loaded.gamma == learned.gamma and loaded.seed == learned.seed
    assert loaded.observation_space == env.observation_space and loaded.action_space == env.action_space
    assert np.array_equal(loaded.predict(np.arange(16))[0], learned.predict(np.arange(16))[0])


def test_save_and_load_give_the_same_q_function_bit_for_bit(car, tmp_path):
    env, learned = car
    path = tmp_path / "car.json"
    learned.save(path)
    assert json.loads(path.read_text())["q"]["kind"] == "function"
    loaded = rg.Learned.load(path, env=env)
    assert loaded.q == learned.q
    assert loaded.q.theta.tobytes() == learned.q.theta.tobytes()
    assert loaded.q(CAR_POINTS).tobytes() == learned.q(CAR_POINTS).tobytes()
    assert np.array_equal(loaded.predict(CAR_POINTS)[0], learned.predict(CAR_POINTS)[0])
    # Box spaces come back with their bounds and dtype, without the environment too.
    alone = rg.Learned.load(path)
    assert alone.observation_space == env.observation_space


def test_box_actions_and_offline_fits_round_trip(tmp_path):
    pendulum = gym.make("Pendulum-v1")
    basis = {"kind": "rbf", "centres": [3, 3, 3]}
    fitted = rg.learn(pendulum, "lspi", seed=0, actions=3, samples=300, basis=basis, ridge=1e-6)
    fitted.save(tmp_path / "pendulum.json")
    loaded = rg.Learned.load(tmp_path / "pendulum.json", env=pendulum)
    assert all(np.array_equal(a, b) and a.dtype == b.dtype for a, b in zip(loaded.actions, fitted.actions))
    x = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, -2.0]])
    assert loaded.q(x).tobytes() == fitted.q(x).tobytes()
    assert loaded.termination == fitted.termination and loaded.iterations == fitted.iterations
    assert loaded.residuals.tobytes() == fitted.residuals.tobytes()


def test_a_file_of_another_kind_is_refused(lake, tmp_path):
    env, learned = lake
    not_json = tmp_path / "model.zip"
    not_json.write_bytes(b"PK\x03\x04 a stable-baselines3 zip")
    with pytest.raises(rlcontrol.InvalidInputError, match="not an rlcontrol.gym model file"):
        rg.Learned.load(not_json)
    other = tmp_path / "q.json"
    other.write_text(json.dumps({"q": [[0.0, 1.0]], "kind": "q-table"}))
    with pytest.raises(rlcontrol.InvalidInputError, match="its format is None"):
        rg.Learned.load(other)
    listed = tmp_path / "list.json"
    listed.write_text("[1, 2, 3]")
    with pytest.raises(rlcontrol.InvalidInputError, match="not an rlcontrol.gym model file"):
        rg.Model.load(listed)
    path = tmp_path / "lake.json"
    learned.save(path)
    future = json.loads(path.read_text())
    future["version"] = 2
    (tmp_path / "future.json").write_text(json.dumps(future))
    with pytest.raises(rlcontrol.InvalidInputError, match="version 2; this rlcontrol reads version 1"):
        rg.Learned.load(tmp_path / "future.json")
    # An environment of other spaces is refused too.
    with pytest.raises(rlcontrol.InvalidInputError, match="observation space"):
        rg.Learned.load(path, env=gym.make("FrozenLake-v1", map_name="8x8"))
    with pytest.raises(rlcontrol.InvalidInputError, match="observation space"):
        rg.Model.load(path, env=gym.make("CartPole-v1"))


# %% evaluate_policy


def test_evaluate_policy_is_the_hand_loop(lake):
    env, learned = lake
    slippery = gym.make("FrozenLake-v1")
    for environment in (env, slippery):
        rewards, lengths = [], []
        for i in range(7):
            observation, _ = environment.reset(seed=3 + i)
            total, steps, done = 0.0, 0, False
            while not done:
                action, _ = learned.predict(observation, deterministic=True)
                observation, reward, terminated, truncated, _ = environment.step(action)
                total, steps, done = total + float(reward), steps + 1, terminated or truncated
            rewards.append(total)
            lengths.append(steps)
        mean, std = rg.evaluate_policy(learned, environment, n_eval_episodes=7, seed=3)
        assert (mean, std) == (np.mean(rewards), np.std(rewards))
        assert rg.evaluate_policy(learned, environment, 7, return_episode_rewards=True, seed=3) == (rewards, lengths)
    seen = []
    rg.evaluate_policy(learned, env, 2, callback=lambda locals_, globals_: seen.append(locals_["reward"]))
    assert len(seen) == 12  # the optimal policy's 6 steps, twice
    with pytest.raises(AssertionError, match="Mean reward below threshold"):
        rg.evaluate_policy(learned, env, 2, reward_threshold=1.0)
    assert rg.evaluate_policy(learned, env, 2, reward_threshold=0.5) == (1.0, 0.0)


# %% the step budget, callbacks, logger and progress bar


def test_total_timesteps_stops_at_the_end_of_the_episode_that_reaches_it():
    env = frozen_lake()
    budgeted = rg.learn(env, "q-learning", seed=2, total_timesteps=500, alpha=0.5, random_ties=True)
    steps = np.cumsum(budgeted.lengths)
    assert steps[-1] >= 500 > steps[-2] and budgeted.steps == steps[-1]
    assert budgeted.stopped_by == "total_timesteps" and budgeted.termination == "stopped"
    # The same run as the one of that many episodes, bit for bit.
    episodes = rg.learn(env, "q-learning", seed=2, episodes=len(budgeted.lengths), alpha=0.5, random_ties=True)
    assert episodes.q.tobytes() == budgeted.q.tobytes() and episodes.stopped_by is None
    assert episodes.termination == "iteration-limit"
    # trials stops first when it comes first.
    few = rg.learn(env, "q-learning", seed=2, trials=3, total_timesteps=10_000)
    assert len(few.lengths) == 3 and few.stopped_by is None
    with pytest.raises(rlcontrol.InvalidInputError, match="total_timesteps = 0"):
        rg.learn(env, "q-learning", total_timesteps=0)
    with pytest.raises(rlcontrol.InvalidInputError, match="online learners"):
        rg.learn(gym.make("MountainCar-v0"), "lspi", total_timesteps=100)


class StopAfter(rg.BaseCallback):
    def __init__(self, episodes):
        super().__init__()
        self.episodes = episodes
        self.seen = []
        self.events = []

    def _on_training_start(self):
        self.events.append("start")

    def _on_step(self):
        self.seen.append((self.locals["episode_return"], self.locals["episode_length"], self.num_timesteps))
        assert self.locals["infos"][0]["episode"]["l"] == self.locals["episode_length"]
        return self.n_calls < self.episodes

    def _on_training_end(self):
        self.events.append("end")


def test_a_callback_returning_false_stops_the_run():
    env = frozen_lake()
    callback = StopAfter(5)
    learned = rg.learn(env, "sarsa", seed=1, episodes=100, callback=callback)
    assert len(learned.returns) == 5 and learned.stopped_by == "callback"
    assert callback.events == ["start", "end"] and callback.training_env is env and callback.model is None
    assert [r for r, _, _ in callback.seen] == learned.returns.tolist()
    assert [n for _, n, _ in callback.seen] == learned.lengths.tolist()
    assert [t for _, _, t in callback.seen] == np.cumsum(learned.lengths).tolist()
    # A function f(locals_, globals_), SB3's plain callback: only False stops (None goes on).
    calls = []
    learned = rg.learn(env, "sarsa", seed=1, episodes=20, callback=lambda l, g: calls.append(l["episode"]))
    assert len(learned.returns) == 20 and calls == list(range(20))
    stop = rg.learn(env, "sarsa", seed=1, episodes=20, callback=lambda l, g: l["episode"] < 2)
    assert len(stop.returns) == 3
    # A list: every callback is called; any False stops.
    first, second = StopAfter(4), StopAfter(100)
    listed = rg.learn(env, "sarsa", seed=1, episodes=20, callback=[first, second])
    assert len(listed.returns) == 4 and len(second.seen) == 4
    # An exception in the callback is raised.
    def broken(locals_, globals_):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        rg.learn(env, "sarsa", seed=1, episodes=20, callback=broken)
    with pytest.raises(rlcontrol.InvalidInputError, match="callback must be"):
        rg.learn(env, "sarsa", episodes=2, callback=3)


def test_the_csv_logger_writes_one_row_per_episode(tmp_path):
    env = frozen_lake()
    logger = rg.configure(str(tmp_path), ["csv"])
    learned = rg.learn(env, "q-learning", seed=4, episodes=40, alpha=0.5, random_ties=True, logger=logger)
    logger.close()
    import csv

    with open(tmp_path / "progress.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 40
    assert [float(r["rollout/ep_rew"]) for r in rows] == learned.returns.tolist()
    assert [int(r["rollout/ep_len"]) for r in rows] == learned.lengths.tolist()
    assert [int(r["time/total_timesteps"]) for r in rows] == np.cumsum(learned.lengths).tolist()
    assert [int(r["time/episodes"]) for r in rows] == list(range(1, 41))
    mean = [float(r["rollout/ep_rew_mean"]) for r in rows]
    assert mean[-1] == pytest.approx(np.mean(learned.returns))


def test_tensorboard_is_written_when_a_writer_is_importable_and_skipped_otherwise(tmp_path, monkeypatch):
    scalars = []

    class SummaryWriter:
        def __init__(self, log_dir):
            self.log_dir = log_dir

        def add_scalar(self, key, value, step):
            scalars.append((key, value, step))

        def flush(self):
            pass

        def close(self):
            scalars.append("closed")

    monkeypatch.setitem(sys.modules, "torch", None)
    monkeypatch.setitem(sys.modules, "torch.utils.tensorboard", None)
    monkeypatch.setitem(sys.modules, "tensorboardX", types.SimpleNamespace(SummaryWriter=SummaryWriter))
    env = frozen_lake()
    model = rg.Model(env, "q-learning", seed=0, episodes=3, tensorboard_log=str(tmp_path))
    model.learn(tb_log_name="lake")
    lengths = np.cumsum(model.learned.lengths).tolist()
    assert [step for key, _, step in scalars[:-1] if key == "rollout/ep_len"] == lengths
    assert [v for key, v, _ in scalars[:-1] if key == "rollout/ep_rew"] == model.learned.returns.tolist()
    assert scalars[-1] == "closed"
    # Neither writer: the output is skipped silently, the CSV still written.
    monkeypatch.setitem(sys.modules, "tensorboardX", None)
    logger = rg.configure(str(tmp_path / "none"), ["tensorboard", "csv"])
    assert logger.output_formats == ["csv"]
    rg.learn(env, "q-learning", episodes=2, logger=logger)
    logger.close()
    assert len((tmp_path / "none" / "progress.csv").read_text().splitlines()) == 3
    with pytest.raises(rlcontrol.InvalidInputError, match="unknown log format"):
        rg.configure(str(tmp_path), ["wandb"])


def test_the_progress_bar_with_tqdm_and_without(monkeypatch, capsys):
    env = frozen_lake()
    learned = rg.learn(env, "q-learning", seed=0, total_timesteps=300, progress_bar=True)
    assert learned.stopped_by == "total_timesteps"
    assert "300/300" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    rg.learn(env, "q-learning", seed=0, episodes=5, progress_bar=True)
    err = capsys.readouterr().err
    assert "5/5 episodes" in err and err.endswith("\n")


# %% the model class


def test_the_model_learns_predicts_saves_and_loads(tmp_path):
    env = frozen_lake()
    model = rg.Model(env, "q-learning", seed=0, alpha=0.5, epsilon=0.3, random_ties=True)
    with pytest.raises(rlcontrol.InvalidInputError, match="has not learned"):
        model.predict(0)
    callback = StopAfter(1000)
    assert model.learn(total_timesteps=2000, callback=callback) is model
    assert callback.model is model and callback.training_env is env
    assert model.num_timesteps == model.learned.steps >= 2000
    same = rg.learn(env, "q-learning", seed=0, total_timesteps=2000, alpha=0.5, epsilon=0.3, random_ties=True)
    assert same.q.tobytes() == model.q.tobytes()
    assert model.predict(np.arange(16))[0].tolist() == same.predict(np.arange(16))[0].tolist()
    model.save(tmp_path / "model.json")
    loaded = rg.Model.load(tmp_path / "model.json", env=env)
    assert loaded.get_env() is env and loaded.algorithm == "q-learning" and loaded.seed == 0
    assert loaded.settings == {"alpha": 0.5, "epsilon": 0.3, "random_ties": True}
    assert loaded.q.tobytes() == model.q.tobytes()
    # It learns again with the saved settings: the same run.
    assert loaded.learn(total_timesteps=2000).q.tobytes() == model.q.tobytes()
    # The function's file loads as a model, and the model's as a Learned.
    assert rg.Learned.load(tmp_path / "model.json").q.tobytes() == model.q.tobytes()
    mean, std = rg.evaluate_policy(loaded, env, n_eval_episodes=3)
    assert (mean, std) == (1.0, 0.0)


# %% every tabular learner, and gamma = 1


NEW = ("replay", "dyna-q", "mc-policy-iteration", "optimistic-mc")


def test_every_tabular_learner_of_the_cli_is_online(cli):
    # The CLI's learners of finite systems: those of `learn` without an approximate form's name.
    continuous = ("online-lspi", "actor-critic")
    tabular = [
        a["name"]
        for a in cli("list")["algorithms"]
        if "learn" in a["command"] and not a["name"].startswith("approx-") and a["name"] not in continuous
    ]
    assert list(rg.ONLINE) == tabular
    assert set(NEW) <= set(rg.ONLINE) and set(rg.ON_BOXES) == set(rg.ONLINE) - {"mc-policy-iteration", "optimistic-mc"}


@pytest.mark.parametrize("algorithm", rg.ONLINE)
def test_every_tabular_learner_runs_on_a_table(algorithm):
    env = gym.make("CliffWalking-v1")
    learned = rg.learn(env, algorithm, seed=0, episodes=6, max_steps=200)
    assert learned.q.shape == (48, 4) and np.all(np.isfinite(learned.q)) and len(learned.returns) == 6
    again = rg.learn(env, algorithm, seed=0, episodes=6, max_steps=200)
    assert again.q.tobytes() == learned.q.tobytes()  # seeded: reproducible
    assert learned.settings == again.settings and "kind" not in learned.settings


def test_the_new_learners_take_their_settings():
    env = frozen_lake()
    dyna = rg.learn(env, "dyna-q", seed=0, episodes=30, planning_steps=0, alpha=0.5, epsilon=0.3)
    plain = rg.learn(env, "q-learning", seed=0, episodes=30, alpha=0.5, epsilon=0.3)
    assert dyna.q.tobytes() == plain.q.tobytes()  # Dyna-Q with N = 0 is Q-learning
    assert dyna.settings["planning_steps"] == 0
    mc = rg.learn(env, "mc-policy-iteration", seed=0, episodes=30, trials_per_evaluation=5)
    assert mc.settings["trials_per_evaluation"] == 5
    with pytest.raises(rlcontrol.InvalidInputError, match="unknown field `alpha`"):
        rg.learn(env, "optimistic-mc", episodes=2, alpha=0.5)
    start = rg.learn(env, "replay", seed=0, episodes=1, initial_q=2.0, epsilon=1.0)
    assert start.settings["initial_q"] == 2.0 and start.q.max() == 2.0


@pytest.mark.parametrize("algorithm", ["replay", "dyna-q"])
def test_replay_and_dyna_q_run_on_box_observations(algorithm):
    env = gym.make("MountainCar-v0")
    planning = {"replays": 2} if algorithm == "replay" else {"planning_steps": 2}
    learned = rg.learn(env, algorithm, seed=0, episodes=1, basis={"kind": "rbf", "centres": [4, 4]}, **planning)
    assert learned.q(np.array([-0.5, 0.0])).shape == (3,)
    if algorithm == "dyna-q":
        assert learned.settings["model"] == "llr"  # the library's approx-dyna preset


def test_the_monte_carlo_methods_refuse_box_observations():
    for algorithm in ("mc-policy-iteration", "optimistic-mc"):
        with pytest.raises(rlcontrol.InvalidInputError, match="learns a table: Discrete observations only"):
            rg.learn(gym.make("MountainCar-v0"), algorithm, episodes=1)


def test_gamma_one_on_episodic_environments():
    env = frozen_lake()
    # Deterministic steps and α = 1: the undiscounted values, exactly 1 (the goal's reward)
    # where the goal can be reached, against γ^k with discounting.
    undiscounted = rg.learn(env, "q-learning", seed=0, episodes=300, gamma=1.0, alpha=1.0, epsilon=0.5, random_ties=True)
    assert undiscounted.q[0].max() == 1.0 and undiscounted.gamma == 1.0
    discounted = rg.learn(env, "q-learning", seed=0, episodes=300, gamma=0.9, alpha=1.0, epsilon=0.5, random_ties=True)
    assert discounted.q[0].max() == pytest.approx(0.9**5)
    for algorithm in rg.ONLINE:
        learned = rg.learn(env, algorithm, seed=0, episodes=20, gamma=1.0)
        assert np.all(np.isfinite(learned.q))
    car = rg.learn(gym.make("MountainCar-v0"), "q-learning", seed=0, episodes=1, gamma=1.0)
    assert np.all(np.isfinite(car.q.theta))
    with pytest.raises(rlcontrol.InvalidInputError, match="gamma"):
        rg.learn(env, "q-learning", gamma=1.0 + 1e-9)
    with pytest.raises(rlcontrol.InvalidInputError, match="gamma"):
        rg.learn(gym.make("MountainCar-v0"), "lspi", gamma=1.0, samples=100)


def test_the_library_accepts_gamma_one_where_episodes_end():
    # A model with terminal states (the cleaning robot) at γ = 1: the TD learners learn it.
    robot = rlcontrol.systems.build("cleaning-robot:gamma=1")
    result = rlcontrol.QLearning(alpha=0.5, exploration=0.5).learn(robot, trials=200, seed=0)
    assert np.all(np.isfinite(result.q)) and result.q[1:5].max() == pytest.approx(5.0)
    # Without one (the forest) γ = 1 is refused, naming why.
    forest = rlcontrol.systems.build("forest").with_gamma(1.0)
    with pytest.raises(rlcontrol.InvalidInputError, match="terminal state"):
        rlcontrol.QLearning().learn(forest, trials=2)


# %% unchanged, bit for bit

#: sha256 of (Q-table, returns, lengths) of `learn(env, "q-learning", seed=3, **settings)`,
#: computed with the package before the callbacks, the budget and the new learners came in
#: (the adapter built its Q-learning agent itself then; the library's
#: `TabularAlgorithm::agent_for` does now).
BEFORE = {
    ("non-slippery", "alpha=0.5"): "8f8b34afbf16cbd6384782230269931d5cdd1d91bf6ca5769d375715525685c5",
    ("non-slippery", "preset"): "add8939ece8bb41ea38bc9a6763777536b57d3caf8c2e33843e242133bd26147",
    ("slippery", "alpha=0.5"): "3695751651bdfe0550eaea4712273e2d07c1becd338bdc7be7432de60a6c4c5e",
    ("slippery", "preset"): "ece53f346163c2c0e4f6adea10334c83013bf71f4bb69f61c7ca398b70b44eee",
}


@pytest.mark.parametrize("lake_kind, settings_kind", sorted(BEFORE))
def test_q_learning_on_frozen_lake_is_what_it_was_before(lake_kind, settings_kind):
    env = gym.make("FrozenLake-v1", **({"is_slippery": False} if lake_kind == "non-slippery" else {}))
    settings = dict(episodes=300, alpha=0.5, random_ties=True) if settings_kind == "alpha=0.5" else dict(episodes=200)
    learned = rg.learn(env, "q-learning", seed=3, **settings)
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(learned.q, dtype=np.float64).tobytes())
    digest.update(np.ascontiguousarray(learned.returns, dtype=np.float64).tobytes())
    digest.update(np.ascontiguousarray(learned.lengths, dtype=np.int64).tobytes())
    assert digest.hexdigest() == BEFORE[(lake_kind, settings_kind)]
    # Observed by a callback, a logger and a progress bar, it is the same run.
    watched = rg.learn(env, "q-learning", seed=3, callback=lambda l, g: None, **settings)
    assert watched.q.tobytes() == learned.q.tobytes()
