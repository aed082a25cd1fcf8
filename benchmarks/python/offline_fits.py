"""Offline fits on 15000 DC-motor samples from Python against the same fits through the CLI,
and the cost of calling a learned policy from Python.

A script, not a test. For fitted Q-iteration with LLR (K = 10) and LSPI with 15 × 9 RBFs
(the literature's Ex. 8.1 and 8.2; 5 voltages), it times in Python the collection of the
samples plus the fit — ``collect_samples`` then ``FittedQIteration().fit``/``Lspi().fit`` —
and runs ``rlcontrol fit`` on a fit file describing the same fit, whose ``fit_seconds``
measures the same two steps inside the binary (the CLI then also evaluates the policy, which
its total wall time includes). It checks that both give the same residuals bit for bit and
prints the medians and the ratio Python / CLI.

Then it times ``policy(states)`` (and ``q(states)``) for 1 and 10⁴ states: of LSPI's policy
(135 normalized RBFs, all of them evaluated per state) and of fuzzy Q-iteration's (pyramidal
BFs, 4 per state), so the fixed cost of a call stands out.

Run: cargo build --release -p rlcontrol-cli
     .venv/bin/python benchmarks/python/offline_fits.py [--repetitions 5] [--cli PATH]
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import tempfile
import time
import timeit

import numpy as np

import rlcontrol

ROOT = pathlib.Path(__file__).resolve().parents[2]

FIT_FILE = """
system = "dc-motor"
actions = [-10, -5, 0, 5, 10]
[algorithm]
kind = "{algorithm}"
[approximator]
{approximator}
[samples]
kind = "uniform"
count = {count}
seed = 1
"""

FITS = [
    ("fitted QI, LLR K = 10", "fitted-q-iteration", 'kind = "llr"\nneighbours = 10',
     rlcontrol.FittedQIteration, {"kind": "llr", "neighbours": 10}),
    ("LSPI, 15 x 9 RBFs", "lspi", 'kind = "rbf"\ncentres = [15, 9]',
     rlcontrol.Lspi, {"kind": "rbf", "centres": [15, 9]}),
]


def python_fit(motor, method, approximator, count):
    start = time.perf_counter()
    samples = rlcontrol.collect_samples(motor, count, seed=1)
    fit = method().fit(samples, approximator=approximator, system=motor)
    return time.perf_counter() - start, fit


def cli_fit(cli, path):
    start = time.perf_counter()
    done = subprocess.run([cli, "fit", str(path), "--json"], capture_output=True, text=True, check=True)
    wall = time.perf_counter() - start
    return wall, json.loads(done.stdout)


def per_call(function, argument, repetitions):
    """The median over 5 rounds of the seconds per call."""
    rounds = [timeit.timeit(lambda: function(argument), number=repetitions) / repetitions for _ in range(5)]
    return statistics.median(rounds)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--samples", type=int, default=15000)
    parser.add_argument("--cli", default=str(ROOT / "target" / "release" / "rlcontrol"))
    args = parser.parse_args()
    motor = rlcontrol.systems.build("dc-motor")
    print(f"{args.samples} DC-motor samples, medians of {args.repetitions} runs (seconds)")
    print(f"{'fit':24s} {'iterations':>10s} {'Python':>8s} {'CLI fit':>8s} {'ratio':>6s} {'CLI wall':>9s}  same residuals")
    lspi = None
    with tempfile.TemporaryDirectory() as directory:
        for title, kind, toml_approximator, method, approximator in FITS:
            path = pathlib.Path(directory) / f"{kind}.toml"
            path.write_text(FIT_FILE.format(algorithm=kind, approximator=toml_approximator, count=args.samples))
            py_times, cli_times, walls = [], [], []
            for _ in range(args.repetitions):
                seconds, fit = python_fit(motor, method, approximator, args.samples)
                py_times.append(seconds)
                wall, report = cli_fit(args.cli, path)
                cli_times.append(report["fit_seconds"])
                walls.append(wall)
            same = np.asarray(fit.residuals).tobytes() == np.asarray(report["residuals"], dtype=float).tobytes()
            py, cli = statistics.median(py_times), statistics.median(cli_times)
            print(
                f"{title:24s} {fit.iterations:>10d} {py:8.3f} {cli:8.3f} {py / cli:6.2f} "
                f"{statistics.median(walls):9.3f}  {'yes' if same else 'NO'}"
            )
            if kind == "lspi":
                lspi = fit
    fuzzy = rlcontrol.FuzzyQIteration().solve(motor)  # 41 x 21 triangular BFs: 4 per state
    low, high = motor.state_bounds
    states = low + (high - low) * np.random.default_rng(0).random((10_000, 2))
    one = states[0]
    print("\nLearned functions called from Python (the overhead of a call is the time of one state")
    print("less the time per state of the batch):")
    for name, function in [
        ("LSPI policy(states), 135 RBFs", lspi.policy),
        ("LSPI q(states), 135 RBFs", lspi.q),
        ("fuzzy QI policy(states), 861 BFs", fuzzy.policy),
    ]:
        single = per_call(function, one, 20_000)
        batch = per_call(function, states, 50)
        per_state = batch / 1e4
        print(
            f"  {name:34s} 1 state: {single * 1e6:5.2f} µs; 10^4 states: {batch * 1e3:6.2f} ms "
            f"({per_state * 1e9:6.1f} ns per state); overhead {(single - per_state) * 1e6:4.2f} µs"
        )

if __name__ == "__main__":
    main()
