"""Issue #23's targets, each measured before (main at c0e9b44) and after (this tree) in one run.

    python benchmarks/bench_targets.py [--repeat 3] [--ref c0e9b44] [--margin-budget 75000]
        [--before-src DIR] [--only kernel,optimize,positioner,pareto,margin] [--no-bytecode]

The reference tree is exported with ``git archive REF src`` into a temporary folder; every
measurement runs in a subprocess with ``PYTHONPATH`` pointing at one tree, before and after
interleaved (same load), after one untimed warm-up run each (compile, caches; a fresh
export compiles the kernel cold: ``--before-src`` reuses an exported tree and its cache). Wall times
of whole commands (interpreter start included), medians of ``--repeat``. Python's bytecode
cache is warm too, as in an installed package: the runs drop ``PYTHONDONTWRITEBYTECODE``
(set on the development machine, where it made every command compile weldplace's ~90
modules from source, ~0.2 s); ``--no-bytecode`` keeps it. Targets (warm, the 2-core
development machine):

- the kernel with collisions on: ≥ 1.5e7 point evaluations/s on 2 threads, ≤ 1.5× the
  kernel without (curved-panel, 159 points, 50 placements near a feasible one);
- ``weldplace optimize`` default ≤ 4 s; ``weldplace positioner`` default ≤ 10 s;
  ``weldplace pareto`` default ≤ 10 s;
- ``optimize --min-frequency-margin 40`` ≤ 2× the same run without; measured at
  ``--budget`` ``--margin-budget`` (the default method's full 750,000 takes ~386 s before).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

KERNEL = r"""
import json, statistics, time
import numba, numpy as np
from weldplace.cell.cell import Cell
from weldplace.objective import kernel, layout
from weldplace.objective.problem import Problem
from weldplace.robot.model import load_robot
from weldplace.seams.builtin import curved_panel
on = Problem(load_robot(), curved_panel())
off = Problem(load_robot(), curved_panel(), cell=Cell(collision=False))
X = np.array([1.8, 0.0, 0.3, 0.0, 0.0, 0.0]) + np.random.default_rng(0).normal(
    0.0, [0.03, 0.0, 0.03, 3.0, 3.0, 3.0], (50, 6))
out = layout.allocate(50, on.n_points, 50)
numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
s = {"on": [], "off": []}
for rep in range(REPEATS + 1):
    for key, p in (("on", on), ("off", off)):
        t0 = time.perf_counter()
        kernel.evaluate_batch(X, p._input, out)
        if rep:
            s[key].append(time.perf_counter() - t0)
print(json.dumps({k: statistics.median(v) / (50 * on.n_points) for k, v in s.items()}))
"""


def export(ref: str, into: Path) -> Path:
    """``git archive REF src`` of this repository into ``into``; returns its ``src``."""
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", ref, "src"], check=True, capture_output=True
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    return into / "src"


def tree_env(src: Path, bytecode: bool) -> dict:
    """The environment of a run on the tree ``src``: its ``PYTHONPATH``, and with
    ``bytecode`` Python's bytecode cache on (``PYTHONDONTWRITEBYTECODE`` dropped)."""
    env = dict(os.environ, PYTHONPATH=str(src))
    if bytecode:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def run(src: Path, args: list[str], cwd: Path, bytecode: bool) -> float:
    """Wall time [s] of ``python -m weldplace ARGS`` on the tree ``src`` (an ``{out}`` in
    ARGS: a new folder under ``cwd``, as a command that requires ``--out`` needs)."""
    env = tree_env(src, bytecode)
    out = tempfile.mkdtemp(dir=cwd)
    args = [a.replace("{out}", str(Path(out) / "run")) for a in args]
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "weldplace", *args], check=True, env=env, cwd=cwd,
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    return time.perf_counter() - t0


def command_table(budget: int) -> list[tuple[str, str, list[str]]]:
    """(row name, ``--only`` key, weldplace arguments) of the timed commands."""
    b = str(budget)
    return [
        ("optimize default [s]", "optimize", ["optimize", "--json"]),
        ("positioner default [s]", "positioner", ["positioner", "--json"]),
        ("pareto default [s]", "pareto", ["pareto", "--out", "{out}", "--json"]),
        (f"optimize --budget {b} [s]", "margin", ["optimize", "--budget", b, "--json"]),
        (
            f"optimize --budget {b} --min-frequency-margin 40 [s]",
            "margin",
            ["optimize", "--budget", b, "--min-frequency-margin", "40", "--json"],
        ),
    ]


def kernel_ns(src: Path, repeats: int, bytecode: bool) -> dict:
    env = tree_env(src, bytecode)
    code = KERNEL.replace("REPEATS", str(repeats))
    res = subprocess.run([sys.executable, "-c", code], check=True, env=env, capture_output=True)
    return json.loads(res.stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ref", default="c0e9b44", help="the commit measured as 'before'")
    ap.add_argument("--margin-budget", type=int, default=75_000)
    ap.add_argument("--kernel-repeats", type=int, default=200)
    ap.add_argument("--before-src", type=Path, default=None, help="an exported src/ to reuse")
    ap.add_argument("--only", default="kernel,optimize,positioner,pareto,margin")
    ap.add_argument("--no-bytecode", action="store_true", help="keep PYTHONDONTWRITEBYTECODE")
    args = ap.parse_args()
    bytecode = not args.no_bytecode
    only = set(args.only.split(","))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "before").mkdir()
        before = args.before_src or export(args.ref, tmp / "before")
        trees = {"before": before.resolve(), "after": ROOT / "src"}
        work = tmp / "work"
        work.mkdir()
        commands = {
            name: cmd for name, key, cmd in command_table(args.margin_budget) if key in only
        }
        times = {(k, t): [] for k in commands for t in trees}
        kern = {t: [] for t in trees}
        for rep in range(args.repeat + 1):  # rep 0: warm-up (compile, caches), untimed
            for tree, src in trees.items():
                if "kernel" in only:
                    k = kernel_ns(src, args.kernel_repeats if rep else 2, bytecode)
                    if rep:
                        kern[tree].append(k)
                for name, cmd in commands.items():
                    t = run(src, cmd, work, bytecode)
                    if rep:
                        times[(name, tree)].append(t)
        med = {key: statistics.median(v) for key, v in times.items()}
        goals = {
            "optimize default [s]": 4.0,
            "positioner default [s]": 10.0,
            "pareto default [s]": 10.0,
        }
        print(f"load average at the end: {os.getloadavg()[0]:.2f} (1 min), {os.cpu_count()} CPUs")
        cached = "kept as set" if args.no_bytecode else "on (PYTHONDONTWRITEBYTECODE dropped)"
        print(f"Python's bytecode cache: {cached}")
        print(f"{'target':58s} {'before':>10s} {'after':>10s} {'goal':>10s}")
        for name in ("on", "off") if "kernel" in only else ():
            row = {t: statistics.median(k[name] for k in kern[t]) for t in trees}
            rate = {t: 1.0 / row[t] for t in trees}
            print(
                f"{'kernel, collisions ' + name + ', 2 threads [point evals/s]':58s} "
                f"{rate['before']:10.3g} {rate['after']:10.3g} "
                f"{'>= 1.5e7' if name == 'on' else '':>10s}"
            )
        if "kernel" in only:
            ratio = {t: statistics.median(k["on"] / k["off"] for k in kern[t]) for t in trees}
            print(
                f"{'kernel, collisions on / off [x]':58s} {ratio['before']:10.2f} "
                f"{ratio['after']:10.2f} {'<= 1.5':>10s}"
            )
        for name in commands:
            goal = f"<= {goals[name]:g}" if name in goals else ""
            print(
                f"{name:58s} {med[(name, 'before')]:10.2f} {med[(name, 'after')]:10.2f} {goal:>10s}"
            )
        margin = [name for name in commands if "budget" in name]
        if margin:
            r = {t: med[(margin[1], t)] / med[(margin[0], t)] for t in trees}
            print(
                f"{'--min-frequency-margin 40 / without [x]':58s} {r['before']:10.2f} "
                f"{r['after']:10.2f} {'<= 2':>10s}"
            )


if __name__ == "__main__":
    main()
