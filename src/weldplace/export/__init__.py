"""Robot programs out: KUKA KRL, ABB RAPID and FANUC TP from a run, compensate or
positioner folder (docs/export.md).

One neutral path in frames (`path.WeldPath`: joints, external axes and the program's base
frame at every target, with the process moves) feeds one module per vendor (`kuka`, `abb`,
`fanuc`: its conventions, cited, and what its templates fill in); `checks` runs before
anything is written; `render` fills the jinja2 templates (package data, replaceable).
``export.json`` in the output folder records what was written (`EXPORT_FILE`), which the
report lists and draws.
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np

from weldplace.errors import ExportError
from weldplace.export import abb, checks, fanuc, kuka
from weldplace.export.path import Process, WeldPath, from_folder
from weldplace.export.render import render
from weldplace.files import dump_json, load_json
from weldplace.io import write_text_atomic
from weldplace.objective.part import PartProblem
from weldplace.robot.model import load_robot
from weldplace.version import __version__

#: post name → vendor module
POSTS = {m.NAME: m for m in (kuka, abb, fanuc)}
EXPORT_FILE = "export.json"
#: where ``export`` writes without ``--out``: this folder under the results folder
PROGRAMS_DIR = "programs"


def program_name(seam: str) -> str:
    """A name every controller takes: a letter first, letters, digits and ``_``, ≤ 24."""
    stem = re.sub(r"[^A-Za-z0-9_]", "_", Path(seam).stem).strip("_") or "seam"
    return ("wp_" + stem)[:24]


def default_out(folder: Path, post: str) -> Path:
    return Path(folder) / PROGRAMS_DIR / post


def export_record(path: WeldPath, post: str, files: list[str], warnings: list[str]) -> dict:
    """What ``export.json`` holds: the post, the files, the source, the frames (robot base
    frame, m) and process values, the warnings the user let through."""
    return {
        "post": post,
        "name": path.name,
        "files": files,
        "source": path.source,
        "configuration": path.configuration,
        "targets": len(path.q),
        "base_data": path.base_data.tolist(),
        "base_frame_first": path.frame[1].tolist(),  # the program's base at the first weld point
        "tool": path.robot.tool.tolist(),
        "tcp_first": path.robot.fkine(path.q[1]).tolist(),
        "coordinated": None
        if path.coordination is None
        else {
            "positioner": path.coordination.name,
            "axes": list(path.coordination.axis_names),
            "T_base": path.coordination.T_base.tolist(),
            "mount": path.coordination.mount.tolist(),
        },
        "process": {k: getattr(path.process, k) for k in path.process.__dataclass_fields__},
        "warnings": warnings,
        "version": __version__,
        **(part_record(path) if path.n_seams > 1 else {}),
    }


def part_record(path: WeldPath) -> dict:
    """A part's keys of ``export.json`` (docs/multiseam.md): ``seams``, per seam its label,
    seam, points, configuration and first/last target (0-based, approach and retract), and
    ``transitions``, per joint move between seams the joints [°] at its two ends, the
    largest joint travel [°] and the arm's smallest clearance [mm] along it to each target
    (`checks.move_clearances`; None where collisions are not checked)."""
    seams, moves = [], []
    for k in range(1, path.n_seams + 1):
        idx = path.seam_targets(k)
        src = path.source["seams"][k - 1]
        seams.append(
            {
                **src,
                "configuration": path.seam_configuration(k),
                "first_target": int(idx[0]),
                "last_target": int(idx[-1]),
            }
        )
        if k > 1:
            a, b = int(idx[0]) - 1, int(idx[0])
            travel = np.degrees(np.abs(path.q[b] - path.q[a]))
            checked = next((m for m in path.moves if m["to_target"] == b), None)
            moves.append(
                {
                    "from_seam": k - 1,
                    "to_seam": k,
                    "from_target": a,
                    "to_target": b,
                    "q_from_deg": np.degrees(path.q[a]).tolist(),
                    "q_to_deg": np.degrees(path.q[b]).tolist(),
                    "largest_joint_travel_deg": float(travel.max()),
                    "collision_checked": bool(checked and checked["clearance_mm"] is not None),
                    "clearance_mm": checked["clearance_mm"] if checked else None,
                    "samples": checked["samples"] if checked else 0,
                }
            )
    return {"n_seams": path.n_seams, "seams": seams, "transitions": moves}


def build(
    res,
    post: str,
    *,
    compensated: bool = False,
    process: Process | None = None,
    name: str | None = None,
    joint_margin_deg: float | None = None,
    wrist_margin_deg: float = checks.WRIST_MARGIN_DEG,
    warn: bool = False,
    templates: Path | None = None,
) -> tuple[WeldPath, dict[str, str], list[str]]:
    """The program of results folder ``res`` (`weldplace.results.open`) for ``post``:
    ``(path, file name → text, warnings)``. Findings of `checks` are an `ExportError`
    (the first, and how many more), or with ``warn`` the warnings returned."""
    if post not in POSTS:
        raise ExportError(f"--post {post}: not one of {', '.join(POSTS)}")
    mod = POSTS[post]
    spec = res.spec
    process = Process.of(spec) if process is None else process
    seam = "part" if isinstance(res.problem, PartProblem) else res.problem.seam.name
    path = from_folder(res, process, name or program_name(seam), compensated)
    margin = spec.joint_margin_deg if joint_margin_deg is None else joint_margin_deg
    limits = load_robot(spec.robot).qlim
    found = checks.findings(path, mod, limits, margin, wrist_margin_deg)
    if path.n_seams > 1:  # the joint moves between seams, for collisions
        one = res.problem.problems[0]  # the seams share the cell, fixture and robot
        P = None if path.coordination is not None else np.array(res.placement, dtype=float)
        moves = checks.move_clearances(one, P, path)
        found += checks.move_findings(path, moves, one.cell.collision_margin)
        path = replace(path, moves=tuple(moves))
    if found and not warn:
        more = f" (and {len(found) - 1} more)" if len(found) > 1 else ""
        raise ExportError(
            f"{res.folder}: {found[0]}{more}: nothing written",
            "fix the placement, or pass --warn to write it anyway",
        )
    return path, render(path, mod, templates), found


def write(out: Path, path: WeldPath, post: str, texts: dict[str, str], warnings) -> dict:
    """Write the programs, then ``export.json``, into ``out``; return the record."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for fname, text in texts.items():
        write_text_atomic(out / fname, text)
    record = export_record(path, post, list(texts), list(warnings))
    write_text_atomic(out / EXPORT_FILE, dump_json(record) + "\n")
    return record


def exported(folder: Path) -> list[dict]:
    """The ``export.json`` records under ``folder/programs/*/`` (the report lists them),
    each with ``out`` (its folder); damaged ones are left out."""
    out = []
    for f in sorted((Path(folder) / PROGRAMS_DIR).glob(f"*/{EXPORT_FILE}")):
        try:
            doc = load_json(f, ExportError, EXPORT_FILE, "rerun weldplace export")
        except ExportError:
            continue
        if isinstance(doc, dict) and {"post", "files", "base_frame_first"} <= set(doc):
            out.append({**doc, "out": str(f.parent)})
    return out


__all__ = ["EXPORT_FILE", "POSTS", "Process", "WeldPath", "build", "exported", "write"]
