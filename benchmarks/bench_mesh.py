"""Mesh obstacles in the kernel (issue #25): the signed-distance-grid check of a
20,000-triangle clamp beside the same clamp as a `[[cell.box]]`, per point evaluation and
in a default optimize.

    python benchmarks/bench_mesh.py [--placements 4000] [--budget 0] [--grid-mm MM]

Case: the default (fsw-heavy, curved-panel, 159 points, cell and collision on) plus a
clamp block 0.3 × 0.3 × 0.8 m standing at (1.5, 0.75, 0.4) m in the robot base frame,
beside the workpiece: once as a box obstacle, once as an STL of a box whose faces are
41 × 41 grids (20,172 triangles, written by this script to a temporary folder), and the
default without it. Times `Problem.fitness` on ``--placements`` random placements in the
paper's bounds, interleaved, the median of three, and prints it per point evaluation
(placements × seam points); then one multistart optimize each way (``--budget`` 0: the
method's default budget). The grid (``--grid-mm``, default: the mesh's own rule, 5 mm made
coarser to stay within 8 million points) is built once before the timings (time printed).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

from weldplace.cell.meshes import MeshObstacle
from weldplace.cell.obstacles import Box
from weldplace.objective.spec import ProblemSpec
from weldplace.study.run import optimize_placement

SIZE, CENTRE = (0.3, 0.3, 0.8), (1.5, 0.75, 0.4)


def grid_box(size, n: int = 41) -> trimesh.Trimesh:
    """A closed box of ``size`` [m] centred at 0, each face an ``n × n`` grid of quads
    (12 n² triangles)."""
    h = 0.5 * np.asarray(size, dtype=float)
    u = np.linspace(-1.0, 1.0, n + 1)
    U, V = np.meshgrid(u, u, indexing="ij")
    quads = np.array([[i * (n + 1) + j, (i + 1) * (n + 1) + j, (i + 1) * (n + 1) + j + 1,
                       i * (n + 1) + j + 1] for i in range(n) for j in range(n)])  # fmt: skip
    verts, faces = [], []
    for ax in range(3):
        for side in (-1.0, 1.0):
            p = np.zeros(((n + 1) ** 2, 3))
            a, b = (ax + 1) % 3, (ax + 2) % 3
            p[:, ax], p[:, a], p[:, b] = side, U.ravel(), V.ravel()
            q = quads if side > 0 else quads[:, ::-1]
            base = sum(len(v) for v in verts)
            faces += [q[:, [0, 1, 2]] + base, q[:, [0, 2, 3]] + base]
            verts.append(p * h)
    mesh = trimesh.Trimesh(np.concatenate(verts), np.concatenate(faces), process=True)
    mesh.fix_normals()
    return mesh


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--placements", type=int, default=4000)
    ap.add_argument("--budget", type=int, default=0)
    ap.add_argument("--grid-mm", type=float, default=None, help="default: the mesh's own")
    args = ap.parse_args()
    folder = Path(tempfile.mkdtemp())
    mesh = grid_box(SIZE)
    assert mesh.is_watertight
    stl = folder / "clamp.stl"
    mesh.export(stl)
    xyz = tuple(1e3 * np.asarray(CENTRE))
    clamp = MeshObstacle("clamp.stl", str(stl), xyz_mm=xyz, unit="m", grid_mm=args.grid_mm)
    t = time.perf_counter()
    with_mesh = ProblemSpec(obstacles=(clamp,)).build()
    built = time.perf_counter() - t
    cases = {
        "mesh": with_mesh,
        "box": ProblemSpec(obstacles=(Box("clamp", SIZE, CENTRE),)).build(),
        "none": ProblemSpec().build(),
    }
    grid = clamp.grid(with_mesh.kernel_input.meshes[0, 17])
    print(
        f"clamp mesh: {len(mesh.faces):,} triangles; grid {grid.h * 1e3:g} mm, "
        f"{' × '.join(map(str, grid.values.shape))} points, built in {built:.1f} s "
        f"(problem build included); clearance bound {1e3 * grid.capsule_bound:.1f} mm"
    )
    rng = np.random.default_rng(1)
    lo, hi = with_mesh.bounds.lo, with_mesh.bounds.hi
    P = lo + (hi - lo) * rng.random((args.placements, 6))
    for p in cases.values():
        p.fitness(P[:8])  # compiled / loaded
    times = {k: [] for k in cases}
    for _ in range(3):
        for k, p in cases.items():
            t = time.perf_counter()
            p.fitness(P)
            times[k].append(time.perf_counter() - t)
    n = with_mesh.n_points
    for k, ts in times.items():
        med = statistics.median(ts)
        ns = 1e9 * med / (args.placements * n)
        print(
            f"fitness {args.placements} placements × {n} points, {k:<5} "
            f"{med:7.3f} s  {ns:6.1f} ns/pt"
        )
    for k in ("mesh", "box"):
        extra = statistics.median(times[k]) - statistics.median(times["none"])
        print(f"  {k} check's own cost: {1e9 * extra / (args.placements * n):6.1f} ns/pt")
    runs = {}
    for k in ("mesh", "box"):
        t = time.perf_counter()
        res = optimize_placement(cases[k], "multistart", 0, args.budget or None)
        runs[k] = time.perf_counter() - t
        x = ", ".join(f"{v:.3f}" for v in res.result.x)
        print(
            f"optimize multistart seed 0 budget {args.budget or 'default'}, {k:<4}: "
            f"{runs[k]:6.1f} s, nfev {res.result.nfev}, S_P {res.S_P}, placement [{x}]"
        )
    print(f"optimize time mesh / box: {runs['mesh'] / runs['box']:.2f} (target <= 2)")


if __name__ == "__main__":
    main()
