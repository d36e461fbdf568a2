"""Natural frequencies: throughput of the batched solve, and what the resonance constraint
costs the placement search on the default case.

    python benchmarks/bench_modes.py [--budget 20000] [--margin 40] [--rpm 2200] [--seed 1]

Prints the time per seam point of the mass matrix and of the generalised eigenproblem
(batches of 50 × 159 poses), the frequencies and safe spindle speeds at the default optimum
(best known, curved-panel), and two DE runs of the same seed and budget, without and with
``--min-frequency-margin``: their S_P, the loss in S_P and the run times.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace

import numpy as np

from weldplace.objective.best_known import best_known_table
from weldplace.objective.modes import seam_modes
from weldplace.objective.spec import ProblemSpec
from weldplace.robot.dynamics import mass_matrix
from weldplace.robot.model import load_robot
from weldplace.robot.modes import natural_modes, safe_rpm_bands
from weldplace.study.run import optimize_placement


def per_point_us(fn, q, repeats=5) -> float:
    fn(q)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(q)
        times.append(time.perf_counter() - t0)
    return 1e6 * statistics.median(times) / len(q)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=20000)
    ap.add_argument("--margin", type=float, default=40.0)
    ap.add_argument("--rpm", type=float, default=2200.0)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    robot = load_robot()
    rng = np.random.default_rng(0)
    q = rng.uniform(robot.qlim[:, 0], robot.qlim[:, 1], (50 * 159, 6))
    print(f"mass matrix: {per_point_us(lambda x: mass_matrix(robot, x), q):.1f} µs per pose")
    us = per_point_us(lambda x: natural_modes(robot, x), q)
    print(f"modes (M, then K v = w² M v): {us:.1f} µs per pose")

    best = np.array(best_known_table()["curved-panel"]["placement"])
    sm = seam_modes(ProblemSpec().build(), best)
    for m in range(3):
        lo, hi = np.nanmin(sm.f[:, m]), np.nanmax(sm.f[:, m])
        print(f"f{m + 1} at the default optimum: {lo:.2f}–{hi:.2f} Hz")
    bands = safe_rpm_bands(sm.f, 10.0)
    print("safe rpm (10 % margin, k = 1…5): " + ", ".join(f"{a:.0f}–{b:.0f}" for a, b in bands))

    results = {}
    for label, spec in (
        ("without", ProblemSpec()),
        (
            "with",
            replace(ProblemSpec(), min_frequency_margin_pct=args.margin, spindle_rpm=args.rpm),
        ),
    ):
        problem = spec.build()
        t0 = time.perf_counter()
        run = optimize_placement(problem, "de", args.seed, args.budget, {})
        results[label] = (run.S_P, time.perf_counter() - t0)
        print(
            f"de seed {args.seed} budget {args.budget} {label} margin: S_P = {run.S_P:.4f} "
            f"({results[label][1]:.1f} s)"
        )
    loss = 100.0 * (1.0 - results["with"][0] / results["without"][0])
    print(
        f"cost of --min-frequency-margin {args.margin:g} at {args.rpm:g} rpm: {loss:.2f} % of S_P"
    )


if __name__ == "__main__":
    main()
