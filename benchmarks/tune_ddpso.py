"""Choose DDPSO's T_s, ΔN and N_min, which the paper does not give, by experiment.

    python benchmarks/tune_ddpso.py [--seeds 10] [--jobs 2]

Grid: T_s ∈ {5, 10, 20, 40} iterations, ΔN ∈ {5, 10, 20} particles, N_min ∈ {10, 20},
with the paper's swarm (N = 50, w = 0.5, c1 = c2 = 0.5) and budget (25,000 evaluations),
on two cases: curved-panel (the default) and the non-planar saddle seam, cell on,
front/up/noflip. Score of a setting: its mean S_P on each case divided by the best S_P
any run of the grid found there, averaged over the two cases. Prints every setting,
best first; the last line names the winner.

Result on this 2-core machine (10 seeds per case, 480 runs in 143 s, 2026-12-14, with the
relative stagnation tolerance 1e-4): winner T_s = 5, ΔN = 20, N_min = 10, score 0.883
(curved-panel mean S_P 492.9, saddle 180.8); T_s = 10 at best 0.833, T_s = 40 at best
0.828. Without the tolerance (any round-off gain counted as progress) the best setting
scored 0.858 with curved-panel mean 428.6.
"""

from __future__ import annotations

import argparse
import itertools
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from weldplace.objective.spec import ProblemSpec
from weldplace.study.study import _run_task, _worker_init, run_seed

CASES = {"curved-panel": ProblemSpec(), "saddle": ProblemSpec(seam="saddle")}
GRID = [
    {"T_s": t, "delta_n": d, "n_min": m}
    for t, d, m in itertools.product((5, 10, 20, 40), (5, 10, 20), (10, 20))
]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    tasks = [(case, i, s) for case in CASES for i in range(len(GRID)) for s in range(args.seeds)]
    t0 = time.perf_counter()
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(args.jobs, mp_context=ctx, initializer=_worker_init) as pool:
        futures = [
            pool.submit(
                _run_task, CASES[c].to_dict(), "ddpso", run_seed(0, "ddpso", s), 25_000, GRID[i]
            )
            for c, i, s in tasks
        ]
        values = [f.result()["S_P"] or 0.0 for f in futures]
    sp = {c: np.zeros((len(GRID), args.seeds)) for c in CASES}
    for (c, i, s), v in zip(tasks, values, strict=True):
        sp[c][i, s] = v
    best = {c: sp[c].max() for c in CASES}
    score = np.mean([sp[c].mean(axis=1) / best[c] for c in CASES], axis=0)
    order = np.argsort(-score)
    print(
        f"{len(tasks)} runs in {time.perf_counter() - t0:.0f} s; best S_P found: "
        + ", ".join(f"{c} {best[c]:.2f}" for c in CASES)
    )
    print(
        f"{'T_s':>4}{'ΔN':>4}{'N_min':>6}{'score':>8}"
        + "".join(f"{c + ' mean':>20}{'std':>8}" for c in CASES)
    )
    for i in order:
        g = GRID[i]
        row = f"{g['T_s']:>4}{g['delta_n']:>4}{g['n_min']:>6}{score[i]:>8.4f}"
        for c in CASES:
            row += f"{sp[c][i].mean():>20.2f}{sp[c][i].std(ddof=1):>8.2f}"
        print(row)
    w = GRID[order[0]]
    print(f"winner: T_s={w['T_s']} delta_n={w['delta_n']} n_min={w['n_min']}")


if __name__ == "__main__":
    main()
