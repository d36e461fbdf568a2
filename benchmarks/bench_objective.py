"""Throughput of the S_P objective: compiled batch path vs the plain per-pose reference.

    python benchmarks/bench_objective.py [--quick]

Case: fsw-heavy, curved-panel (159 points), front/up/noflip, cell on (arm and tool
collision included; one line with it off), batches of 50 placements. Prints medians
measured in this one run; the last line is
``point_evals_per_s: <number>`` for the compiled path on a swarm near a feasible optimum.
It also times the kernel alone with and without the deflection rows (SPEC §9), switched
by the kernel input flag ``deflect`` (off: neither computed nor copied out), interleaved
in one run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numba
import numpy as np

from weldplace.cell.cell import Cell
from weldplace.objective import kernel, layout
from weldplace.objective.problem import Problem
from weldplace.objective.reference import reference_evaluate
from weldplace.robot.model import load_robot
from weldplace.seams.builtin import curved_panel

FEASIBLE = np.array([1.8, 0.0, 0.3, 0.0, 0.0, 0.0])  # S_P ≈ 76.9, feasible
BATCH = 50


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def cli_seconds(env: dict) -> float:
    cmd = [
        sys.executable,
        "-m",
        "weldplace",
        "evaluate",
        "--placement",
        "1.8",
        "0",
        "0.3",
        "0",
        "0",
        "0",
        "--json",
    ]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    args = ap.parse_args()
    repeats = 50 if args.quick else 300

    problem = Problem(load_robot(), curved_panel())
    n = problem.n_points
    rng = np.random.default_rng(0)
    swarm = FEASIBLE + rng.normal(0.0, [0.03, 0.0, 0.03, 3.0, 3.0, 3.0], (BATCH, 6))
    lo, hi = problem.bounds.lo, problem.bounds.hi
    uniform = lo + (hi - lo) * rng.random((BATCH, 6))
    problem.evaluate(swarm)  # compile or load the cached kernel

    print(
        f"case: {problem.robot.name}, {problem.seam.name} ({n} points), "
        f"{problem.configuration}, cell on, batch {BATCH} placements"
    )
    rates = {}
    for name, X in (
        ("swarm near a feasible placement", swarm),
        ("uniform in paper bounds", uniform),
    ):
        t = median_time(lambda X=X: problem.evaluate(X), repeats)
        feas = problem.evaluate(X).feasible.mean()
        rates[name] = BATCH * n / t
        print(
            f"fast path, {name}: median {1e3 * t:.3f} ms per batch, "
            f"{rates[name]:.3g} point evals/s ({100 * feas:.0f} % feasible)"
        )

    bare = Problem(load_robot(), curved_panel(), cell=Cell(collision=False))
    bare.evaluate(swarm)
    for name, X in (("swarm", swarm), ("uniform", uniform)):
        on = median_time(lambda X=X: problem.evaluate(X), repeats)
        off = median_time(lambda X=X: bare.evaluate(X), repeats)
        print(
            f"arm/tool collision, {name}: on {BATCH * n / on:.3g}, off {BATCH * n / off:.3g} "
            f"point evals/s (on costs {100 * (on / off - 1):.0f} % more time)"
        )

    # the kernel alone, with and without the deflection rows, interleaved (same
    # conditions), with the arm/tool collision check on (the default) and off
    X = np.ascontiguousarray(swarm)
    out = layout.allocate(BATCH, n, BATCH)
    for label, base in (("collision on", problem._input), ("collision off", bare._input)):
        inputs = {"with": base, "without": base._replace(deflect=False)}
        for inp in inputs.values():
            kernel.evaluate_batch(X, inp, out)  # compile
        # all threads, then one (on a shared machine the parallel figures suffer most)
        for threads in sorted({numba.get_num_threads(), 1}, reverse=True):
            numba.set_num_threads(threads)
            samples = {key: [] for key in inputs}
            for _ in range(repeats):
                for key, inp in inputs.items():
                    t0 = time.perf_counter()
                    kernel.evaluate_batch(X, inp, out)
                    samples[key].append(time.perf_counter() - t0)
            ns = {key: 1e9 * statistics.median(v) / (BATCH * n) for key, v in samples.items()}
            print(
                f"kernel per point evaluation, {label}, {threads} thread(s): {ns['with']:.1f} "
                f"ns with deflection, {ns['without']:.1f} ns without "
                f"({100 * (ns['with'] / ns['without'] - 1):+.1f} %)"
            )
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)

    k = 2 if args.quick else 5
    t_ref = median_time(lambda: [reference_evaluate(problem, P) for P in swarm[:k]], 1) / k
    ref_rate = n / t_ref
    fast = rates["swarm near a feasible placement"]
    print(
        f"reference (per pose, numpy): {1e3 * t_ref:.1f} ms per placement, "
        f"{ref_rate:.3g} point evals/s"
    )
    print(f"ratio fast / reference: {fast / ref_rate:.0f}x")

    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold = cli_seconds(env)
        warm = statistics.median(cli_seconds(env) for _ in range(3))
    print(
        f"weldplace evaluate: cold start {cold:.1f} s (compiles the kernel), "
        f"warm start {warm:.2f} s (cached), interpreter start included"
    )
    print(f"point_evals_per_s: {fast:.4g}")


if __name__ == "__main__":
    main()
