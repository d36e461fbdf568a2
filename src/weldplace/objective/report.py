"""Per-point report of one evaluated placement: a table in user units, written atomically."""

from __future__ import annotations

import csv
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from weldplace.files import file_mode
from weldplace.objective.problem import Evaluation, Problem

POINT_COLUMNS = (
    "point",
    "s_mm",
    "x_mm",
    "y_mm",
    "z_mm",
    "q1_deg",
    "q2_deg",
    "q3_deg",
    "q4_deg",
    "q5_deg",
    "q6_deg",
    "L_e_N_per_um",
    "L_a2_m",
    "L_a3_m",
    "S",
    "ok",
)


def point_rows(problem: Problem, P: np.ndarray, ev: Evaluation, k: int = 0) -> list[dict]:
    """One row per seam point of placement ``k`` of ``ev``: position in the base frame [mm],
    arc length [mm], joint angles [°], L_e [N/µm], L_a2, L_a3 [m], S, ok."""
    from weldplace.cell.placement import placement_pose

    Tw = placement_pose(np.asarray(P, dtype=float))
    pts = problem.seam.points @ Tw[:3, :3].T + Tw[:3, 3]
    s = np.concatenate(
        [[0.0], np.cumsum(np.linalg.norm(np.diff(problem.seam.points, axis=0), axis=1))]
    )
    rows = []
    for i in range(problem.seam.n):
        q = np.rad2deg(ev.q[k, i])
        row = {"point": i + 1, "s_mm": 1e3 * s[i]}
        row.update({f"{a}_mm": 1e3 * v for a, v in zip("xyz", pts[i], strict=True)})
        row.update({f"q{j + 1}_deg": _num(q[j]) for j in range(6)})
        row.update(
            L_e_N_per_um=_num(ev.L_e[k, i]),
            L_a2_m=_num(ev.L_a2[k, i]),
            L_a3_m=_num(ev.L_a3[k, i]),
            S=_num(ev.S[k, i]),
            ok=bool(ev.point_ok[k, i]),
        )
        rows.append(row)
    return rows


def _num(v: float) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def write_atomic(path: str | Path, write) -> None:
    """Call ``write(fh)`` on a temporary file beside ``path``, then rename it into place,
    so a failure leaves nothing half-written."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
            write(fh)
        os.chmod(tmp, file_mode())  # mkstemp makes 0600; colleagues share results folders
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text_atomic(path: str | Path, text: str) -> None:
    write_atomic(path, lambda fh: fh.write(text))


def write_csv_atomic(path: str | Path, rows: list[dict], columns=POINT_COLUMNS) -> None:
    """Write ``rows`` (dicts) as CSV with ``columns``; empty cells for None."""

    def write(fh):
        w = csv.DictWriter(fh, fieldnames=list(columns))
        w.writeheader()
        for row in rows:
            w.writerow({c: "" if row[c] is None else _fmt(row[c]) for c in columns})

    write_atomic(path, write)


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return f"{v:.9g}"
    return str(v)


def ellipsoid_at(problem: Problem, ev: Evaluation, i: int, k: int = 0) -> dict:
    """Stiffness ellipsoid (Eq. 10–12) at seam point ``i`` of placement ``k`` of ``ev``:
    semi-axes [N/µm] weakest first, their directions (columns), the unit force direction
    in the base frame and L_e [N/µm] along it."""
    from weldplace.robot.kinematics import fkine_all, jacob0_from_frames
    from weldplace.stability.indices import compliance, directional_stiffness, stiffness_ellipsoid

    q = ev.q[k, i]
    if np.any(np.isnan(q)):
        raise ValueError(f"seam point {i + 1} is out of reach: no ellipsoid")
    frames = fkine_all(problem.robot, q)
    C = compliance(jacob0_from_frames(frames), problem.robot.stiffness)
    axes, dirs = stiffness_ellipsoid(C)
    F_b = frames[6, :3, :3] @ problem.force.tool_vector
    return {
        "point": i + 1,
        "axes": axes,
        "directions": dirs,
        "force_dir": F_b / np.linalg.norm(F_b),
        "L_e": float(directional_stiffness(C, F_b)),
        "tcp": frames[6, :3, 3],
    }


def robot_chains(problem: Problem, ev: Evaluation, points, k: int = 0) -> list[np.ndarray]:
    """Joint origins and TCP ``(8, 3)`` [m] of the robot at each seam point in ``points``
    (base origin first), for drawing the arm."""
    from weldplace.robot.kinematics import fkine_all

    out = []
    for i in points:
        q = ev.q[k, i]
        if np.any(np.isnan(q)):
            continue
        frames = fkine_all(problem.robot, q)
        out.append(np.vstack([np.zeros(3), frames[:, :3, 3]]))
    return out


def placed_geometry(problem: Problem, P: np.ndarray) -> dict:
    """Seam points ``(n, 3)`` and fixture box corners ``(8, 3)`` (or None) in the base frame."""
    from weldplace.cell.placement import placement_pose

    T = placement_pose(np.asarray(P, dtype=float))
    out = {"seam": problem.seam.points @ T[:3, :3].T + T[:3, 3], "box": None}
    if problem.seam.fixture is not None:
        lo, hi = problem.seam.fixture
        corners = np.array([[(lo, hi)[(c >> a) & 1][a] for a in range(3)] for c in range(8)])
        out["box"] = corners @ T[:3, :3].T + T[:3, 3]
    return out
