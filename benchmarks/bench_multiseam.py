"""Does the default optimizer find one placement for a whole part? Share of seeds within
1 % of the best combined S_P known (Σ S_P over the seams, issue #26) and the median wall
time per run, on four parts of 2-4 seams each (docs/multiseam.md).

The parts are case files under ``benchmarks/data/multiseam/`` (their seam CSVs beside
them, every seam at 20 mm spacing), written by ``--write``: a panel's three edges, a
square panel's four edges, a stiffener's two fillets, a girth and a longitudinal seam on
a cylinder. The parts run as their case files say: the robust default (tolerance 2 mm /
0.2°, joint margin 2°, issue #22). Their best knowns are in ``best_known.json`` there (as
`objective.best_known` stores the single seams'; ``case`` says which case): ``--best-known``
runs multistart with 4 × the default budget on seeds 100-102; where there is none yet, or a
benchmark seed beats it, that seed's result becomes the best known (``found_by`` says
which). ``best_known_knife.json`` keeps the knife edge's (no tolerance, no margins: the
default before issue #22). The target (issue #26): within 1 % in at least 95 % of 20
seeds, at most 15 s warm per run.

    python benchmarks/bench_multiseam.py --write          # the case files
    python benchmarks/bench_multiseam.py --best-known     # best_known.json
    python benchmarks/bench_multiseam.py [--seeds 20] [--cases a,b]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from weldplace.case.file import read_case
from weldplace.study.run import DEFAULT_METHOD, optimize_placement

DATA = Path(__file__).parent / "data" / "multiseam"
BEST_KNOWN = DATA / "best_known.json"
#: the best-known search: seeds and the multiple of the method's default budget
BEST_SEEDS, BEST_FACTOR = (100, 101, 102), 4
#: a benchmark seed replaces the best known only if better by more than this, relative
#: (the long search's polish ends within ~1e-6 of the seeds' own: no reason to replace it)
BEAT_TOL = 1e-4
#: the spacing of every seam of the parts [mm]
SPACING_MM = 20.0


def _line(a, b, n):
    return [tuple(a + (b - a) * t) for t in np.linspace(0.0, 1.0, n)]


def _parts() -> dict[str, dict]:
    """name → {"fixture": (6,) mm, "seams": [(label, points (k, 3) mm, normals (k, 3))]}."""
    up = np.array([0.0, 0.0, 1.0])
    A = np.array
    out = {}
    # a flat panel 500 × 300 mm, top at 250 mm: three edges, 20 mm in from the rim
    out["panel3"] = {
        "fixture": (-250, -150, 0, 250, 150, 250),
        "seams": [
            ("front", _line(A([-200, -130, 250]), A([200, -130, 250]), 41), up),
            ("side", _line(A([230, -110, 250]), A([230, 110, 250]), 23), up),
            ("back", _line(A([200, 130, 250]), A([-200, 130, 250]), 41), up),
        ],
    }
    # a square panel 400 × 400 mm, top at 200 mm: all four edges, welded round
    c = [A([-180, -180, 200]), A([180, -180, 200]), A([180, 180, 200]), A([-180, 180, 200])]
    out["panel4"] = {
        "fixture": (-200, -200, 0, 200, 200, 200),
        "seams": [
            (f"edge {k + 1}", _line(c[k] + 0.05 * (c[(k + 1) % 4] - c[k]), c[(k + 1) % 4]
                                    - 0.05 * (c[(k + 1) % 4] - c[k]), 35), up)
            for k in range(4)
        ],
    }  # fmt: skip
    # a stiffener (web 10 mm thick, along x) on a plate at 200 mm: its two fillets, the
    # tool axis bisecting each 90° corner; the second welded back the other way
    s = np.sqrt(0.5)
    out["stiffener"] = {
        "fixture": (-250, -150, 0, 250, 150, 200),
        "seams": [
            ("fillet left", _line(A([-200, -5, 200]), A([200, -5, 200]), 41), A([0, -s, s])),
            ("fillet right", _line(A([200, 5, 200]), A([-200, 5, 200]), 41), A([0, s, s])),
        ],
    }
    # a cylinder r = 150 mm along x, axis 300 mm up: half a girth weld over the top at
    # x = -150 mm, then the longitudinal seam along its top
    t = np.linspace(-np.pi / 2, np.pi / 2, 48)
    girth = np.stack([np.full_like(t, -150), 150 * np.sin(t), 300 + 150 * np.cos(t)], axis=1)
    n_girth = np.stack([np.zeros_like(t), np.sin(t), np.cos(t)], axis=1)
    out["cylinder"] = {
        "fixture": (-300, -150, 0, 300, 150, 450),
        "seams": [
            ("girth", [tuple(p) for p in girth], n_girth),
            ("longitudinal", _line(A([-120, 0, 450]), A([250, 0, 450]), 38), up),
        ],
    }
    return out


def write_cases() -> list[Path]:
    """Each part's seam CSVs and case file under `DATA`."""
    DATA.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, part in _parts().items():
        lines = [f"# {name}: one placement for every seam (benchmarks/bench_multiseam.py)"]
        lines += ["[objective]", 'combine = "sum"', ""]
        for k, (label, pts, normals) in enumerate(part["seams"], start=1):
            pts = np.array(pts, dtype=float)
            nrm = np.broadcast_to(np.asarray(normals, dtype=float), pts.shape)
            csv = DATA / f"{name}-{k}.csv"
            fixture = " ".join(f"{v:g}" for v in part["fixture"])
            rows = [f"{x:.6g},{y:.6g},{z:.6g},{a:.6g},{b:.6g},{c:.6g}"
                    for (x, y, z), (a, b, c) in zip(pts, nrm, strict=True)]  # fmt: skip
            csv.write_text(
                f"# unit: mm\n# fixture: {fixture}\nx,y,z,nx,ny,nz\n" + "\n".join(rows) + "\n"
            )
            lines += ["[[seam]]", f'label = "{label}"', f'name = "{csv.name}"']
            lines += [f"spacing_mm = {SPACING_MM}", ""]
        path = DATA / f"{name}.toml"
        path.write_text("\n".join(lines))
        paths.append(path)
    return paths


def cases(names=None) -> dict[str, Path]:
    found = {p.stem: p for p in sorted(DATA.glob("*.toml"))}
    return {n: found[n] for n in (names or found)}


def best_known() -> None:
    """`BEST_KNOWN`: per part the best of `BEST_SEEDS` at `BEST_FACTOR` × the budget."""
    table = {}
    for name, path in cases().items():
        spec = read_case(path).problem
        problem = spec.build()
        runs = []
        for seed in BEST_SEEDS:
            run = optimize_placement(problem, DEFAULT_METHOD, seed, BEST_FACTOR * 750_000)
            runs.append(run)
        best = max((r for r in runs if r.feasible), key=lambda r: r.S_P)
        how = f"best of seeds {BEST_SEEDS}"
        table[name] = _entry(best, spec, problem, BEST_FACTOR * 750_000, how)
        print(name, table[name]["S_P"], [r.S_P for r in runs], flush=True)
    BEST_KNOWN.write_text(json.dumps(table, indent=2) + "\n")


def _case(spec) -> str:
    """The case a part's best known belongs to, in words: its tolerance and margins."""
    return (
        f"tolerance {spec.tolerance_mm:g} mm / {spec.tolerance_deg:g}°, joint margin "
        f"{spec.joint_margin_deg:g}°, reach margin {spec.reach_margin_mm:g} mm"
    )


def _entry(run, spec, problem, budget: int, how: str) -> dict:
    return {
        "case": _case(spec),
        "S_P": run.S_P,
        "placement": [float(v) for v in run.result.x],
        "method": DEFAULT_METHOD,
        "seed": run.result.seed,
        "budget": budget,
        "n_seams": problem.n_seams,
        "n_points": problem.n_points,
        "found_by": how,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--cases", default=None, help="comma-separated; default: all")
    ap.add_argument("--write", action="store_true", help="write the case files and stop")
    ap.add_argument("--best-known", action="store_true", help="write best_known.json and stop")
    args = ap.parse_args()
    if args.write:
        print("\n".join(map(str, write_cases())))
        return
    if args.best_known:
        best_known()
        return
    table = json.loads(BEST_KNOWN.read_text()) if BEST_KNOWN.is_file() else {}
    print(f"method {DEFAULT_METHOD}, {args.seeds} seeds, default budget, combine sum")
    print(
        f"{'part':10s} {'seams':>5s} {'points':>6s} {'best known':>10s} {'within 1%':>9s} "
        f"{'median gap':>10s} {'worst gap':>9s} {'median s':>8s} {'max s':>6s}"
    )
    ok_all = True
    for name, path in cases(args.cases.split(",") if args.cases else None).items():
        spec = read_case(path).problem
        problem = spec.build()
        optimize_placement(problem, DEFAULT_METHOD, 0, 1000)  # warm: compile and caches
        best = table.get(name, {}).get("S_P", -np.inf)
        values, times, runs = [], [], []
        for seed in range(args.seeds):
            t0 = time.perf_counter()
            run = optimize_placement(problem, DEFAULT_METHOD, seed, None)
            times.append(time.perf_counter() - t0)
            values.append(run.S_P if run.feasible else 0.0)
            runs.append(run)
            print(f"  {name} seed {seed}: S_P {values[-1]:.4f}, {times[-1]:.1f} s", flush=True)
        # no best known yet, or a seed beat it by more than round-off: it becomes the best
        if max(values) > best + BEAT_TOL * abs(best):
            k = int(np.argmax(values))
            print(f"  {name}: seed {k} gives the best known: {values[k]:.4f} (was {best:.4f})")
            best = values[k]
            how = "the best of the benchmark's seeds"
            table[name] = _entry(runs[k], spec, problem, 750_000, how)
            BEST_KNOWN.write_text(json.dumps(table, indent=2) + "\n")
        gaps = 100.0 * (best - np.array(values)) / best
        share = float(np.mean(gaps <= 1.0))
        ok_all &= share >= 0.95 and float(np.median(times)) <= 15.0
        print(
            f"{name:10s} {problem.n_seams:5d} {problem.n_points:6d} {best:10.2f} "
            f"{100 * share:8.0f}% {np.median(gaps):9.3f}% {gaps.max():8.2f}% "
            f"{np.median(times):8.2f} {max(times):6.2f}",
            flush=True,
        )
    print("target met on every part" if ok_all else "TARGET MISSED on at least one part")


if __name__ == "__main__":
    main()
