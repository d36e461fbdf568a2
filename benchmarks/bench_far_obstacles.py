"""Far obstacles culled before the kernel (issue #28): the objective with 2,000 small
boxes out of every reach, culled and not, against the cell without them.

    python benchmarks/bench_far_obstacles.py [--placements 2000] [--budget 0]

Case: the default (fsw-heavy, curved-panel, 159 points, cell and collision on) plus
2,000 boxes of 0.2 × 0.3 × 0.4 m on a ring 10-30 m from the robot. Times
`Problem.fitness` on ``--placements`` random placements in the bounds, interleaved, the
median of three: culled (what every command does), the same problem with every obstacle
given to the kernel (before the culling), and without the boxes. ``--budget N`` also
times one multistart optimize of N evaluations each way.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from weldplace.cell.obstacles import Box
from weldplace.objective.spec import ProblemSpec
from weldplace.study.run import optimize_placement


def far_boxes(n: int = 2000, seed: int = 0) -> tuple:
    rng = np.random.default_rng(seed)
    a, r = rng.uniform(0, 2 * np.pi, n), rng.uniform(10.0, 30.0, n)
    return tuple(
        Box(f"box-{i}", (0.2, 0.3, 0.4), (r[i] * np.cos(a[i]), r[i] * np.sin(a[i]), 0.2))
        for i in range(n)
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--placements", type=int, default=2000)
    ap.add_argument("--budget", type=int, default=0)
    args = ap.parse_args()
    culled = ProblemSpec(obstacles=far_boxes()).build()
    full = ProblemSpec(obstacles=far_boxes()).build()
    object.__setattr__(full, "_culled", None)  # every obstacle to the kernel
    bare = ProblemSpec().build()
    cases = {"culled": culled, "not culled": full, "no boxes": bare}
    rng = np.random.default_rng(1)
    lo, hi = bare.bounds.lo, bare.bounds.hi
    P = lo + (hi - lo) * rng.random((args.placements, 6))
    for p in cases.values():
        p.fitness(P[:8])  # compiled / loaded
    times = {k: [] for k in cases}
    for _ in range(3):
        for k, p in cases.items():
            t = time.perf_counter()
            p.fitness(P)
            times[k].append(time.perf_counter() - t)
    kept = len(culled._culled[0].boxes) if culled._culled else len(culled.cell.obstacles)
    print(f"{len(culled.cell.obstacles)} far boxes, {kept} kept after culling")
    for k, ts in times.items():
        med = statistics.median(ts)
        print(f"fitness {args.placements} placements, {k:<11} {med:8.3f} s")
    if args.budget:
        for k, p in cases.items():
            t = time.perf_counter()
            optimize_placement(p, "multistart", 0, args.budget)
            took = time.perf_counter() - t
            print(f"optimize multistart --budget {args.budget}, {k:<11} {took:8.1f} s")


if __name__ == "__main__":
    main()
