"""The best S_P known for each built-in seam and each seam of the suite: of the knife-edge
case (no tolerance, no margins: the values found before issue #22) and of the robust default.

Found by long runs of several methods and confirmed by the plain reference
(``benchmarks/best_known.py``, which writes ``data/best_known.json``); docs/best-known.md
lists them with the commands that found them. Studies use them as the value to reach.
"""

from __future__ import annotations

import json
from dataclasses import replace
from functools import cache
from pathlib import Path

from weldplace.objective.problem import Problem
from weldplace.objective.spec import ProblemSpec, with_joint_margin
from weldplace.robot.model import DEFAULT_ROBOT, load_robot
from weldplace.seams.builtin import BUILTIN_SEAMS
from weldplace.seams.suite import SUITE

BEST_KNOWN_FILE = Path(__file__).parent / "data" / "best_known.json"
ROBUST_FILE = Path(__file__).parent / "data" / "best_known_robust.json"


@cache
def best_known_table() -> dict:
    """``{seam name: {"S_P", "placement", "method", "seed", "settings", "budget", …}}``."""
    if not BEST_KNOWN_FILE.exists():
        return {}
    return json.loads(BEST_KNOWN_FILE.read_text(encoding="utf-8"))


#: the knife-edge case of a seam: the paper's problem with the cell, no tolerance, no margins
KNIFE_EDGE = {"tolerance_mm": 0.0, "tolerance_deg": 0.0, "joint_margin_deg": 0.0}


def case_problem(name: str, robust: bool = False, spacing: float | None = None) -> Problem:
    """The case a best-known value belongs to: a built-in seam with every other setting at
    its default, or a suite seam on the default robot, force and cell. ``robust``: with the
    default tolerance (2 mm and 0.2°) and margins, else the knife edge
    (`KNIFE_EDGE`: the values `best_known_table` holds, checked at the seam points only, as
    the table was made before the check between the points). ``spacing`` [m] resamples the
    seam (None: its own)."""
    knife = {} if robust else KNIFE_EDGE
    if name in BUILTIN_SEAMS:
        mm = None if spacing is None else 1e3 * spacing
        problem = ProblemSpec(seam=name, spacing_mm=mm, **knife).build()
    else:
        seam = SUITE[name]() if spacing is None else SUITE[name](spacing=spacing)
        margin = ProblemSpec.joint_margin_deg if robust else 0.0
        mm_deg = (ProblemSpec.tolerance_mm, ProblemSpec.tolerance_deg)
        tol = (1e-3 * mm_deg[0], mm_deg[1]) if robust else (0, 0)
        problem = Problem(with_joint_margin(load_robot(DEFAULT_ROBOT), margin), seam, tolerance=tol)
    return problem if robust else replace(problem, check_between=False)


@cache
def robust_best_known_table() -> dict:
    """The same for the robust default case (tolerance and margins at their defaults),
    ``data/best_known_robust.json``; empty until ``benchmarks/best_known.py --robust`` has
    written it."""
    if not ROBUST_FILE.exists():
        return {}
    return json.loads(ROBUST_FILE.read_text(encoding="utf-8"))


def best_known_for(spec: ProblemSpec) -> float | None:
    """The best S_P known for this case, if it is a built-in seam's default case (robust:
    `robust_best_known_table`) or that case's knife edge (`KNIFE_EDGE`: `best_known_table`)."""
    if spec.seam not in BUILTIN_SEAMS:
        return None
    for table, fields in ((robust_best_known_table(), {}), (best_known_table(), KNIFE_EDGE)):
        entry = table.get(spec.seam)
        if entry and spec.to_dict() == ProblemSpec(seam=spec.seam, **fields).to_dict():
            return float(entry["S_P"])
    return None
