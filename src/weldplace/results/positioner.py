"""The folder of ``weldplace positioner --out``: ``points.csv`` (`positioner.export`
columns: robot joints, positioner axes, TCP, workpiece placement and S per seam point) and
``positioner.json`` (base, T_base, mount, settings, seed, version, the static and
coordinated summaries, the case). Figures (``figures/``) are the report layer's.

Read back, the points file is checked against the case: its joints must put the tool on
the seam point its workpiece placement places (`TCP_TOL`), and its S must be the S of
those joints under the case's welding force (`S_RTOL`).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from weldplace.cell.placement import check_placement, placement_pose
from weldplace.errors import InputError, StudyError
from weldplace.files import dump_json, load_json, read_text
from weldplace.io import write_csv_atomic, write_text_atomic
from weldplace.objective.part import PartProblem
from weldplace.objective.spec import ProblemSpec
from weldplace.positioner.export import PLACEMENT_COLUMNS, point_columns, point_rows
from weldplace.positioner.model import Positioner
from weldplace.results.common import build_problem, case_fields, record_spec
from weldplace.robot.controller import convention_doc, model_angles
from weldplace.robot.ik import CONFIGURATIONS
from weldplace.stability.indices import pose_indices
from weldplace.version import __version__

RESULT_FILE = "positioner.json"
POINTS_FILE = "points.csv"
FIGURES_DIR = "figures"
HINT = "rerun the weldplace positioner command that wrote the folder"
#: text columns of the points file (every other column is a number)
TEXT_COLUMNS = ("q_convention",)
KEYS = ("base", "mount", "T_base", "static", "coordinated", "settings", "problem", "version")
#: the drawn TCP may lie this far from the seam point it welds [m] (the points file's
#: angles carry 9 significant digits)
TCP_TOL = 1e-4
#: the points file's S may differ from S recomputed from its joints by this much,
#: relative (9 significant digits of angles and of S give ~1e-8)
S_RTOL = 1e-5


def _gain(new, old) -> float | None:
    if new is None or old is None or old == 0:
        return None
    return 100.0 * (new - old) / old


def weld_summary(weld_problem, link, coord, static) -> dict:
    """One seam's weld on the positioner: ``configuration``, ``static``, ``coordinated``,
    ``gain_pct`` and ``grid`` (of `positioner_record`, and of each seam of a part's)."""
    pos = link.positioner
    return {
        "configuration": weld_problem.configuration,
        "static": _static_summary(static),
        "coordinated": {
            "S_P": coord.S_P,
            "S_min": coord.S_min,
            "q_p_deg_range": [
                [float(np.degrees(coord.qp[:, j].min())), float(np.degrees(coord.qp[:, j].max()))]
                for j in range(pos.n_axes)
            ],
        },
        "gain_pct": {
            "S_P": _gain(coord.S_P, static.S_P),
            "S_min": _gain(coord.S_min, static.S_min),
        },
        "grid": {
            "shape": list(coord.grid_shape),
            "step_deg": coord.grid_step_deg,
            "states": int(np.prod(coord.grid_shape)),
            "distinct_states": coord.distinct_states,
            "kernel_evals": coord.timings["kernel_evals"],
            "window_fallbacks": coord.fallback,
            "S_P_grid": coord.grid_S_P,
            "refine_rounds": coord.refine_rounds,
        },
    }


def positioner_record(
    spec: ProblemSpec,
    problem,
    weld_problem,
    link,
    coord,
    static,
    settings: dict,
    seed: int,
    elapsed_s: float,
    out: Path | None,
) -> dict:
    """What ``positioner.json`` holds and ``positioner --json`` prints, from the linkage
    (`positioner.weld.Linkage`), the coordinated weld and the static baseline
    (`positioner.static.Static`). ``settings``: the command's (positioner, feed rate …)."""
    pos = link.positioner
    return {
        "base": list(static.base),
        "T_base": link.T_base.tolist(),
        "mount": link.mount.tolist(),
        "positioner": pos.name,
        **weld_summary(weld_problem, link, coord, static),
        "n_points": problem.n_points,
        **problem.collision_record(),  # issue #22: say when a check is off
        "elapsed_s": elapsed_s,
        "points_file": None if out is None else str(Path(out) / POINTS_FILE),
        "seed": seed,
        "settings": {"positioner": pos.to_dict(), **settings},
        **case_fields(spec),
        "version": __version__,
        "angle_convention": convention_doc(problem.robot),  # of points.csv
        "timings": coord.timings | {"static_s": static.elapsed_s},
    }


def _static_summary(static) -> dict | None:
    if static is None:
        return None
    return {
        "S_P": static.S_P,
        "S_min": static.S_min,
        "q_p_deg": np.degrees(static.qp).tolist(),
        "placement": static.placement.tolist(),
        "feasible": static.feasible,
    }


def _part_static(pw) -> dict | None:
    """The base search of a part (one held pose for every seam): `_static_summary` with
    ``S_P`` the seams' Σ S_P, and ``combine`` and ``value`` (what the search maximised:
    Σ S_P, or the weakest seam's mean S)."""
    out = _static_summary(pw.part_static)
    if out is not None:
        ev = pw.part_static.evaluation
        out |= {"combine": pw.part.combine, "value": out["S_P"]}
        out["S_P"] = float(ev.S_P_sum[0]) if out["feasible"] else None
    return out


def part_positioner_record(
    spec: ProblemSpec,
    pw,
    settings: dict,
    seed: int,
    elapsed_s: float,
    out: Path | None,
) -> dict:
    """`positioner_record` of a part (`positioner.part.PartWeld`): the same keys over all
    seams (``static``: each seam held still at its own axes, Σ S_P and the least S;
    ``coordinated`` likewise; ``configuration`` each seam's, comma-separated), and
    ``n_seams``, ``seams`` (per seam its label, seam, points and its `weld_summary`: what
    the single-seam command prints for that seam at this base), ``transitions`` (the
    positioner's moves between seams) and ``part_static`` (the base search: one held pose
    for every seam; None where the base was given)."""
    part = pw.part
    seams = []
    for label, sw in zip(part.labels, pw.seams, strict=True):
        seams.append(
            {
                "label": label,
                "seam": sw.problem.seam.name,
                "n_points": sw.problem.n_points,
                **weld_summary(sw.weld_problem, sw.link, sw.coord, sw.static),
                "timings": sw.coord.timings | {"static_s": sw.static.elapsed_s},
            }
        )
    link = pw.seams[0].link
    pos = link.positioner
    st = [s["static"] for s in seams]
    held = all(s["feasible"] for s in st)
    static_SP = sum(s["S_P"] for s in st) if held else None
    static_min = min(s["S_min"] for s in st) if held else None
    co_SP = sum(s["coordinated"]["S_P"] for s in seams)
    co_min = min(s["coordinated"]["S_min"] for s in seams)
    ranges = np.array([s["coordinated"]["q_p_deg_range"] for s in seams])  # (seams, k, 2)
    timings = {
        key: sum(s["timings"].get(key, 0.0) for s in seams)
        for key in ("grid_eval_s", "dp_s", "refine_s", "kernel_evals", "static_s")
    }
    if pw.part_static is not None:
        timings["part_static_s"] = pw.part_static.elapsed_s
    return {
        "base": list(pw.base),
        "T_base": link.T_base.tolist(),
        "mount": link.mount.tolist(),
        "positioner": pos.name,
        "configuration": ", ".join(s["configuration"] for s in seams),
        "static": {
            "S_P": static_SP,
            "S_min": static_min,
            "q_p_deg": [s["q_p_deg"] for s in st],
            "placement": [s["placement"] for s in st],
            "feasible": held,
        },
        "coordinated": {
            "S_P": co_SP,
            "S_min": co_min,
            "q_p_deg_range": [
                [float(ranges[:, j, 0].min()), float(ranges[:, j, 1].max())]
                for j in range(pos.n_axes)
            ],
        },
        "gain_pct": {"S_P": _gain(co_SP, static_SP), "S_min": _gain(co_min, static_min)},
        "grid": {
            "step_deg": seams[0]["grid"]["step_deg"],
            "kernel_evals": sum(s["grid"]["kernel_evals"] for s in seams),
            "window_fallbacks": sum(s["grid"]["window_fallbacks"] for s in seams),
        },
        "n_points": part.n_points,
        "n_seams": part.n_seams,
        "seams": seams,
        "transitions": [t.record() for t in pw.transitions],
        "part_static": _part_static(pw),
        **part.collision_record(),
        "elapsed_s": elapsed_s,
        "points_file": None if out is None else str(Path(out) / POINTS_FILE),
        "seed": seed,
        "settings": {"positioner": pos.to_dict(), **settings},
        **case_fields(spec),
        "version": __version__,
        "angle_convention": convention_doc(part.robot),
        "timings": timings,
    }


def write_positioner(folder: Path, record: dict, link, coord, static) -> list[dict]:
    """Write the points table and the record into ``folder``; return the rows."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    S_static = static.evaluation.S[0] if static.feasible else None
    placements = link.placements(coord.qp)
    rows = point_rows(link.problem, placements, coord.qp, coord.q, coord.S, S_static)
    write_csv_atomic(folder / POINTS_FILE, rows, point_columns(link.positioner.n_axes))
    write_text_atomic(folder / RESULT_FILE, dump_json(record) + "\n")
    return rows


def write_part_positioner(folder: Path, record: dict, pw) -> list[dict]:
    """Write a part's points table (every seam's rows, ``seam`` 1-based first) and the
    record into ``folder``; return the rows."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rows = []
    for k, sw in enumerate(pw.seams, start=1):
        S_static = sw.static.evaluation.S[0] if sw.static.feasible else None
        placements = sw.link.placements(sw.coord.qp)
        seam_rows = point_rows(
            sw.link.problem, placements, sw.coord.qp, sw.coord.q, sw.coord.S, S_static
        )
        rows += [{"seam": k, **r} for r in seam_rows]
    cols = ("seam", *point_columns(pw.seams[0].link.positioner.n_axes))
    write_csv_atomic(folder / POINTS_FILE, rows, cols)
    write_text_atomic(folder / RESULT_FILE, dump_json(record) + "\n")
    return rows


def read_points(folder: Path) -> tuple[dict, dict[str, np.ndarray]]:
    """The record (its keys present) and the points table as float columns (empty cells
    NaN), not yet checked against each other."""
    folder = Path(folder)
    doc = load_json(folder / RESULT_FILE, StudyError, RESULT_FILE, HINT)
    missing = [k for k in KEYS if not isinstance(doc, dict) or k not in doc]
    if missing:
        raise StudyError(f"{folder / RESULT_FILE}: damaged: no {', '.join(missing)}", HINT)
    text = read_text(folder / POINTS_FILE, StudyError, "points file")
    reader = csv.DictReader(text.splitlines())
    cols: dict[str, list[float]] = {c: [] for c in reader.fieldnames or [] if c not in TEXT_COLUMNS}
    for line, row in enumerate(reader, start=2):
        for c in cols:
            try:
                cols[c].append(float(row[c]) if row[c] not in ("", None) else np.nan)
            except ValueError:
                raise StudyError(
                    f"{folder / POINTS_FILE}: line {line}: {c}: not a number: {row[c]!r}", HINT
                ) from None
    k = sum(c.startswith("qp") for c in cols)
    need = [c for c in point_columns(k) if c not in TEXT_COLUMNS]
    if k == 0 or [c for c in need if c not in cols]:
        raise StudyError(f"{folder / POINTS_FILE}: damaged: columns {need} expected", HINT)
    return doc, {c: np.array(v) for c, v in cols.items()}


def pose_field(path: Path, doc: dict, key: str) -> np.ndarray:
    """A 4 × 4 pose of a results file, finite and rigid, or a `StudyError` naming it."""
    try:
        T = np.array(doc[key], dtype=float)
    except (KeyError, TypeError, ValueError) as exc:
        raise StudyError(f"{path}: damaged: {key}: {exc}", HINT) from None
    ok = T.shape == (4, 4) and np.isfinite(T).all()
    if ok:
        R = T[:3, :3]
        ok = np.allclose(R @ R.T, np.eye(3), atol=1e-6) and np.allclose(T[3], [0, 0, 0, 1])
    if not ok:
        raise StudyError(f"{path}: damaged: {key} is not a 4 × 4 rigid pose", HINT)
    return T


@dataclass
class PositionerFolder:
    """A positioner folder read back and checked: the record, its case, the points table
    and the model joints, workpiece poses and frames it implies (of a part: every seam's
    rows in weld order; `seam_folder` gives one seam's as a folder of one seam)."""

    folder: Path
    record: dict
    spec: ProblemSpec
    problem: object
    cols: dict[str, np.ndarray]
    positioner: Positioner
    q: np.ndarray  #: (n, 6) model joint angles [rad]
    T_w: np.ndarray  #: (n, 4, 4) workpiece placement per point
    mount: np.ndarray
    T_base: np.ndarray
    kind: str = "positioner"
    placement = None  #: no single placement: the workpiece moves

    @property
    def n_seams(self) -> int:
        return self.problem.n_seams if isinstance(self.problem, PartProblem) else 1

    @property
    def title(self) -> str:
        what = f"a part of {self.n_seams} seams" if self.n_seams > 1 else self.problem.seam.name
        return f"Coordinated weld of {what} on {self.record['positioner']}"

    def seam_folder(self, k: int) -> PositionerFolder:
        """Seam ``k`` (1-based) of a part's folder as a folder of that seam alone: its
        record's keys (`weld_summary`) over the shared ones, its rows, its case."""
        if self.n_seams == 1:
            return self
        ends = np.cumsum([0, *(p.n_points for p in self.problem.problems)])
        rows = slice(int(ends[k - 1]), int(ends[k]))
        rec = self.record["seams"][k - 1]
        doc = {key: v for key, v in self.record.items() if key not in ("seams", "transitions")}
        doc |= {key: rec[key] for key in ("configuration", "static", "coordinated", "gain_pct")}
        doc |= {"grid": rec["grid"], "n_points": rec["n_points"], "label": rec["label"]}
        return replace(
            self,
            record=doc,
            spec=self.spec.seam_specs()[k - 1],
            problem=self.problem.problems[k - 1],
            cols={c: v[rows] for c, v in self.cols.items()},
            q=self.q[rows],
            T_w=self.T_w[rows],
        )


def _checked_rows(points: Path, problem, cols: dict, start: int, k: int | None):
    """The model joints and workpiece poses of rows ``start …`` of the points table for
    ``problem``'s seam (``k``: its number in a part, named in a message), checked: finite,
    the placements valid, the joints on the placed seam points, S that of those joints."""
    n = problem.seam.n
    rows = slice(start, start + n)
    of = "" if k is None else f" of seam {k}"
    shown = np.radians(np.stack([cols[f"q{j}_deg"][rows] for j in range(1, 7)], axis=1))
    P = np.stack([cols[c][rows] for c in PLACEMENT_COLUMNS], axis=1)
    P[:, :3] *= 1e-3
    S_file = cols["S"][rows]
    for i in range(n):
        if not (np.isfinite(shown[i]).all() and np.isfinite(S_file[i])):
            raise StudyError(f"{points}: line {start + i + 2}: q1..q6 and S must be finite", HINT)
        try:
            check_placement(P[i], f"line {start + i + 2}: the workpiece placement")
        except InputError as exc:
            raise StudyError(f"{points}: {exc}", HINT) from None
    q = model_angles(problem.robot, shown)
    T_w = placement_pose(P)
    tcp = problem.robot.fkine_all(q)[:, 6, :3, 3]
    placed = np.einsum("nij,nj->ni", T_w[:, :3, :3], problem.seam.points) + T_w[:, :3, 3]
    off = np.linalg.norm(tcp - placed, axis=1)
    if off.max() > TCP_TOL:  # the joints must put the tool on the placed seam point
        i = int(np.argmax(off))
        raise StudyError(
            f"{points}: line {start + i + 2}: q1..q6 put the tool {1e3 * off[i]:.1f} mm from "
            f"seam point {i + 1}{of} as the workpiece placement of that line places it: the "
            "file was edited or belongs to another case",
            HINT,
        )
    S = pose_indices(problem.robot, q, problem.force).S
    err = np.abs(S_file - S) / np.maximum(np.abs(S), 1e-12)
    if not err.max() <= S_RTOL:  # and S must be that of those joints
        i = int(np.argmax(err))
        raise StudyError(
            f"{points}: line {start + i + 2}: S = {S_file[i]:.6g}, but its joints give "
            f"S = {S[i]:.6g} under the case's welding force: the file was edited or belongs "
            "to another case",
            HINT,
        )
    return q, T_w


def read_positioner(folder: Path) -> PositionerFolder:
    """A positioner folder: the record and case, the points file's joints checked to put
    the tool on the placed seam point and its S checked against those joints (of a part:
    every seam's rows against that seam)."""
    folder = Path(folder)
    doc, cols = read_points(folder)
    path, points = folder / RESULT_FILE, folder / POINTS_FILE
    spec = record_spec(path, doc, HINT)
    problem = build_problem(path, spec, HINT)
    mount, T_base = pose_field(path, doc, "mount"), pose_field(path, doc, "T_base")
    part = isinstance(problem, PartProblem)
    problems = problem.problems if part else (problem,)
    if part:
        seams = doc.get("seams")
        if not isinstance(seams, list) or len(seams) != len(problems):
            raise StudyError(f"{path}: damaged: seams: one record per seam expected", HINT)
        configs = [s.get("configuration") if isinstance(s, dict) else None for s in seams]
    else:
        configs = [doc.get("configuration")]
    for c in configs:
        if c not in CONFIGURATIONS:
            raise StudyError(f"{path}: damaged: configuration {c!r}", HINT)
    try:
        pos = Positioner.from_dict(doc["settings"]["positioner"])
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise StudyError(f"{path}: damaged: settings.positioner: {exc}", HINT) from None
    n = len(cols["S"])
    want = sum(p.seam.n for p in problems)
    if n != want:
        what = (
            f"a part of {len(problems)} seams, {want} points"
            if part
            else f"a seam of {want} points"
        )
        raise StudyError(f"{points}: {n} rows for {what}", HINT)
    if part:
        expect = np.concatenate([np.full(p.seam.n, k) for k, p in enumerate(problems, 1)])
        if "seam" not in cols or not np.array_equal(cols["seam"], expect):
            raise StudyError(
                f"{points}: damaged: the seam column must number each seam's rows "
                "1, 2, … in weld order",
                HINT,
            )
    qs, Ts, start = [], [], 0
    for k, p in enumerate(problems, start=1):
        q, T_w = _checked_rows(points, p, cols, start, k if part else None)
        qs.append(q)
        Ts.append(T_w)
        start += p.seam.n
    return PositionerFolder(
        folder, doc, spec, problem, cols, pos, np.vstack(qs), np.concatenate(Ts), mount, T_base
    )
