"""First-run cost of the compiled objective: a cold compile and a warm load.

    python benchmarks/bench_compile.py [--detail]

Each figure comes from a fresh interpreter with its own empty ``NUMBA_CACHE_DIR``, as a
newcomer's first command meets it: import of the objective, then one evaluation of the
default problem (fsw-heavy, curved-panel, cell and collision on), which compiles the kernel
(cold) or loads it from the cache the cold run wrote (warm, median of three). With
``--detail`` the cold run also prints the seconds each numba function took to compile
(inclusive of the functions it compiled inside it), largest first. Prints
``cold_compile_s: <number>`` and ``warm_load_s: <number>`` last.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

CHILD = r"""
import json, sys, time
from collections import defaultdict
t0 = time.perf_counter()
from numba.core import event
times, counts, stack = defaultdict(float), defaultdict(int), []

class Listener(event.Listener):
    def on_start(self, ev):
        stack.append(time.perf_counter())

    def on_end(self, ev):
        f = ev.data["dispatcher"].py_func
        name = f"{f.__module__.removeprefix('weldplace.')}.{f.__qualname__}"
        times[name] += time.perf_counter() - stack.pop()
        counts[name] += 1

event.register("numba:compile", Listener())
import numpy as np
from weldplace.objective.problem import Problem
from weldplace.robot.model import load_robot
from weldplace.seams.builtin import curved_panel
t1 = time.perf_counter()
problem = Problem(load_robot(), curved_panel())
problem.evaluate(np.array([[1.8, 0.0, 0.3, 0.0, 0.0, 0.0]]))
t2 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "first_evaluate_s": t2 - t1,
                  "functions": {k: [times[k], counts[k]] for k in times}}))
"""


def run(cache: str) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    out = subprocess.run(
        [sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--detail", action="store_true", help="seconds per compiled function")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as cache:
        cold = run(cache)
        warm = [run(cache) for _ in range(3)]
    warm_s = statistics.median(w["first_evaluate_s"] for w in warm)
    compiled_warm = sum(c for w in warm for _, c in w["functions"].values())
    print(
        f"cold: import {cold['import_s']:.1f} s, first evaluation {cold['first_evaluate_s']:.1f} s "
        f"({sum(c for _, c in cold['functions'].values())} numba compiles)"
    )
    print(
        f"warm: import {statistics.median(w['import_s'] for w in warm):.2f} s, first "
        f"evaluation {warm_s:.2f} s ({compiled_warm} numba compiles in 3 runs)"
    )
    if args.detail:
        print("seconds  compiles  function (inclusive of what it compiled inside it)")
        for name, (sec, count) in sorted(cold["functions"].items(), key=lambda kv: -kv[1][0]):
            print(f"{sec:7.2f}  {count:8d}  {name}")
    print(f"cold_compile_s: {cold['first_evaluate_s']:.4g}")
    print(f"warm_load_s: {warm_s:.4g}")


if __name__ == "__main__":
    main()
