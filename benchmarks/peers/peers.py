#!/usr/bin/env python3
"""rlcontrol against its peers on the same inputs, in one process group, with the ratios.

Workloads (each side timed on the same machine in the same run; a ratio above 1 means
rlcontrol is faster, or for returns and R^2, rlcontrol's value over the peer's):

1. value iteration on pymdptoolbox's sparse ``forest(S=10^4)`` and policy iteration on the
   dense ``forest(S=2000)``: ``rlcontrol.mdptoolbox`` (the drop-in) against pymdptoolbox 4.0b3
   on the same code, with the same policies and iteration counts checked;
2. tabular Q-learning steps per second on an open 100 x 100 gridworld (epsilon = 0.1,
   alpha = 0.1): ``rlcontrol.QLearning`` against mushroom-rl's ``QLearning`` on its
   ``GridWorld`` (the same size, start and goal corners) through its ``Core``;
3. LSPI on the DC motor, 15000 uniform samples, 15 x 9 normalized Gaussian RBFs per action
   (675 parameters): ``rlcontrol.Lspi`` against mushroom-rl's ``LSPI`` with the same features
   (a numpy function of the state) on the same samples; time per policy evaluation, whole fit
   and the greedy return from [-pi, 0];
4. fitted Q-iteration with extra-trees on the DC motor with mushroom-rl's settings (50 trees,
   min_samples_split=5, min_samples_leaf=2, 20 iterations, one forest per action): rlcontrol
   against mushroom-rl's ``FQI`` with scikit-learn's ``ExtraTreesRegressor`` on the same
   samples; time and greedy return from [-pi, 0];
5. extra-trees regression against scikit-learn (held-out R^2 and times) and one LSTD-Q policy
   evaluation in GFLOP/s against faer's matrix product here:
   ``benchmarks/peers/extra_trees_sklearn.py`` (it runs the rlcontrol side in the offline
   benchmark binary, a release build).

At the end it prints issue 25's table (the four ratios rlcontrol time / peer time of value
iteration, policy iteration, LSPI and extra-trees fitted QI, then LSTD-Q's GFLOP/s against
faer's product and the extra-trees regression fit time against scikit-learn's), and the table
of every measure.

The peers and rlcontrol (``pip install`` of this repository, a release build of the extension)
are installed on the first run into a virtual environment of their own,
``benchmarks/peers/.venv`` (or the one ``RLCONTROL_PEERS_VENV`` names). mushroom-rl pulls in
PyTorch: the first run downloads several GB and takes a few minutes. Not part of CI.

Usage: python3 benchmarks/peers/peers.py [--only vi,pi,q-learning,lspi,fqi,trees]
       [--repetitions 3] [--steps 1000000] [--fqi-seeds 3]
"""

import argparse
import os
import statistics
import subprocess
import sys
import time
import warnings
from pathlib import Path

import peer_venv

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
PACKAGES = ["numpy", "scipy", "scikit-learn", "pymdptoolbox==4.0b3", "mushroom-rl"]
WORKLOADS = ("vi", "pi", "q-learning", "lspi", "fqi", "trees")

ACTIONS = (-10.0, -5.0, 0.0, 5.0, 10.0)
GAMMA = 0.95  # the DC motor's discount factor (SPEC)
STEPS = 300  # the greedy return's horizon from [-pi, 0]


def median_time(f, repetitions):
    """The median seconds of ``f()`` over ``repetitions`` calls, and the last result."""
    times, out = [], None
    for _ in range(repetitions):
        start = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


ROWS = []
# The ratios of issue 25's table, rlcontrol's time over the peer's: workload -> (ours, theirs).
ISSUE = {}


def row(workload, measure, ours, theirs, ratio, note=""):
    ROWS.append((workload, measure, ours, theirs, ratio, note))
    print(f"  {measure:<28} rlcontrol {ours:<16} peer {theirs:<16} ratio {ratio:<8} {note}")


# ---------------------------------------------------------------- exact DP (pymdptoolbox)


def exact_dp(which, repetitions):
    import mdptoolbox.example
    import mdptoolbox.mdp
    import numpy as np

    import rlcontrol.mdptoolbox as ours

    if which == "vi":
        states, title = 10_000, "value iteration, forest(S=10^4, is_sparse=True), discount 0.96"
        P, R = mdptoolbox.example.forest(S=states, is_sparse=True)
        make = lambda toolbox: toolbox.mdp.ValueIteration(P, R, 0.96)
    else:
        states, title = 2000, "policy iteration, forest(S=2000), dense, discount 0.96"
        P, R = mdptoolbox.example.forest(S=states)
        make = lambda toolbox: toolbox.mdp.PolicyIteration(P, R, 0.96)
    print(title)

    def solve(toolbox):
        model = make(toolbox)
        model.run()
        return model

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        theirs, theirs_model = median_time(lambda: solve(mdptoolbox), repetitions)
        mine, my_model = median_time(lambda: solve(ours), repetitions)
    same = (tuple(theirs_model.policy) == tuple(my_model.policy)
            and theirs_model.iter == my_model.iter
            and float(np.max(np.abs(np.array(theirs_model.V) - np.array(my_model.V)))) <= 1e-10)
    ISSUE[which] = (mine, theirs)
    row(which, "construct + run", f"{mine:.4f} s", f"{theirs:.4f} s", f"{theirs / mine:.1f}x",
        f"same policy, iterations, V within 1e-10: {same}")


# ---------------------------------------------------------------- Q-learning (mushroom-rl)


def q_learning(steps):
    import numpy as np
    from mushroom_rl.algorithms.value import QLearning
    from mushroom_rl.core import Core
    from mushroom_rl.environments import GridWorld
    from mushroom_rl.policy import EpsGreedy
    from mushroom_rl.utils.parameters import Parameter

    import rlcontrol

    size = 100
    print(f"tabular Q-learning, open {size} x {size} gridworld, epsilon 0.1, alpha 0.1, {steps} steps")
    np.random.seed(1)
    environment = GridWorld(height=size, width=size, goal=(size - 1, size - 1), start=(0, 0))
    policy = EpsGreedy(epsilon=Parameter(0.1))
    agent = QLearning(environment.info, policy, learning_rate=Parameter(0.1))
    core = Core(agent, environment)
    start = time.perf_counter()
    core.learn(n_steps=steps, n_steps_per_fit=1, quiet=True)
    theirs = steps / (time.perf_counter() - start)

    grid = rlcontrol.systems.build(f"gridworld:size={size}")
    learner = rlcontrol.QLearning(alpha=0.1, exploration=0.1)
    trials = max(1, steps // 20_000)
    start = time.perf_counter()
    result = learner.learn(grid, trials=trials, max_steps=20_000, seed=1)
    mine = result.total_steps / (time.perf_counter() - start)
    row("q-learning", "steps per second", f"{mine / 1e6:.2f} M/s", f"{theirs / 1e6:.3f} M/s",
        f"{mine / theirs:.0f}x", f"rlcontrol: {result.total_steps} steps in {trials} trials")


# ---------------------------------------------------------------- DC motor (shared)


def motor_step(x, u):
    """rlcontrol's DC motor (the literature's rounded A, B): next state and reward."""
    import numpy as np

    u = np.clip(u, -10.0, 10.0)
    angle = 1.0 * x[..., 0] + 0.0049 * x[..., 1] + 0.0021 * u
    velocity = 0.9540 * x[..., 1] + 0.8505 * u
    following = np.stack(
        [np.clip(angle, -np.pi, np.pi), np.clip(velocity, -16.0 * np.pi, 16.0 * np.pi)], axis=-1)
    reward = -(5.0 * x[..., 0] ** 2 + 0.01 * x[..., 1] ** 2 + 0.01 * u ** 2)
    return following, reward


def greedy_return(q_values):
    """The discounted return over STEPS steps from [-pi, 0] of the policy argmax q_values(x)."""
    import numpy as np

    state, total = np.array([-np.pi, 0.0]), 0.0
    for k in range(STEPS):
        action = ACTIONS[int(np.argmax(q_values(state)))]
        state, reward = motor_step(state, action)
        total += GAMMA ** k * float(reward)
    return total


def motor_samples(n=15_000):
    import numpy as np

    import rlcontrol

    motor = rlcontrol.systems.build("dc-motor")
    samples = rlcontrol.collect_samples(motor, n, seed=1, actions=list(ACTIONS))
    x, u = np.asarray(samples.states), np.asarray(samples.actions)
    following, reward = motor_step(x, np.array(ACTIONS)[u])
    mismatch = max(float(np.abs(following - np.asarray(samples.next_states)).max()),
                   float(np.abs(reward - np.asarray(samples.rewards)).max()))
    return motor, samples, mismatch


def mushroom_dataset(samples):
    import numpy as np

    x, u, r = np.asarray(samples.states), np.asarray(samples.actions), np.asarray(samples.rewards)
    y, terminal = np.asarray(samples.next_states), np.asarray(samples.terminal)
    return [(x[i], np.array([u[i]]), r[i], y[i], bool(terminal[i]), True) for i in range(len(u))]


def mushroom_info():
    import numpy as np
    from mushroom_rl.core import MDPInfo
    from mushroom_rl.utils.spaces import Box, Discrete

    box = Box(np.array([-np.pi, -16.0 * np.pi]), np.array([np.pi, 16.0 * np.pi]))
    return MDPInfo(box, Discrete(len(ACTIONS)), GAMMA, STEPS)


def rbf_features():
    """rlcontrol's normalized Gaussian RBFs (15 x 9 centres on the state box, widths one grid
    step): phi(x) = the outer product of the normalized 1-D Gaussians, first dimension slowest."""
    import numpy as np

    centres = [np.linspace(-np.pi, np.pi, 15), np.linspace(-16.0 * np.pi, 16.0 * np.pi, 9)]
    widths = [c[1] - c[0] for c in centres]

    def phi(x):
        psi = []
        for d in range(2):
            g = np.exp(-0.5 * ((x[d] - centres[d]) / widths[d]) ** 2)
            psi.append(g / g.sum())
        return np.outer(psi[0], psi[1]).ravel()

    return phi


def lspi(repetitions):
    import numpy as np
    from mushroom_rl.algorithms.value import LSPI
    from mushroom_rl.features import Features
    from mushroom_rl.policy import EpsGreedy
    from mushroom_rl.utils.parameters import Parameter

    import rlcontrol

    motor, samples, mismatch = motor_samples()
    print(f"LSPI, DC motor, {len(samples)} uniform samples, 15 x 9 normalized RBFs x 5 actions "
          f"(motor simulated here vs rlcontrol's samples: {mismatch:.1e})")
    phi = rbf_features()
    features = Features(n_outputs=135, function=phi)
    dataset = mushroom_dataset(samples)

    def theirs_fit():
        agent = LSPI(mushroom_info(), EpsGreedy(Parameter(0.0)),
                     approximator_params=dict(input_shape=(135,), output_shape=(len(ACTIONS),),
                                              n_actions=len(ACTIONS)),
                     epsilon=1e-6, features=features)
        evaluations = [0]
        original = agent.approximator.set_weights

        def counted(w):
            evaluations[0] += 1
            original(w)

        agent.approximator.set_weights = counted
        agent.fit(dataset)
        return agent, evaluations[0]

    theirs, (agent, their_evaluations) = median_time(theirs_fit, repetitions)
    theirs_return = greedy_return(lambda s: agent.approximator.predict(phi(s)[None, :])[0])

    def mine_fit():
        return rlcontrol.Lspi(tolerance=1e-6).fit(
            samples, approximator={"kind": "rbf", "centres": [15, 9]}, system=motor)

    mine, fit = median_time(mine_fit, repetitions)
    mine_return = greedy_return(lambda s: np.asarray(fit.q(s)).ravel())
    ISSUE["lspi"] = (mine, theirs)
    row("lspi", "whole fit", f"{mine:.3f} s", f"{theirs:.3f} s", f"{theirs / mine:.1f}x",
        f"policy evaluations: rlcontrol {fit.iterations}, mushroom {their_evaluations}")
    per_mine, per_theirs = mine / fit.iterations, theirs / their_evaluations
    row("lspi", "per policy evaluation", f"{per_mine * 1e3:.1f} ms", f"{per_theirs * 1e3:.1f} ms",
        f"{per_theirs / per_mine:.1f}x")
    row("lspi", "return from [-pi, 0]", f"{mine_return:.2f}", f"{theirs_return:.2f}",
        f"{theirs_return / mine_return:.4f}", "ratio: peer / rlcontrol (costs, 1 is equal)")


def fqi(seeds):
    import numpy as np
    from mushroom_rl.algorithms.value import FQI
    from mushroom_rl.policy import EpsGreedy
    from mushroom_rl.utils.parameters import Parameter
    from sklearn.ensemble import ExtraTreesRegressor

    import rlcontrol

    motor, samples, _ = motor_samples()
    print(f"fitted Q-iteration with extra-trees, DC motor, {len(samples)} uniform samples, "
          f"50 trees, min_samples_split=5, min_samples_leaf=2, 20 iterations, tree seeds 0-{seeds - 1}")
    dataset = mushroom_dataset(samples)

    def theirs_fit(seed):
        np.random.seed(seed)
        agent = FQI(mushroom_info(), EpsGreedy(Parameter(0.0)), ExtraTreesRegressor,
                    n_iterations=20, quiet=True,
                    approximator_params=dict(input_shape=(2,), n_actions=len(ACTIONS),
                                             n_estimators=50, min_samples_split=5,
                                             min_samples_leaf=2, n_jobs=-1, random_state=seed))
        agent.fit(dataset)
        return agent

    def mine_fit(seed):
        trees = {"kind": "extra-trees", "trees": 50, "min_split": 5, "min_samples_leaf": 2,
                 "seed": seed}
        return rlcontrol.FittedQIteration(max_iterations=20, tolerance=0.0).fit(
            samples, approximator=trees, system=motor)

    mine_times, theirs_times, mine_returns, theirs_returns = [], [], [], []
    for seed in range(seeds):
        seconds, agent = median_time(lambda: theirs_fit(seed), 1)
        theirs_times.append(seconds)
        theirs_returns.append(greedy_return(lambda s: agent.approximator.predict(s[None, :])[0]))
        seconds, fit = median_time(lambda: mine_fit(seed), 1)
        mine_times.append(seconds)
        mine_returns.append(greedy_return(lambda s: np.asarray(fit.q(s)).ravel()))
        print(f"  seed {seed}: rlcontrol {mine_times[-1]:.2f} s, return {mine_returns[-1]:.2f}; "
              f"mushroom-rl {theirs_times[-1]:.2f} s, return {theirs_returns[-1]:.2f}")
    mine, theirs = statistics.median(mine_times), statistics.median(theirs_times)
    ISSUE["fqi"] = (mine, theirs)
    row("fqi", "20 iterations (median)", f"{mine:.2f} s", f"{theirs:.2f} s", f"{theirs / mine:.1f}x")
    low_high = lambda v: f"{min(v):.2f}..{max(v):.2f}"
    mine_median, theirs_median = statistics.median(mine_returns), statistics.median(theirs_returns)
    row("fqi", "return from [-pi, 0] (median)", f"{mine_median:.2f}", f"{theirs_median:.2f}",
        f"{theirs_median / mine_median:.4f}",
        f"peer / rlcontrol (costs, 1 is equal); ranges {low_high(mine_returns)} and {low_high(theirs_returns)}")


def trees():
    import json
    import tempfile

    print("extra-trees regression against scikit-learn, and LSTD-Q against faer's matrix product "
          "(benchmarks/peers/extra_trees_sklearn.py)")
    env = {**os.environ, "RLCONTROL_PEERS_VENV": str(peer_venv.VENV)}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "summary.json"
        subprocess.run([sys.executable, str(HERE / "extra_trees_sklearn.py"), "--summary", str(path)],
                       check=True, env=env)
        summary = json.loads(path.read_text())
    for case in summary["regression"]:
        name = case["title"].split(",")[0]
        ISSUE[f"trees {name}"] = (case["fit_seconds"], case["fit_seconds_peer"])
        row("trees", f"{name} fit (50 trees)", f"{case['fit_seconds'] * 1e3:.1f} ms",
            f"{case['fit_seconds_peer'] * 1e3:.1f} ms",
            f"{case['fit_seconds_peer'] / case['fit_seconds']:.1f}x",
            f"held-out R^2 {case['r2']:.4f} vs {case['r2_peer']:.4f}")
    lstdq = summary["lstdq"]
    ISSUE["gflops"] = (lstdq["evaluate_gflops"], lstdq["gemm_gflops_2_threads"])
    row("lspi", "LSTD-Q evaluation GFLOP/s", f"{lstdq['evaluate_gflops']:.1f}",
        f"faer {lstdq['gemm_gflops_2_threads']:.1f}",
        f"{lstdq['evaluate_gflops'] / lstdq['gemm_gflops_2_threads']:.2f}",
        f"of faer's 15000 x 135 product on 2 threads ({lstdq['gemm_gflops_1_thread']:.1f} on 1); "
        f"setup {lstdq['setup_seconds'] * 1e3:.0f} ms")


def issue_table():
    """Issue 25's table: the four workloads as rlcontrol's time over the peer's (below 1:
    rlcontrol is faster; the issue's targets are 0.1 for fitted QI and 0.02 for LSPI), then the
    two new measures: LSTD-Q's evaluation rate against faer's product and the extra-trees
    regression fit time against scikit-learn's."""
    names = [("vi", "value iteration, forest S = 10^4", "pymdptoolbox"),
             ("pi", "policy iteration, forest S = 2000", "pymdptoolbox"),
             ("lspi", "LSPI, DC motor, 15000 samples x 675 parameters", "mushroom-rl"),
             ("fqi", "fitted QI with extra-trees (50 trees, split 5, leaf 2, 15000 samples, 20 iterations)",
              "mushroom-rl + scikit-learn")]
    print("issue 25's table (ratio: rlcontrol time / peer time)")
    print("| workload | peer | rlcontrol | ratio |")
    print("|---|---|---|---|")
    for key, title, peer in names:
        if key in ISSUE:
            ours, theirs = ISSUE[key]
            print(f"| {title} | {peer} {theirs:.3f} s | {ours:.3f} s | {ours / theirs:.4f} |")
    if "gflops" in ISSUE:
        rate, peak = ISSUE["gflops"]
        print(f"| LSTD-Q policy evaluation (675 parameters) | faer's 15000 x 135 product, 2 threads, "
              f"{peak:.1f} GFLOP/s | {rate:.1f} GFLOP/s | {rate / peak:.2f} of the peak |")
    for key in [k for k in ISSUE if k.startswith("trees ")]:
        ours, theirs = ISSUE[key]
        print(f"| extra-trees regression fit, {key[6:]} (50 trees, split 5, leaf 2) | scikit-learn "
              f"{theirs * 1e3:.1f} ms | {ours * 1e3:.1f} ms | {ours / theirs:.4f} |")
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default=",".join(WORKLOADS),
                        help=f"comma-separated workloads among {', '.join(WORKLOADS)}")
    parser.add_argument("--repetitions", type=int, default=3, help="timed repetitions (median)")
    parser.add_argument("--steps", type=int, default=1_000_000, help="Q-learning steps per side")
    parser.add_argument("--fqi-seeds", type=int, default=3, help="tree seeds of fitted Q-iteration")
    args = parser.parse_args()
    chosen = [w.strip() for w in args.only.split(",") if w.strip()]
    unknown = [w for w in chosen if w not in WORKLOADS]
    if unknown:
        parser.error(f"unknown workload {unknown[0]!r}; choose among {', '.join(WORKLOADS)}")
    peer_venv.enter(__file__, [*PACKAGES, str(ROOT)], "rlcontrol, mdptoolbox, mushroom_rl, sklearn, scipy")
    import mushroom_rl
    import sklearn

    import rlcontrol

    print(f"rlcontrol {getattr(rlcontrol, '__version__', '?')}, mushroom-rl {mushroom_rl.__version__}, "
          f"scikit-learn {sklearn.__version__}; {os.cpu_count()} CPUs\n")
    for workload in chosen:
        if workload in ("vi", "pi"):
            exact_dp(workload, args.repetitions)
        elif workload == "q-learning":
            q_learning(args.steps)
        elif workload == "lspi":
            lspi(args.repetitions)
        elif workload == "fqi":
            fqi(args.fqi_seeds)
        else:
            trees()
        print()
    issue_table()
    print("| workload | measure | rlcontrol | peer | ratio | note |")
    print("|---|---|---|---|---|---|")
    for r in ROWS:
        print("| " + " | ".join(r) + " |")


if __name__ == "__main__":
    main()
