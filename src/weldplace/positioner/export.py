"""The coordinated weld as files: the points table for OLP coordinated motion and the
data the figures draw (robot chains and placed geometry at chosen points)."""

from __future__ import annotations

import numpy as np

from weldplace.cell.placement import placement_pose
from weldplace.objective.report import placed_geometry
from weldplace.robot.controller import controller_angles, convention

PLACEMENT_COLUMNS = ("wx_mm", "wy_mm", "wz_mm", "wA_deg", "wB_deg", "wC_deg")


def point_columns(k: int) -> list[str]:
    """Columns of the points file for a positioner of ``k`` axes."""
    return [
        "point",
        "s_mm",
        *(f"q{j}_deg" for j in range(1, 7)),
        *(f"qp{j}_deg" for j in range(1, k + 1)),
        "x_mm",
        "y_mm",
        "z_mm",
        *PLACEMENT_COLUMNS,
        "S",
        "S_static",
        "q_convention",
    ]


def point_rows(problem, placements, qp, q, S, S_static) -> list[dict]:
    """One row per seam point: robot joints [°] followed along the seam (in the controller's
    convention where the robot file gives one, ``q_convention``), positioner axes
    [°], TCP in the robot base frame [mm], the workpiece placement at that point [mm, °]
    (``T_w = Trans · Rz(A) · Ry(B) · Rx(C)``), S coordinated and S of the static baseline."""
    seam = problem.seam
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(seam.points, axis=0), axis=1))])
    tcp = np.einsum("nij,nj->ni", placement_pose(placements)[:, :3, :3], seam.points)
    tcp += placements[:, :3]
    shown, named = np.degrees(controller_angles(problem.robot, q)), convention(problem.robot)
    rows = []
    for i in range(seam.n):
        row = {"point": i + 1, "s_mm": 1e3 * s[i]}
        row |= {f"q{j + 1}_deg": float(shown[i, j]) for j in range(6)}
        row |= {f"qp{j + 1}_deg": float(np.degrees(qp[i, j])) for j in range(qp.shape[1])}
        row |= {f"{a}_mm": 1e3 * float(v) for a, v in zip("xyz", tcp[i], strict=True)}
        w = placements[i]
        row |= {c: float(1e3 * v if c.endswith("_mm") else v) for c, v in zip(
            PLACEMENT_COLUMNS, w, strict=True)}  # fmt: skip
        row |= {"S": float(S[i]), "S_static": None if S_static is None else float(S_static[i])}
        row["q_convention"] = named
        rows.append(row)
    return rows


def cell_views(problem, placements, q, picks) -> list[dict]:
    """For each seam point index in ``picks``: the arm (joint origins and TCP, ``(8, 3)``
    [m]), the seam and fixture corners placed as at that point, in the robot base frame."""
    out = []
    for i in picks:
        frames = problem.robot.fkine_all(q[i])
        geo = placed_geometry(problem, placements[i])
        out.append(
            {"point": int(i) + 1, "chain": np.vstack([np.zeros(3), frames[:, :3, 3]]), **geo}
        )
    return out


def pick_points(n: int, count: int = 4) -> list[int]:
    """``count`` seam point indices spread from the first to the last."""
    return sorted({round(float(v)) for v in np.linspace(0, n - 1, min(count, n))})
