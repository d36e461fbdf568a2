"""Is the default optimum robust? The share of its tolerance box that is feasible, per seam.

For every built-in and suite seam: the default `optimize` (multistart, seed 0) on the
robust default case (tolerance 2 mm / 0.2°, joint margin 2°), its wall time, then
`objective.robust.sample_box` — 2,000 seeded placements uniform in its tolerance box —
evaluated with the seam resampled at 1 mm (`Seam.resample`: the path the robot moves, LIN
between the searched seam's points; a seam regenerated at 1 mm would be another seam, its
end tangents estimated over a shorter step). The target (issue #22): at least 99 % feasible
on every seam, at most 10 s warm per run. ``--knife`` adds the knife-edge optimum (no
tolerance, no margins) and its share under the same box: the price-of-robustness table of
docs/robustness.md (``--markdown`` prints it as that table).

    python benchmarks/bench_robust.py [--seams a,b] [--knife] [--markdown] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace

import numpy as np

from weldplace.objective.best_known import case_problem
from weldplace.objective.robust import sample_box
from weldplace.seams.builtin import BUILTIN_SEAMS
from weldplace.seams.suite import SUITE
from weldplace.study.run import DEFAULT_METHOD, optimize_placement

#: the seam spacing [m] the box is sampled at
CHECK_SPACING = 0.001
TARGET = 0.99


def one(name: str, robust: bool, check) -> dict:
    """Optimise seam ``name`` (robust or knife-edge case) and sample the optimum's box on
    ``check`` (the robust case at 1 mm)."""
    problem = case_problem(name, robust=robust)
    t0 = time.perf_counter()
    run = optimize_placement(problem, DEFAULT_METHOD, 0, None)
    elapsed = time.perf_counter() - t0
    x = run.result.x
    ev = problem.evaluate(x)
    box = sample_box(check, x)
    S = ev.S[0]
    return {
        "feasible": bool(run.feasible),
        "placement": [float(v) for v in x],
        "S_P": float(ev.S_P[0]),
        "n_points": problem.n_points,
        "mean_S": float(ev.S_P[0]) / problem.n_points,
        "S_min": float(np.nanmin(S)) if np.isfinite(S).any() else None,
        "share_feasible": box["share_feasible"],
        "binding": box["binding"][:3],
        "elapsed_s": elapsed,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seams", default=",".join([*BUILTIN_SEAMS, *SUITE]))
    ap.add_argument("--knife", action="store_true", help="also the knife-edge optimum")
    ap.add_argument("--markdown", action="store_true", help="print the docs table at the end")
    ap.add_argument("--json", default=None, help="write every figure to this file")
    args = ap.parse_args()
    optimize_placement(case_problem("straight", robust=True), DEFAULT_METHOD, 0, 1000)  # warm
    rows, ok_all = {}, True
    print(f"{'seam':14s} {'points':>6s} {'S_P':>9s} {'mean S':>7s} {'feasible':>8s} "
          f"{'box share':>9s} {'time s':>7s}  binding")  # fmt: skip
    for name in args.seams.split(","):
        base = case_problem(name, robust=True)  # the seam as searched, LIN between its points
        check = replace(base, seam=base.seam.resample(CHECK_SPACING))
        row = {"robust": one(name, True, check)}
        if args.knife:
            row["knife"] = one(name, False, check)
        rows[name] = row
        for kind, r in row.items():
            ok = r["share_feasible"] >= TARGET if kind == "robust" else True
            ok_all &= ok
            binding = ", ".join(f"{b['constraint']} {100 * b['share']:.1f}%" for b in r["binding"])
            print(
                f"{name if kind == 'robust' else '  knife edge':14s} {r['n_points']:6d} "
                f"{r['S_P']:9.3f} {r['mean_S']:7.4f} {r['feasible']!s:>8s} "
                f"{100 * r['share_feasible']:8.1f}% {r['elapsed_s']:7.1f}  {binding}",
                flush=True,
            )
    print(f"target >= {100 * TARGET:g} % on every seam: {'met' if ok_all else 'NOT met'}")
    if args.markdown and args.knife:
        print()
        cols = ["S_P", "mean S", "weakest S", "box share"]
        heads = [f"{k} {c}" for c in cols for k in ("knife-edge", "robust")]
        print("| seam | points | " + " | ".join(heads) + " |")
        print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for name, row in rows.items():
            k, r = row["knife"], row["robust"]

            def f(v, d):
                return "–" if v is None else f"{v:.{d}f}"

            print(
                f"| {name} | {r['n_points']} | {f(k['S_P'], 2)} | {f(r['S_P'], 2)} | "
                f"{f(k['mean_S'], 4)} | {f(r['mean_S'], 4)} | {f(k['S_min'], 4)} | "
                f"{f(r['S_min'], 4)} | {100 * k['share_feasible']:.1f} % | "
                f"{100 * r['share_feasible']:.1f} % |"
            )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
