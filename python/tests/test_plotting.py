"""The figures: learning curves with bands, heat maps from the learned callables, bars for
finite MDPs, trajectories; matplotlib is optional and its absence is a clear error."""

import sys

import numpy as np
import pytest

import rlcontrol

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def motor():
    return rlcontrol.systems.build("dc-motor")


@pytest.fixture(scope="module")
def fit(motor):
    samples = rlcontrol.collect_samples(motor, 1000, seed=4)
    return rlcontrol.Lspi(max_iterations=5).fit(samples, approximator={"kind": "rbf", "centres": [7, 5]}, system=motor)


def test_heat_maps_show_the_policy_and_v_on_the_grid(fit, motor):
    fig = fit.plot(system=motor, resolution=21)
    policy_axes, value_axes = fig.axes[0], fig.axes[1]  # the colorbars come after
    low, high = motor.state_bounds
    x, y = np.linspace(low[0], high[0], 21), np.linspace(low[1], high[1], 21)
    grid = np.stack(np.meshgrid(x, y), axis=-1).reshape(-1, 2)
    drawn = policy_axes.collections[0].get_array().reshape(21, 21)
    assert np.array_equal(drawn, fit.policy(grid).reshape(21, 21))
    values = value_axes.collections[0].get_array().reshape(21, 21)
    assert np.array_equal(values, fit.q.values(grid).reshape(21, 21))
    assert set(np.unique(drawn)) <= set(fit.q.action_values)


def test_learning_curves_have_the_librarys_bands(robot):
    curves = rlcontrol.QLearning(alpha=0.5).run_experiment(robot, 20, runs=5, seed=1)
    fig = curves.plot(metric="wrong_actions")
    ax = fig.axes[0]
    mean = ax.lines[0].get_ydata()
    assert np.array_equal(mean, curves.intervals[1, :, 0])
    band = ax.collections[0].get_paths()[0].vertices
    assert np.isclose(band[:, 1].max(), curves.intervals[1, :, 2].max())
    assert np.isclose(band[:, 1].min(), curves.intervals[1, :, 1].min())
    runs = [rlcontrol.QLearning(alpha=0.5).learn(robot, 20, seed=s) for s in range(4)]
    fig = rlcontrol.plotting.learning_curves(runs, "returns", label="Q-learning")
    expected = rlcontrol.mean_interval(np.stack([r.returns for r in runs]))
    assert np.array_equal(fig.axes[0].lines[0].get_ydata(), expected[:, 0])
    with pytest.raises(ValueError, match="metric"):
        curves.plot(metric="regret")


def test_finite_results_are_bars(robot):
    run = rlcontrol.QLearning(alpha=0.5, exploration=0.3).learn(robot, 100, seed=7)
    fig = run.plot()
    bars = [patch.get_height() for patch in fig.axes[1].patches]
    assert np.array_equal(bars, run.v)
    fuzzy = rlcontrol.FuzzyQIteration().solve(robot)
    fig = fuzzy.plot(system=robot)
    assert np.array_equal([p.get_height() for p in fig.axes[0].patches], fuzzy.q.values(np.arange(6.0)))


def test_trajectories_and_online_runs(fit, motor):
    trajectory = fit.rollout(motor)
    fig = trajectory.plot()
    assert len(fig.axes) == 4  # angle, velocity, action, reward
    angle = fig.axes[0].lines[0]
    assert np.array_equal(angle.get_ydata(), trajectory.states[:, 0])
    assert np.isclose(angle.get_xdata()[-1], (len(trajectory.states) - 1) * motor.sampling_time)
    run = rlcontrol.QLearning(alpha=0.2).learn(motor, 3, reference=-10.0, approximator={"kind": "triangular", "centres": [5, 5]})
    fig = run.plot()
    assert np.array_equal(fig.axes[0].lines[0].get_ydata(), run.greedy_returns)
    curves = rlcontrol.QLearning(alpha=0.2).run_experiment(
        motor, 2, runs=2, reference=-10.0, max_steps=20, approximator={"kind": "triangular", "centres": [5, 5]}
    )
    fig = curves.plot()
    assert np.array_equal(fig.axes[0].lines[0].get_ydata(), curves.intervals[0, :, 0])


def test_a_missing_matplotlib_is_a_clear_error(fit, motor, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    with pytest.raises(ImportError, match="pip install"):
        fit.plot(system=motor)
