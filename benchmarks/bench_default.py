"""Does the default optimizer find the optimum on every seam? Share of seeds within 1 % of
the best S_P known, the median gap and the median wall time per run, per seam.

Seams: the built-in ones (default case) and the suite of `weldplace.seams.suite`; best
values from `objective.best_known` (``benchmarks/best_known.py``). The robust default case
(tolerance 2 mm / 0.2°, margins: issue #22) against its own best knowns, or with
``--knife`` the knife edge (no tolerance, no margins) against those. The target (issues
#9, #22): within 1 % in at least 95 % of 20 seeds on every seam, at most 10 s warm per run.

    python benchmarks/bench_default.py [--seeds 20] [--method multistart] [--seams a,b] [--knife]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from weldplace.objective.best_known import best_known_table, case_problem, robust_best_known_table
from weldplace.study.run import DEFAULT_METHOD, optimize_placement


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--method", default=DEFAULT_METHOD)
    ap.add_argument("--budget", type=int, default=None, help="default: the method's own")
    ap.add_argument("--seams", default=None, help="comma-separated; default: all with a best known")
    ap.add_argument("--knife", action="store_true", help="the knife-edge case (no tolerance)")
    args = ap.parse_args()
    table = best_known_table() if args.knife else robust_best_known_table()
    names = args.seams.split(",") if args.seams else list(table)
    case = "knife edge" if args.knife else "robust default (2 mm / 0.2°, joint margin 2°)"
    print(f"method {args.method}, {args.seeds} seeds, budget {args.budget or 'default'}, {case}")
    print(
        f"{'seam':14s} {'points':>6s} {'best known':>10s} {'within 1%':>9s} {'median gap':>10s} "
        f"{'worst gap':>9s} {'median s':>8s} {'max s':>6s} {'agree':>6s}"
    )
    ok_all = True
    for name in names:
        problem = case_problem(name, robust=not args.knife)
        optimize_placement(problem, args.method, 0, 1000)  # warm: compile and caches
        best = table[name]["S_P"]
        gaps, times, agree = [], [], []
        for seed in range(args.seeds):
            t0 = time.perf_counter()
            run = optimize_placement(problem, args.method, seed, args.budget)
            times.append(time.perf_counter() - t0)
            gaps.append(100.0 * (best - (run.S_P if run.feasible else 0.0)) / best)
            if run.agreement:
                agree.append(run.agreement["agreeing"])
        gaps = np.array(gaps)
        share = float(np.mean(gaps <= 1.0))
        ok_all &= share >= 0.95 and float(np.median(times)) <= 10.0
        print(
            f"{name:14s} {problem.n_points:6d} {best:10.2f} {100 * share:8.0f}% "
            f"{np.median(gaps):9.3f}% {gaps.max():8.2f}% {np.median(times):8.2f} "
            f"{max(times):6.2f} {np.median(agree) if agree else float('nan'):6.1f}",
            flush=True,
        )
    print("target met on every seam" if ok_all else "TARGET MISSED on at least one seam")


if __name__ == "__main__":
    main()
