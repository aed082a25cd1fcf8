"""rlcontrol.mdptoolbox against pymdptoolbox on the same code: value iteration on the sparse
forest problem with 10⁴ states and policy iteration on the dense one with 2000 states.

A script, not a test: it prints, for each workload and toolbox, the median over the
repetitions of the construction (argument and array checks, the model, value iteration's
iteration bound), of ``run()`` and of both, the ratios pymdptoolbox / rlcontrol, and checks
that both found the same policy and iteration count with values within 1e-10.

Run: .venv/bin/python benchmarks/python/mdptoolbox_dropin.py [--repetitions 3]
     [--vi-states 10000] [--pi-states 2000] [--discount 0.96]
"""

import argparse
import statistics
import time
import warnings

import mdptoolbox.example
import mdptoolbox.mdp
import numpy as np

import rlcontrol.mdptoolbox

TOOLBOXES = {"pymdptoolbox": mdptoolbox, "rlcontrol.mdptoolbox": rlcontrol.mdptoolbox}


def measure(make, repetitions):
    """Median construction, run and total seconds of ``make()`` then ``run()``, and the last
    solved model."""
    built, ran, total = [], [], []
    for _ in range(repetitions):
        start = time.perf_counter()
        model = make()
        middle = time.perf_counter()
        model.run()
        end = time.perf_counter()
        built.append(middle - start)
        ran.append(end - middle)
        total.append(end - start)
    return [statistics.median(t) for t in (built, ran, total)], model


ROW = "{:38s} {:22s} {:>10s} {:>10s} {:>10s} {:>5s}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--vi-states", type=int, default=10_000)
    parser.add_argument("--pi-states", type=int, default=2000)
    parser.add_argument("--discount", type=float, default=0.96)
    args = parser.parse_args()
    gamma = args.discount
    workloads = [
        (
            f"ValueIteration, forest {args.vi_states} sparse",
            mdptoolbox.example.forest(S=args.vi_states, is_sparse=True),
            lambda box, P, R: box.mdp.ValueIteration(P, R, gamma),
        ),
        (
            f"PolicyIteration, forest {args.pi_states} dense",
            mdptoolbox.example.forest(S=args.pi_states),
            lambda box, P, R: box.mdp.PolicyIteration(P, R, gamma),
        ),
    ]
    print(f"discount {gamma}, median of {args.repetitions} repetitions, seconds")
    print(ROW.format("workload", "toolbox", "construct", "run", "total", "iter"))
    for title, (P, R), make in workloads:
        times, models = {}, {}
        for name, box in TOOLBOXES.items():
            with warnings.catch_warnings():
                # pymdptoolbox's checks compare sparse matrices with 0, which SciPy warns about.
                warnings.simplefilter("ignore")
                times[name], models[name] = measure(lambda: make(box, P, R), args.repetitions)
            seconds = [f"{t:.4f}" for t in times[name]]
            print(ROW.format(title, name, *seconds, str(models[name].iter)))
        ratios = [a / b for a, b in zip(times["pymdptoolbox"], times["rlcontrol.mdptoolbox"])]
        print(ROW.format("", "ratio pymdptoolbox/ours", *[f"{r:.1f}x" for r in ratios], ""))
        theirs, ours = models["pymdptoolbox"], models["rlcontrol.mdptoolbox"]
        gap = float(np.max(np.abs(np.subtract(theirs.V, ours.V))))
        same = theirs.policy == ours.policy and theirs.iter == ours.iter and gap <= 1e-10
        verdict = "yes" if same else "NO"
        print(f"{'':38s} same policy and iterations, max |ΔV| = {gap:.1e}: {verdict}")


if __name__ == "__main__":
    main()
