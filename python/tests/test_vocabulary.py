"""One vocabulary: the Python classes and ``rlcontrol.gym`` take their defaults from the
library's presets, as the command line and experiment files do.

- a Q-based learner with no keywords learns on every continuous system (no ``reference=``
  needed) and gives ``rlcontrol learn``'s run bit for bit;
- for every algorithm, the settings a run uses with nothing given are the same from the CLI
  (``--show-settings``), the Python class and ``rlcontrol.gym``.
"""

import gymnasium
import numpy as np
import pytest

import rlcontrol
import rlcontrol.gym

CONTINUOUS = [
    "dc-motor",
    "pendulum",
    "car-on-hill",
    "mountain-car",
    "cart-pole",
    "acrobot",
    "double-integrator",
    "robot-arm",
]


def library_names(view):
    """A settings class's keywords as the library names them (``lambda_`` is ``lambda``)."""
    return {("lambda" if k == "lambda_" else k): v for k, v in view.items()}


@pytest.mark.parametrize("name", CONTINUOUS)
def test_q_learning_with_no_keywords_is_the_cli_run_on_every_system(cli, name):
    system = rlcontrol.systems.build(name)
    run = rlcontrol.QLearning().learn(system, 3, seed=4)
    cli_run = cli("learn", name, "--algorithm", "approx-q-learning", "--trials", "3", "--seed", "4")
    assert run.greedy_returns.tolist() == cli_run["greedy_returns"]
    assert run.reference == cli_run["reference"]
    assert run.settings["algorithm"] == cli_run["algorithm"]
    assert run.settings["approximator"] == cli_run["approximator"]


def test_keywords_given_replace_the_preset_and_only_they():
    motor = rlcontrol.systems.build("dc-motor")
    run = rlcontrol.QLearning(alpha=0.3).learn(motor, 1, seed=0)
    preset = rlcontrol.preset("dc-motor", "approx-q-learning")["algorithm"]
    assert run.settings["algorithm"]["alpha"] == {"kind": "constant", "value": 0.3}
    assert run.settings["algorithm"]["exploration"] == preset["exploration"]
    # replace() adds to what was given; pickling keeps it.
    import pickle

    again = pickle.loads(pickle.dumps(rlcontrol.QLearning(alpha=0.3).replace(initial_q=0.0)))
    assert again.learn(motor, 1, seed=0).settings["algorithm"] == run.settings["algorithm"]


TABULAR = {
    "q-learning": rlcontrol.QLearning,
    "sarsa": rlcontrol.Sarsa,
    "expected-sarsa": rlcontrol.ExpectedSarsa,
    "q-lambda": rlcontrol.QLambda,
    "sarsa-lambda": rlcontrol.SarsaLambda,
    "replay": rlcontrol.ExperienceReplay,
    "dyna-q": rlcontrol.DynaQ,
    "mc-policy-iteration": rlcontrol.McPolicyIteration,
    "optimistic-mc": rlcontrol.OptimisticMc,
}


@pytest.mark.parametrize("kind", sorted(TABULAR))
def test_tabular_defaults_are_one(cli, kind):
    flags = cli("learn", "cleaning-robot", "--algorithm", kind, "--show-settings")["algorithm"]
    python = {"kind": kind, **library_names(TABULAR[kind]().to_dict())}
    assert python == flags
    assert rlcontrol.preset("cleaning-robot", kind)["algorithm"] == flags
    if kind in rlcontrol.gym.ONLINE:
        env = gymnasium.make("FrozenLake-v1", is_slippery=False)
        learned = rlcontrol.gym.learn(env, kind, trials=1)
        assert {"kind": kind, **learned.settings} == flags


ONLINE = {
    "approx-q-learning": rlcontrol.QLearning,
    "approx-sarsa": rlcontrol.Sarsa,
    "approx-q-lambda": rlcontrol.QLambda,
    "approx-sarsa-lambda": rlcontrol.SarsaLambda,
    "approx-replay": rlcontrol.ExperienceReplay,
    "approx-dyna": rlcontrol.ApproxDyna,
    "online-lspi": rlcontrol.OnlineLspi,
    "actor-critic": rlcontrol.ActorCritic,
}


@pytest.mark.parametrize("kind", sorted(ONLINE))
def test_online_defaults_are_one(cli, kind):
    flags = cli("learn", "dc-motor", "--algorithm", kind, "--show-settings")
    motor = rlcontrol.systems.build("dc-motor")
    run = ONLINE[kind]().learn(motor, 1, max_steps=5, reference=0.0)
    for key in ("algorithm", "approximator", "actions", "trials", "evaluation_steps"):
        expected = 1 if key == "trials" else flags[key]
        assert run.settings[key] == expected, key
    assert run.settings["max_steps"] == 5
    tabular = kind.removeprefix("approx-")
    if tabular in rlcontrol.gym.ONLINE:
        # The same learner on any Box-observation environment: the approximate preset.
        env = gymnasium.make("MountainCar-v0")
        learned = rlcontrol.gym.learn(env, tabular, trials=1, max_steps=5)
        assert {"kind": kind, **learned.settings} == flags["algorithm"]


def test_the_preset_of_a_run_is_what_a_file_naming_only_system_and_algorithm_gives(cli, tmp_path):
    for system, kind in [("cart-pole", "approx-sarsa"), ("pendulum", "online-lspi")]:
        path = tmp_path / f"{kind}.toml"
        path.write_text(f'system = "{system}"\n[algorithm]\nkind = "{kind}"\n')
        from_file = cli("run", str(path), "--show-settings")
        assert from_file == rlcontrol.preset(system, kind)


def test_system_presets_reach_every_front_end(cli):
    # The pendulum's faster decay of epsilon and the robot arm's rollout length of
    # cross-entropy policy search are the system's, in the CLI, the files and Python alike.
    pendulum = cli("learn", "pendulum", "--algorithm", "online-lspi", "--show-settings")
    motor = cli("learn", "dc-motor", "--algorithm", "online-lspi", "--show-settings")
    decay = lambda e: e["algorithm"]["exploration"]["epsilon"]["decay"]
    assert (decay(pendulum), decay(motor)) == (0.977, 0.995)
    # The motor's online RBFs are the notes' 15 x 9 grid of Ex. 8.2, as its LSPI fit's.
    assert motor["approximator"]["centres"] == [15, 9]
    assert rlcontrol.preset("dc-motor", "online-lspi")["approximator"]["centres"] == [15, 9]
    # The mountain car's online RBFs are the 15 x 15 grid of the search in docs/algorithms.md.
    car = cli("learn", "mountain-car", "--algorithm", "online-lspi", "--show-settings")
    assert car["approximator"]["centres"] == [15, 15]
    assert rlcontrol.preset("mountain-car", "actor-critic")["approximator"]["centres"] == [15, 15]
    assert pendulum == rlcontrol.preset("pendulum", "online-lspi") | {"runs": 1}
    arm = cli("fit", "robot-arm", "--algorithm", "cross-entropy", "--show-settings")
    assert arm["algorithm"]["steps"] == 300
    assert rlcontrol.preset("robot-arm", "cross-entropy")["algorithm"]["steps"] == 300
    assert rlcontrol.preset("dc-motor", "cross-entropy")["algorithm"].get("steps") is None
    # LSPI on the double integrator: 9 x 9 RBFs and the ridge 1e-6 of the search in
    # docs/algorithms.md; every other system solves without a ridge, as Alg. 8.4 does.
    integrator = cli("fit", "double-integrator", "--algorithm", "lspi", "--show-settings")
    assert integrator["approximator"]["centres"] == [9, 9]
    assert integrator["algorithm"]["ridge"] == 1e-6
    assert integrator == rlcontrol.preset("double-integrator", "lspi")
    assert cli("fit", "dc-motor", "--algorithm", "lspi", "--show-settings")["algorithm"]["ridge"] == 0.0
    given = cli("fit", "double-integrator", "--algorithm", "lspi", "--ridge", "0", "--show-settings")
    assert given["algorithm"]["ridge"] == 0.0


def test_python_lspi_takes_the_systems_ridge_unless_given():
    integrator = rlcontrol.systems.build("double-integrator")
    samples = rlcontrol.collect_samples(integrator, 2000)
    preset = rlcontrol.Lspi(max_iterations=3).fit(samples, system=integrator)
    assert preset.ridge == 1e-6
    assert rlcontrol.Lspi(max_iterations=3, ridge=0.0).fit(samples, system=integrator).ridge == 0.0
    # Without a system (arrays only) the struct's default, 0.
    assert rlcontrol.Lspi(max_iterations=3).fit(samples, gamma=0.9).ridge == 0.0


@pytest.mark.parametrize(
    "kind, cls",
    [("lspi", rlcontrol.Lspi), ("fitted-q-iteration", rlcontrol.FittedQIteration)],
)
def test_fit_defaults_are_one(cli, kind, cls):
    flags = cli("fit", "dc-motor", "--algorithm", kind, "--show-settings")
    assert {"kind": kind, **cls().to_dict()} == flags["algorithm"]
    motor = rlcontrol.systems.build("dc-motor")
    samples = rlcontrol.collect_samples(motor, 3000)
    fitted = cls(max_iterations=1).fit(samples, system=motor)
    # The system's preset basis: 15 × 9 RBFs over 5 actions for LSPI, LLR (no parameters).
    assert flags["approximator"]["kind"] == ("rbf" if kind == "lspi" else "llr")
    assert fitted.parameters == (675 if kind == "lspi" else None)


def test_one_default_seed():
    motor = rlcontrol.systems.build("dc-motor")
    a = rlcontrol.collect_samples(motor, 50)
    b = rlcontrol.collect_samples(motor, 50, seed=0)
    assert np.array_equal(a.states, b.states)
    assert rlcontrol.gym.PRESET["seed"] == 0
