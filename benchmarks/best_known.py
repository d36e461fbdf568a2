"""Best S_P known for every built-in seam and every seam of the suite (default case otherwise).

Long runs of three methods per seam — multistart with 16 restarts, differential evolution
with a large population, IPOP CMA-ES — keep the best; the plain per-pose reference
(`objective.reference`) then re-evaluates it and must agree to 1e-9. Writes
``src/weldplace/objective/data/best_known.json`` (read by studies and by
``benchmarks/bench_default.py``), with the method, seed, settings and budget that found
each value.

    python benchmarks/best_known.py [--seams a,b] [--quick] [--robust] [--docs]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from weldplace.objective.best_known import BEST_KNOWN_FILE, KNIFE_EDGE, ROBUST_FILE, case_problem
from weldplace.objective.reference import reference_evaluate
from weldplace.objective.spec import ProblemSpec
from weldplace.seams.builtin import BUILTIN_SEAMS
from weldplace.seams.suite import SUITE
from weldplace.study.run import optimize_placement

SEARCHES = [  # (method, settings, budget, seeds)
    ("multistart", {"restarts": 16}, 2_000_000, (101, 102, 103)),
    ("de", {"popsize": 50}, 300_000, (101, 102, 103)),
    ("cmaes", {}, 200_000, (101, 102)),
]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seams", default=",".join([*BUILTIN_SEAMS, *SUITE]))
    ap.add_argument("--quick", action="store_true", help="one seed of each, for a smoke test")
    ap.add_argument(
        "--robust",
        action="store_true",
        help="the robust default case (tolerance and margins, issue #22) into "
        "best_known_robust.json; without it the knife edge (no tolerance, no margins)",
    )
    ap.add_argument("--docs", action="store_true", help="only rewrite docs/best-known.md")
    args = ap.parse_args()
    if args.docs:
        write_docs()
        return
    path = Path(ROBUST_FILE if args.robust else BEST_KNOWN_FILE)
    knife = {} if args.robust else KNIFE_EDGE
    flags = "" if args.robust else " --tolerance-position 0 --tolerance-angle 0 --joint-margin 0"
    table = json.loads(path.read_text()) if path.exists() else {}
    for name in args.seams.split(","):
        problem = case_problem(name, robust=args.robust)
        found = []
        t0 = time.perf_counter()
        for method, settings, budget, seeds in SEARCHES:
            for seed in seeds[:1] if args.quick else seeds:
                run = optimize_placement(problem, method, seed, budget, settings)
                if run.feasible:
                    found.append((run.S_P, method, seed, settings, budget, run.result.x))
        S_P, method, seed, settings, budget, x = max(found, key=lambda t: t[0])
        ref = reference_evaluate(problem, x)
        assert ref.feasible and abs(ref.S_P - S_P) <= 1e-9 * S_P, (name, ref.S_P, S_P)
        assert problem.robust_feasible(x)[0], name  # the search's own check, robust or not
        old = table.get(name, {}).get("S_P", -np.inf)
        spread = sorted(round(f[0], 2) for f in found)
        print(
            f"{name:14s} {S_P:10.3f}  by {method} seed {seed}  (runs: {spread}, earlier "
            f"{old:.3f}) {time.perf_counter() - t0:.0f} s",
            flush=True,
        )
        if S_P > old:
            sets = " ".join(f"--set {k}={v}" for k, v in settings.items())
            table[name] = {
                "S_P": S_P,
                "placement": [float(v) for v in x],
                "method": method,
                "seed": seed,
                "settings": settings,
                "budget": budget,
                "reference_S_P": ref.S_P,
                "command": (
                    f"weldplace optimize --seam {name} --method {method} --seed {seed} "
                    f"--budget {budget} {sets}{flags}".strip()
                    if name in BUILTIN_SEAMS
                    else f"python benchmarks/best_known.py --seams {name}"
                    + (" --robust" if args.robust else "")
                    + (" --quick" if args.quick else "")
                ),
                "case": ProblemSpec(seam=name, **knife).to_dict()
                if name in BUILTIN_SEAMS
                else None,
            }
            path.write_text(json.dumps(table, indent=1) + "\n")
    write_docs()


def _rows(table: dict, robust: bool) -> list[str]:
    """The markdown rows of one table: value, placement, who found it, the command."""
    lines = [
        "| seam | points | best S_P | x [m] | z [m] | A [°] | B [°] | C [°] | found by | command |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, e in table.items():
        x = e["placement"]
        sets = "".join(f", {k} = {v}" for k, v in e["settings"].items())
        n = case_problem(name, robust=robust).n_points
        lines.append(
            f"| {name} | {n} | {e['S_P']:.3f} | {x[0]:.4f} | {x[2]:.4f} | {x[3]:.2f} | "
            f"{x[4]:.2f} | {x[5]:.2f} | {e['method']}, seed {e['seed']}, "
            f"{e['budget']:,} evaluations{sets} | `{e['command']}` |"
        )
    return lines


def write_docs() -> None:
    """docs/best-known.md: both tables of best values, placements and how they were found."""
    knife = json.loads(Path(BEST_KNOWN_FILE).read_text())
    robust = json.loads(Path(ROBUST_FILE).read_text()) if Path(ROBUST_FILE).exists() else {}
    lines = [
        "# Best S_P known per seam",
        "",
        "Two cases per seam. **Robust** (the default since issue #22): placement tolerance",
        "2 mm / 0.2° on all six variables, joint margin 2°, the path checked between its seam",
        "points ([model.md §15](model.md), [robustness.md](robustness.md)). **Knife edge**: the",
        "paper's problem with the cell, no tolerance and no margins (`--tolerance-position 0",
        "--tolerance-angle 0 --joint-margin 0`; `KNIFE_EDGE` in `objective/best_known.py`),",
        "checked at the seam points only; with those three options every command reproduces its",
        "values (`tests/objective/test_robust.py` re-evaluates the stored curved-panel optimum,",
        "`tests/optimize/test_seeded.py` keeps the seeded records, built on the bare `Problem`).",
        "",
        "Default case otherwise: robot `fsw-heavy`, the paper's force and bounds, configuration",
        "front/up/noflip, cell constraints on; built-in seams at their default spacing (5 mm),",
        "the suite's (`weldplace.seams.suite`, drawn in `figures/seam-suite.png`) at 10 mm.",
        "Each knife-edge value is the best of long runs of three methods (multistart with 16",
        "restarts and 2,000,000 evaluations, DE with popsize 50 and 300,000, IPOP CMA-ES with",
        "200,000; 3, 3 and 2 seeds); each robust value the best of one seed of each",
        "(`--robust --quick`). All are re-evaluated by the plain per-pose reference to 1e-9.",
        "Produced by `python benchmarks/best_known.py [--robust]`; stored in",
        "`src/weldplace/objective/data/best_known.json` and `best_known_robust.json`, which",
        "studies use as the value to reach and `tests/objective/test_best_known.py` re-checks.",
        "",
        "## Robust (the default case)",
        "",
        *(_rows(robust, True) if robust else ["Not computed yet."]),
        "",
        "## Knife edge",
        "",
        *_rows(knife, False),
    ]
    out = Path(__file__).resolve().parents[1] / "docs" / "best-known.md"
    out.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
