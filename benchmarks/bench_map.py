"""Time of a warm workspace stability map (issue #14: 200 × 200 in ≤ 2 s).

    python benchmarks/bench_map.py [--grid N] [--repeats R]

Case: fsw-heavy, feed +x, tilt 0, xy plane at z = 0.7 m, the default grid over the
robot's reach, cell on (floor, keep-out, arm and tool collision). Times
`objective.workspace.workspace_map` (the kernel over every grid cell, reasons, the bench)
after one warm-up call, for the fixed configuration front/up/noflip and for --config auto
(all 8), and separately what ``weldplace map`` adds to write map.json, map.csv and the
figure. Prints medians of this run; the last line is ``map_s: <seconds>`` (fixed
configuration).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numba

from weldplace.objective.spec import ProblemSpec
from weldplace.objective.workspace import workspace_map
from weldplace.results.map import map_doc, map_text
from weldplace.results.map import rows as map_rows


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    n, cells = args.grid, args.grid**2
    print(f"numba threads: {numba.get_num_threads()}; grid {n} x {n} = {cells} cells")
    results = {}
    for config in ("front/up/noflip", "auto"):
        spec = ProblemSpec(configuration=config)
        workspace_map(spec, n=n)  # warm: compile or load the kernel, read the robot
        t = median_time(lambda spec=spec: workspace_map(spec, n=n), args.repeats)
        results[config] = t
        print(
            f"map {config:<16} median of {args.repeats}: {t:.3f} s, "
            f"{cells / t:,.0f} cells/s, {cells * (8 if config == 'auto' else 1) / t:,.0f} "
            "configuration evaluations/s"
        )
    from weldplace.cli.map import _figure_bytes

    m = workspace_map(ProblemSpec(), n=n)
    t_json = median_time(lambda: map_text(map_doc(m)), 3)
    t_csv = median_time(lambda: list(map_rows(m)), 3)
    t_fig = median_time(lambda: _figure_bytes(m, ()), 3)
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "map.json"
        p.write_text(map_text(map_doc(m)))
        size = p.stat().st_size
    print(f"files: map.json text {t_json:.3f} s ({size / 1e3:.0f} kB), csv rows {t_csv:.3f} s,")
    print(f"       figure (PNG + SVG) {t_fig:.3f} s")
    print(f"map_s: {results['front/up/noflip']:.4f}")


if __name__ == "__main__":
    main()
