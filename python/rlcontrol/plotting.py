"""Figures of rlcontrol's results, drawn with matplotlib (an optional dependency:
``pip install "rlcontrol[plot]"``).

The figures are those the command line draws: learning curves with 95% confidence bands
across runs, heat maps of the greedy policy and of ``V(x) = max_u Q(x, u)`` over a 2-D state
box (evaluated on a grid with the learned callables), bars of ``V`` and the policy for finite
MDPs, and trajectories (state components, action and reward against time). Every function
returns a ``matplotlib.figure.Figure``; the results' ``plot()`` methods call them::

    fit = rlcontrol.Lspi().fit(samples, system=motor)
    fig = fit.plot(system=motor)
    fig.savefig("lspi.png")

matplotlib is imported when a figure is drawn, not when ``rlcontrol`` is imported.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple

import numpy as np

__all__ = [
    "finite_values",
    "heat_maps",
    "learning_curves",
    "plot_control",
    "plot_control_curves",
    "plot_curves",
    "plot_fit",
    "plot_learning",
    "plot_trajectory",
]

_LABELS = {
    "q_error": "‖Q − Q*‖∞",
    "wrong_actions": "states with a non-optimal greedy action",
    "return": "discounted return of the trial",
    "steps": "steps of the trial",
}


def _pyplot():
    """matplotlib.pyplot, or an ImportError that says how to install it."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError(
            "rlcontrol.plotting needs matplotlib: pip install \"rlcontrol[plot]\" "
            "(or pip install matplotlib)"
        ) from error
    return plt


def _axes(ax, nrows: int = 1, ncols: int = 1, **figure: Any):
    """A new figure with its axes, or the figure of the given axes."""
    if ax is not None:
        return ax.figure, ax
    plt = _pyplot()
    fig, axes = plt.subplots(nrows, ncols, **figure)
    return fig, axes


def _band(ax, intervals: np.ndarray, label: Optional[str], x: Optional[np.ndarray] = None):
    """The mean curve with its 95% band; ``intervals`` is ``(T, 3)``: mean, lower, upper."""
    intervals = np.asarray(intervals, dtype=float)
    if x is None:
        x = np.arange(1, len(intervals) + 1)
    (line,) = ax.plot(x, intervals[:, 0], label=label)
    ax.fill_between(x, intervals[:, 1], intervals[:, 2], color=line.get_color(), alpha=0.25)
    return line


def _runs_matrix(runs: Any, attribute: Optional[str]) -> np.ndarray:
    """The ``(R, T)`` values of a set of runs: an array, or results with ``attribute``."""
    if isinstance(runs, np.ndarray):
        return np.atleast_2d(runs.astype(float))
    rows = []
    for run in runs:
        if attribute is None:
            raise ValueError("give attribute= (e.g. 'returns') to plot a list of results")
        rows.append(np.asarray(getattr(run, attribute), dtype=float))
    length = min(len(r) for r in rows)
    return np.stack([r[:length] for r in rows])


def learning_curves(
    runs: Any,
    attribute: Optional[str] = None,
    *,
    ax=None,
    label: Optional[str] = None,
    xlabel: str = "trial",
    ylabel: Optional[str] = None,
    reference: Optional[float] = None,
):
    """The mean of a set of runs per trial with its 95% confidence band.

    ``runs`` is an ``(R, T)`` array, or a list of results (``LearningResult``, ``ControlRun``)
    whose ``attribute`` (``'returns'``, ``'greedy_returns'``, ...) is one curve each; the
    curves are cut to the shortest. The band is the library's Student-t interval
    (``rlcontrol.mean_interval``), the one the CLI draws. ``reference`` adds a dashed line.
    """
    from . import mean_interval

    values = _runs_matrix(runs, attribute)
    intervals = mean_interval(values) if len(values) > 1 else np.repeat(values.T, 3, axis=1)
    fig, ax = _axes(ax)
    _band(ax, intervals, label)
    if reference is not None:
        ax.axhline(reference, color="black", linestyle="--", linewidth=1, label="reference")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel or attribute or "")
    if label is not None or reference is not None:
        ax.legend()
    return fig


def plot_curves(curves, metric: str = "q_error", *, ax=None, label: Optional[str] = None):
    """A tabular experiment's (``LearningCurves``) mean of ``metric`` (``q_error``,
    ``wrong_actions``, ``return``, ``steps``) per trial with its 95% band."""
    if metric not in curves.metrics:
        raise ValueError(f"metric {metric!r}; expected one of {', '.join(curves.metrics)}")
    fig, ax = _axes(ax)
    runs = np.asarray(curves.q_error).shape[0]
    _band(ax, curves.intervals[curves.metrics.index(metric)], label or f"mean of {runs} runs")
    ax.set_xlabel("trial")
    ax.set_ylabel(_LABELS.get(metric, metric))
    ax.legend()
    return fig


def finite_values(v: Sequence[float], policy: Sequence[int], *, ax=None, names=None):
    """``V`` of a finite MDP as bars, each labelled with its greedy action index."""
    v = np.asarray(v, dtype=float)
    policy = np.asarray(policy)
    fig, ax = _axes(ax)
    states = np.arange(len(v))
    bars = ax.bar(states, v, color="tab:blue")
    for bar, action in zip(bars, policy):
        ax.annotate(
            f"h={int(action)}",
            (bar.get_x() + bar.get_width() / 2, bar.get_height()),
            ha="center",
            va="bottom",
            fontsize=8,
        )
    ax.set_xticks(states)
    if names is not None:
        ax.set_xticklabels(names, rotation=45, ha="right")
    ax.set_xlabel("state")
    ax.set_ylabel("V(x) = max_u Q(x, u)")
    return fig


def plot_learning(result, *, figsize: Tuple[float, float] = (10, 4)):
    """One tabular run (``LearningResult``): the return of every trial, and ``V`` with the
    greedy action of every state."""
    fig, (curve, bars) = _axes(None, 1, 2, figsize=figsize)
    returns = np.asarray(result.returns)
    curve.plot(np.arange(1, len(returns) + 1), returns)
    curve.set_xlabel("trial")
    curve.set_ylabel("discounted return of the trial")
    finite_values(result.v, result.policy, ax=bars)
    fig.tight_layout()
    return fig


def plot_control(run, *, ax=None):
    """One online run (``ControlRun``): the greedy return from the test state after every
    trial, against the reference return."""
    fig, ax = _axes(ax)
    greedy = np.asarray(run.greedy_returns)
    ax.plot(np.arange(1, len(greedy) + 1), greedy, label="greedy return")
    ax.axhline(run.reference, color="black", linestyle="--", linewidth=1, label="reference")
    ax.set_xlabel("trial")
    ax.set_ylabel("discounted return from the test state")
    ax.legend()
    return fig


def plot_control_curves(curves, *, ax=None):
    """Online runs (``ControlCurves``): the mean greedy return per trial with its 95% band
    and the reference."""
    fig, ax = _axes(ax)
    runs = np.asarray(curves.greedy_returns).shape[0]
    _band(ax, curves.intervals[0], f"mean greedy return of {runs} runs")
    ax.axhline(curves.reference, color="black", linestyle="--", linewidth=1, label="reference")
    ax.set_xlabel("trial")
    ax.set_ylabel("discounted return from the test state")
    ax.legend()
    return fig


def _bounds(system, bounds) -> Tuple[np.ndarray, np.ndarray]:
    if bounds is not None:
        low, high = bounds
        return np.asarray(low, dtype=float), np.asarray(high, dtype=float)
    if system is None:
        raise ValueError("give the system (or bounds=(low, high)) whose state box to draw")
    if hasattr(system, "state_bounds"):
        low, high = system.state_bounds
        return np.asarray(low, dtype=float), np.asarray(high, dtype=float)
    return np.array([0.0]), np.array([float(system.num_states - 1)])


def heat_maps(
    q,
    bounds: Tuple[Sequence[float], Sequence[float]],
    *,
    policy=None,
    resolution: int = 101,
    labels: Tuple[str, str] = ("α (rad)", "α̇ (rad/s)"),
    figsize: Tuple[float, float] = (11, 4.5),
):
    """Heat maps over the 2-D box ``bounds = (low, high)`` on a ``resolution`` ×
    ``resolution`` grid: the greedy policy ``h(x)`` (action values) and ``V(x) = max_u Q(x, u)``
    of the ``QFunction`` ``q``; with ``policy`` (any ``Policy``, e.g. an actor) its actions
    instead of ``q``'s greedy ones. ``q`` may be None when a policy is given."""
    low, high = (np.asarray(b, dtype=float) for b in bounds)
    if low.shape != (2,) or high.shape != (2,):
        raise ValueError("heat maps need a 2-D state box")
    x = np.linspace(low[0], high[0], resolution)
    y = np.linspace(low[1], high[1], resolution)
    grid = np.stack(np.meshgrid(x, y), axis=-1).reshape(-1, 2)
    policy = policy if policy is not None else q.greedy()
    panels = [("greedy policy h(x)", policy(grid), "u")]
    if q is not None:
        panels.append(("V(x) = max_u Q(x, u)", q.values(grid), "V"))
    fig, axes = _axes(None, 1, len(panels), figsize=figsize, squeeze=False)
    for ax, (title, values, unit) in zip(axes[0], panels):
        image = ax.pcolormesh(x, y, values.reshape(resolution, resolution), shading="auto")
        fig.colorbar(image, ax=ax, label=unit)
        ax.set_title(title)
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
    fig.tight_layout()
    return fig


def plot_fit(result, system=None, *, bounds=None, resolution: int = 101, **options):
    """An offline fit (``FitResult``): heat maps of the greedy policy and of ``V`` over the
    2-D state box of ``system`` (or ``bounds``); for a one-dimensional (finite) state set,
    bars of ``V`` at the integer states with their greedy actions."""
    low, high = _bounds(system, bounds)
    if result.q.dimension == 1:
        states = np.arange(int(round(low[0])), int(round(high[0])) + 1, dtype=float)
        return finite_values(result.q.values(states), result.policy.indices(states))
    return heat_maps(result.q, (low, high), resolution=resolution, **options)


def plot_trajectory(trajectory, *, labels: Optional[Sequence[str]] = None, figsize=None):
    """A trajectory (``Trajectory``): each state component, the action and the reward against
    time (seconds when the sampling time is known, else steps), one panel each."""
    states = np.asarray(trajectory.states)
    actions = np.asarray(trajectory.actions)
    rewards = np.asarray(trajectory.rewards)
    dimension = states.shape[1]
    if labels is None:
        labels = ["α (rad)", "α̇ (rad/s)"] if dimension == 2 else [f"x{k}" for k in range(dimension)]
    ts = trajectory.sampling_time
    step = ts if np.isfinite(ts) else 1.0
    time_label = "t (s)" if np.isfinite(ts) else "step"
    panels = dimension + 2
    fig, axes = _axes(None, panels, 1, sharex=True, figsize=figsize or (7, 1.8 * panels))
    t_states = np.arange(len(states)) * step
    t_steps = np.arange(len(actions)) * step
    for k in range(dimension):
        axes[k].plot(t_states, states[:, k])
        axes[k].set_ylabel(labels[k])
    axes[dimension].step(t_steps, actions, where="post")
    axes[dimension].set_ylabel("u")
    axes[dimension + 1].plot(t_steps, rewards)
    axes[dimension + 1].set_ylabel("r")
    axes[-1].set_xlabel(time_label)
    fig.tight_layout()
    return fig
