#!/usr/bin/env python3
"""rlcontrol's extra-trees against scikit-learn's ExtraTreesRegressor on the same data.

Settings on both sides: mushroom-rl's for fitted Q-iteration on the DC motor, 50 trees,
min_samples_split=5, min_samples_leaf=2, all features tried (max_features=1.0), no bootstrap.

1. Rosenbrock (the function of Ex. 7.1, f(x) = (1 - x1)^2 + 100 ((x2 + 1.5) - x1^2)^2 on
   [-2, 2] x [-1.5, 1.5]): uniform training and held-out samples drawn here, fit and predict
   time and held-out R^2.
2. DC motor: rlcontrol's fitted Q-iteration with mushroom's settings (15000 uniform samples,
   5 actions, 20 iterations) and its greedy return from [-pi, 0] (mushroom: -451.8), also with
   min_samples_leaf=1 (what `rlcontrol fit` grows), and scikit-learn's fitted Q-iteration on the
   same samples, its greedy policy simulated here on the same motor; then the
   Bellman targets r + gamma max_u Q(x', u) of the result on those samples and on 5000 other
   uniform samples, fitted per action by both (held-out R^2, times).

The rlcontrol side runs in the offline benchmark binary (`cargo bench -p rlcontrol --features bench --bench
offline` with RLCONTROL_PEER_DIR set, a release build): the Python package's approximator
dicts have no minimum leaf size and no scalar regression. scikit-learn and numpy are installed
into benchmarks/peers/.venv (or the one RLCONTROL_PEERS_VENV names) on the first run.

3. LSTD-Q (the rlcontrol side only): one policy evaluation of LSPI on the DC motor (15000
   samples, 15 x 9 RBFs x 5 actions) in GFLOP/s against faer's matrix product here.

With --summary PATH the numbers are also written to PATH as JSON (benchmarks/peers/peers.py
reads them).

Usage: python3 benchmarks/peers/extra_trees_sklearn.py [--train N] [--test N] [--seeds S]
       [--fqi-seeds S] [--summary PATH]
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import peer_venv

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
MUSHROOM_RETURN = -451.8


def rosenbrock(x):
    return (1.0 - x[:, 0]) ** 2 + 100.0 * ((x[:, 1] + 1.5) - x[:, 0] ** 2) ** 2


def sklearn_trees(seed: int):
    from sklearn.ensemble import ExtraTreesRegressor

    return ExtraTreesRegressor(
        n_estimators=50,
        min_samples_split=5,
        min_samples_leaf=2,
        max_features=1.0,
        n_jobs=-1,
        random_state=seed,
    )


ACTIONS = (-10.0, -5.0, 0.0, 5.0, 10.0)
GAMMA = 0.95


def motor_step(x, u):
    """rlcontrol's DC motor (the literature's rounded A, B): next state and reward."""
    import numpy as np

    u = np.clip(u, -10.0, 10.0)
    angle = 1.0 * x[..., 0] + 0.0049 * x[..., 1] + 0.0021 * u
    velocity = 0.0 * x[..., 0] + 0.9540 * x[..., 1] + 0.8505 * u
    following = np.stack(
        [np.clip(angle, -np.pi, np.pi), np.clip(velocity, -16.0 * np.pi, 16.0 * np.pi)], axis=-1)
    reward = -(5.0 * x[..., 0] ** 2 + 0.01 * x[..., 1] ** 2 + 0.01 * u ** 2)
    return following, reward


def sklearn_fitted_q(samples, leaf: int, iterations: int = 20, seed: int = 0):
    """Fitted Q-iteration from Q = 0 with one scikit-learn ensemble per action; the greedy
    discounted return from [-pi, 0] over 300 steps and the seconds taken."""
    import numpy as np

    start = time.perf_counter()
    x, u, r, y = samples[:, :2], samples[:, 2].astype(int), samples[:, 3], samples[:, 4:6]
    models = None

    def q_values(points):
        return np.column_stack([m.predict(points) for m in models])

    for _ in range(iterations):
        q = r if models is None else r + GAMMA * q_values(y).max(axis=1)
        models = []
        for a in range(len(ACTIONS)):
            model = sklearn_trees(seed)
            model.set_params(min_samples_leaf=leaf)
            models.append(model.fit(x[u == a], q[u == a]))
    seconds = time.perf_counter() - start
    for model in models:
        model.set_params(n_jobs=1)  # one state at a time
    state, total = np.array([-np.pi, 0.0]), 0.0
    for k in range(300):
        action = ACTIONS[int(np.argmax(q_values(state[None, :])[0]))]
        state, reward = motor_step(state, action)
        total += GAMMA ** k * float(reward)
    return total, seconds


def r2(y, prediction) -> float:
    import numpy as np

    return 1.0 - float(np.sum((y - prediction) ** 2) / np.sum((y - np.mean(y)) ** 2))


def timed(f):
    start = time.perf_counter()
    out = f()
    return out, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--train", type=int, default=3000, help="Rosenbrock training samples")
    parser.add_argument("--test", type=int, default=10000, help="Rosenbrock held-out samples")
    parser.add_argument("--seeds", type=int, default=3, help="scikit-learn random states")
    parser.add_argument("--fqi-seeds", type=int, default=1,
                        help="seeds of the trees (both sides) of the fitted Q-iteration runs")
    parser.add_argument("--summary", help="also write the numbers to this JSON file")
    args = parser.parse_args()
    peer_venv.enter(__file__, ["numpy", "scikit-learn"], "numpy, sklearn")
    import numpy as np
    import sklearn

    rng = np.random.default_rng(2006)
    low, high = np.array([-2.0, -1.5]), np.array([2.0, 1.5])
    x_train = rng.uniform(low, high, size=(args.train, 2))
    x_test = rng.uniform(low, high, size=(args.test, 2))
    y_train, y_test = rosenbrock(x_train), rosenbrock(x_test)

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        for name, x, y in (("train", x_train, y_train), ("test", x_test, y_test)):
            np.savetxt(out / f"rosenbrock_{name}.csv", np.column_stack([x, y]), delimiter=",", fmt="%.17g")
        print("running the rlcontrol side (cargo bench --features bench --bench offline, release build) ...", file=sys.stderr)
        run = subprocess.run(
            ["cargo", "bench", "-q", "-p", "rlcontrol", "--features", "bench", "--bench", "offline"],
            cwd=ROOT,
            env={**os.environ, "RLCONTROL_PEER_DIR": str(out),
                 "RLCONTROL_PEER_FQI_SEEDS": str(args.fqi_seeds)},
            check=True,
            stdout=subprocess.PIPE,
            text=True,
        )
        ours = json.loads([l for l in run.stdout.splitlines() if l.startswith("{")][-1])
        ours_rosenbrock = np.loadtxt(out / "rosenbrock_rlcontrol.csv", ndmin=1)
        motor_train = np.loadtxt(out / "motor_train.csv", delimiter=",")
        motor_test = np.loadtxt(out / "motor_test.csv", delimiter=",")
        ours_motor = np.loadtxt(out / "motor_rlcontrol.csv", ndmin=1)
        motor_samples = np.loadtxt(out / "motor_samples.csv", delimiter=",")

    print(f"scikit-learn {sklearn.__version__}, numpy {np.__version__}; rlcontrol on "
          f"{ours['threads']} threads, scikit-learn n_jobs=-1 ({os.cpu_count()} CPUs)")
    print("settings: 50 trees, min_samples_split=5, min_samples_leaf=2, all features\n")

    def compare(title, ours_r2, ours_fit, ours_predict, fits):
        theirs_r2 = float(np.mean([f[0] for f in fits]))
        theirs_fit = float(np.median([f[1] for f in fits]))
        theirs_predict = float(np.median([f[2] for f in fits]))
        print(title)
        print(f"  held-out R^2   rlcontrol {ours_r2:.6f}   scikit-learn {theirs_r2:.6f} "
              f"(mean of {len(fits)} seeds, {min(f[0] for f in fits):.6f}..{max(f[0] for f in fits):.6f})"
              f"   ratio {ours_r2 / theirs_r2:.4f}")
        print(f"  fit            rlcontrol {ours_fit * 1e3:9.1f} ms   scikit-learn {theirs_fit * 1e3:9.1f} ms"
              f"   scikit-learn / rlcontrol {theirs_fit / ours_fit:.2f}")
        print(f"  predict        rlcontrol {ours_predict * 1e3:9.1f} ms   scikit-learn {theirs_predict * 1e3:9.1f} ms"
              f"   scikit-learn / rlcontrol {theirs_predict / ours_predict:.2f}")
        summary.append({"title": title, "r2": ours_r2, "r2_peer": theirs_r2,
                        "fit_seconds": ours_fit, "fit_seconds_peer": theirs_fit,
                        "predict_seconds": ours_predict, "predict_seconds_peer": theirs_predict})
        return ours_r2 / theirs_r2

    summary = []
    fits = []
    for seed in range(args.seeds):
        model = sklearn_trees(seed)
        _, fit = timed(lambda: model.fit(x_train, y_train))
        prediction, predict = timed(lambda: model.predict(x_test))
        fits.append((r2(y_test, prediction), fit, predict))
    rb = ours["rosenbrock"]
    ratio_rosenbrock = compare(
        f"Rosenbrock, {args.train} training and {args.test} held-out uniform samples",
        r2(y_test, ours_rosenbrock), rb["fit_seconds"], rb["predict_seconds"], fits)
    print(f"  (rlcontrol point-by-point prediction {rb['predict_point_seconds'] * 1e3:.1f} ms)")

    fits = []
    for seed in range(args.seeds):
        prediction = np.zeros(len(motor_test))
        fit = predict = 0.0
        for u in range(5):
            train, test = motor_train[:, 2] == u, motor_test[:, 2] == u
            model = sklearn_trees(seed)
            _, t = timed(lambda: model.fit(motor_train[train, :2], motor_train[train, 3]))
            fit += t
            p, t = timed(lambda: model.predict(motor_test[test, :2]))
            predict += t
            prediction[test] = p
        fits.append((r2(motor_test[:, 3], prediction), fit, predict))
    m = ours["motor"]
    ratio_motor = compare(
        f"DC motor Bellman targets, per action, {len(motor_train)} training and "
        f"{len(motor_test)} held-out samples",
        r2(motor_test[:, 3], ours_motor), m["fit_seconds"], m["predict_seconds"], fits)

    print()
    for fqi in ours["fqi"]:
        print(f"Fitted Q-iteration on the DC motor, 50 trees, min_samples_split=5, min_samples_leaf="
              f"{fqi['min_samples_leaf']}, seed {fqi['seed']}: {fqi['iterations']} iterations ({fqi['termination']}), "
              f"{fqi['seconds']:.2f} s; greedy return from [-pi, 0] over {fqi['steps']} steps "
              f"{fqi['return_from_x0']:.2f} (mushroom {MUSHROOM_RETURN}: "
              f"{'reached' if fqi['return_from_x0'] >= MUSHROOM_RETURN else 'not reached'})")
    following, reward = motor_step(motor_samples[:, :2], np.array(ACTIONS)[motor_samples[:, 2].astype(int)])
    mismatch = max(np.abs(following - motor_samples[:, 4:6]).max(), np.abs(reward - motor_samples[:, 3]).max())
    print(f"(the motor simulated here against rlcontrol's samples: largest difference {mismatch:.1e})")
    for leaf in (2, 1):
        for seed in range(args.fqi_seeds):
            ret, seconds = sklearn_fitted_q(motor_samples, leaf, seed=seed)
            print(f"scikit-learn's fitted Q-iteration, same samples, min_samples_leaf={leaf}, "
                  f"random_state {seed}: {seconds:.2f} s; greedy return from [-pi, 0] {ret:.2f}")
    print(f"R^2 within 1% of scikit-learn's: Rosenbrock {abs(ratio_rosenbrock - 1) <= 0.01}, "
          f"DC motor {abs(ratio_motor - 1) <= 0.01}")
    lstdq = ours["lstdq"]
    print(f"\nLSTD-Q on the DC motor (15000 samples, 675 parameters): setup {lstdq['setup_seconds'] * 1e3:.1f} ms, "
          f"one policy evaluation {lstdq['evaluate_seconds'] * 1e3:.1f} ms = {lstdq['evaluate_gflops']:.1f} GFLOP/s; "
          f"faer's 15000 x 135 product {lstdq['gemm_gflops_1_thread']:.1f} GFLOP/s on 1 thread, "
          f"{lstdq['gemm_gflops_2_threads']:.1f} on 2 (evaluation / 2-thread peak "
          f"{lstdq['evaluate_gflops'] / lstdq['gemm_gflops_2_threads']:.2f})")
    if args.summary:
        Path(args.summary).write_text(json.dumps(
            {"regression": summary, "lstdq": lstdq, "fqi": ours["fqi"]}, indent=1))


if __name__ == "__main__":
    main()
