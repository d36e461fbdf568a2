"""What the check between the seam points costs the kernel (issue #22, docs/model.md §15).

    python benchmarks/bench_between.py [--quick]

Case: fsw-heavy, curved-panel (159 points), front/up/noflip, cell and arm/tool collision
on, batches of 50 placements around the default optimum and around a plain feasible
placement. The kernel alone (`kernel.evaluate_batch`) with the input flag ``between_on``
on and off, and with collisions off too, interleaved in one run (same conditions), with all
threads and with one. Prints point evaluations per second for each, the check's share of
the time and what collisions cost (issue #23: at most 1.5× the kernel without). For a
before/after pair run it on each tree (``PYTHONPATH=<tree>/src``) in one sitting.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numba
import numpy as np

from weldplace.objective import kernel, layout
from weldplace.objective.problem import Problem
from weldplace.robot.model import load_robot
from weldplace.seams.builtin import curved_panel

OPTIMUM = np.array([1.5188279004235787, 0.0, 0.5876349056714718, 6.643494282768472,
                    -40.339069690183685, -23.41014147937166])  # fmt: skip
FEASIBLE = np.array([1.8, 0.0, 0.3, 0.0, 0.0, 0.0])
BATCH = 50


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    args = ap.parse_args()
    repeats = 40 if args.quick else 200
    problem = Problem(load_robot(), curved_panel())
    n = problem.n_points
    rng = np.random.default_rng(0)
    sigma = [0.003, 0.0, 0.003, 0.3, 0.3, 0.3]
    inputs = {
        "on": problem._input,
        "off": problem._input._replace(between_on=False),
        "bare": problem._input._replace(between_on=False, collide_on=False),
    }
    out = layout.allocate(BATCH, n, BATCH)
    print(f"case: {problem.robot.name}, {problem.seam.name} ({n} points), batch {BATCH}")
    for label, centre in (("around the default optimum", OPTIMUM), ("around", FEASIBLE)):
        X = np.ascontiguousarray(centre + rng.normal(0.0, sigma, (BATCH, 6)))
        feas = {}
        for key, inp in inputs.items():
            kernel.evaluate_batch(X, inp, out)  # compile or load
            feas[key] = problem.evaluate(X).feasible.mean() if key == "on" else None
        ok_off = Problem(problem.robot, problem.seam, check_between=False).evaluate(X).feasible
        name = label if centre is OPTIMUM else f"{label} {centre.tolist()}"
        for threads in sorted({numba.get_num_threads(), 1}, reverse=True):
            numba.set_num_threads(threads)
            samples = {key: [] for key in inputs}
            for _ in range(repeats):
                for key, inp in inputs.items():
                    t0 = time.perf_counter()
                    kernel.evaluate_batch(X, inp, out)
                    samples[key].append(time.perf_counter() - t0)
            rate = {k: BATCH * n / statistics.median(v) for k, v in samples.items()}
            cost = 100 * (rate["off"] / rate["on"] - 1)
            print(
                f"{name}, {threads} thread(s): between on {rate['on']:.3g}, off "
                f"{rate['off']:.3g} point evals/s (on costs {cost:+.0f} % more time; "
                f"feasible {100 * feas['on']:.0f} % on, {100 * ok_off.mean():.0f} % off); "
                f"collisions off {rate['bare']:.3g}: collisions cost "
                f"{rate['bare'] / rate['off']:.2f}× without the check between, "
                f"{rate['bare'] / rate['on']:.2f}× with it"
            )
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


if __name__ == "__main__":
    main()
