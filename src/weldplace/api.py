"""The library face: the calls a script or a notebook makes, one per question.

Each function takes a case — a `ProblemSpec` (the case in user units), a `Case` (a case
file read with `load_case`) or a built `Problem` — and returns the library's own result
object, the one the command of the same name prints from::

    import weldplace as wp

    spec = wp.spec(seam="straight", spacing_mm=10.0)
    run = wp.optimize_placement(spec, seed=0)
    print(run.S_P, run.result.x)

Inputs are checked here with the messages of the command line (one line that names the
field: ``tilt_deg: must be in [-45, 45] °``), as `InputError` (or another
`WeldplaceError`); nothing is printed and nothing is written. Units: placements are
``[x, y, z, A, B, C]`` in m and °, docs/model.md §6.

``optimize_placement`` and ``seam_modes`` are not called ``optimize`` and ``modes``
because ``weldplace.optimize`` and ``weldplace.modes`` are sub-packages: once imported,
a sub-package shadows a package attribute of the same name.
"""

from __future__ import annotations

import math
from dataclasses import fields
from pathlib import Path

import numpy as np

from weldplace.case.file import Case, check_case, read_case
from weldplace.case.schema import SECTIONS
from weldplace.cell.placement import Bounds, check_placement
from weldplace.errors import InputError
from weldplace.objective.compensate import (
    CompensatedPath,
    PartCompensation,
    compensate_part,
    compensate_placement,
)
from weldplace.objective.modes import SeamModes, part_modes
from weldplace.objective.modes import seam_modes as _seam_modes
from weldplace.objective.part import PartEvaluation, PartProblem
from weldplace.objective.problem import Evaluation, Problem
from weldplace.objective.spec import ProblemSpec
from weldplace.optimize.settings import coerce
from weldplace.stability.compensation import MAX_ITERATIONS
from weldplace.stability.indices import check_force
from weldplace.study.run import DEFAULT_METHOD, PlacementRun
from weldplace.study.run import optimize_placement as _optimize_placement

__all__ = [
    "check_spec",
    "compensate",
    "evaluate",
    "load_case",
    "optimize_placement",
    "problem",
    "seam_modes",
    "spec",
]

#: what the functions accept as a case
CaseLike = ProblemSpec | Case | Problem | PartProblem

#: case-file key ``"[section] key"`` → the `ProblemSpec` attribute it sets
_ATTR_OF = {f"[{s}] {f.key}": f.attr for s, flds in SECTIONS.items() for f in flds if f.attr}


class _SpecFailure:
    """`case.file.check_case` reports through its reader's ``fail``; this one names the
    `ProblemSpec` attribute instead of the case file's key."""

    path = "ProblemSpec"

    def fail(self, where: str, what: str) -> InputError:
        attr = _ATTR_OF.get(where)
        return InputError(f"{attr}: {what}" if attr else f"{where}: {what}")


def load_case(path: str | Path) -> Case:
    """Read a case file (``weldplace case init`` writes one), every field checked.

    Returns a `Case`: ``.problem`` (the `ProblemSpec`) and the optimizer's ``method``,
    ``seed``, ``budget`` and ``settings``. Paths inside are relative to the file. Raises
    `CaseFileError` naming the file, section and key.
    """
    if not isinstance(path, str | Path):
        raise InputError(f"path: must be a case file's path (str or Path), got {path!r}")
    return read_case(path)


def check_spec(s: ProblemSpec) -> ProblemSpec:
    """Refuse a `ProblemSpec` whose values the command line would refuse, with the same
    checks as a case file (`case.file.check_case`), naming the attribute. Returns ``s``."""
    if not isinstance(s, ProblemSpec):
        raise InputError(f"expected a ProblemSpec, got {type(s).__name__}")
    for f in fields(ProblemSpec):
        v = getattr(s, f.name)
        if isinstance(f.default, float) and not isinstance(f.default, bool):
            if isinstance(v, bool) or not isinstance(v, int | float | np.number):
                raise InputError(f"{f.name}: must be a number, got {v!r}")
            if not math.isfinite(v):
                raise InputError(f"{f.name}: must be finite, got {v}")
    for name in ("spacing_mm", "min_frequency_margin_pct"):
        v = getattr(s, name)
        if v is not None and (
            isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v)
        ):
            raise InputError(f"{name}: must be a finite number or None, got {v!r}")
    check_force(s.F_d, s.F_r, s.F_l)
    Bounds(s.lower, s.upper)  # InputError naming the variable
    check_case(Case(problem=s), _SpecFailure())
    return s


def spec(**values) -> ProblemSpec:
    """A checked `ProblemSpec`: the default case (the paper's robot, force and bounds, the
    curved panel, the cell on) with ``values`` changed, e.g.
    ``spec(seam="my-seam.csv", tilt_deg=2.0, F_d=6000.0)``.

    Keys are `ProblemSpec`'s fields (docs/case.md lists each with its unit); an unknown
    key or a value out of range raises `InputError` naming it.
    """
    known = [f.name for f in fields(ProblemSpec)]
    for key in values:
        if key not in known:
            raise InputError(f"{key}: not a ProblemSpec field; fields: {', '.join(known)}")
    for key in ("lower", "upper"):
        if key in values:
            values[key] = tuple(values[key])
    if isinstance(values.get("seams"), list | tuple):  # a part: one dict per seam
        values["seams"] = tuple(dict(s) if isinstance(s, dict) else s for s in values["seams"])
    return check_spec(ProblemSpec(**values))


def problem(case: CaseLike | None = None, **values) -> Problem | PartProblem:
    """The built `Problem` (robot and seam files read, SI units) of ``case`` (default: the
    built-in default case), with ``values`` changed as in `spec`; of a case of several
    seams (``seams``, ``[[seam]]``) the `PartProblem` (docs/multiseam.md)."""
    if isinstance(case, Problem | PartProblem):
        if values:
            raise InputError("a built Problem cannot be changed: pass its ProblemSpec")
        return case
    s = _spec_of(case)
    if values:
        s = spec(**{**{f.name: getattr(s, f.name) for f in fields(ProblemSpec)}, **values})
    return check_spec(s).build()


def _spec_of(case) -> ProblemSpec:
    if case is None:
        return ProblemSpec()
    if isinstance(case, Case):
        return case.problem
    if isinstance(case, ProblemSpec):
        return case
    raise InputError(
        f"expected a ProblemSpec, a Case or a Problem, got {type(case).__name__}",
        "weldplace.spec(...) or weldplace.load_case(path) makes one",
    )


def _placement(P) -> np.ndarray:
    try:
        x = np.asarray(P, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"placement: must be 6 numbers [m, m, m, °, °, °], got {P!r}") from None
    if x.shape[-1:] != (6,) or x.ndim > 2:
        raise InputError(f"placement: must be 6 numbers [m, m, m, °, °, °] (or (m, 6)), "
                         f"got shape {x.shape}")  # fmt: skip
    for row in x.reshape(-1, 6):
        check_placement(row, "placement")
    return x


def evaluate(case: CaseLike | None, placement) -> Evaluation | PartEvaluation:
    """S_P, feasibility and the per-point table of ``placement`` (6,) or a batch (m, 6).

    Returns an `Evaluation` of ``m`` placements (one for a single placement):
    ``ev.feasible[0]``, ``ev.S_P[0]``, per point ``ev.S[0]``, ``ev.L_e[0]`` [N/µm],
    ``ev.q[0]`` [rad], ``ev.reason[0]`` (0 where the point is fine),
    ``ev.max_lateral_deviation_mm[0]``. As ``weldplace evaluate``. A case of several seams
    gives a `PartEvaluation`: ``ev.seams[i]`` each seam's `Evaluation`, ``ev.feasible``,
    ``ev.S_P_sum``, ``ev.weakest`` combined.
    """
    return problem(case).evaluate(_placement(placement))


def optimize_placement(
    case: CaseLike | None = None,
    method: str | None = None,
    seed: int | None = None,
    budget: int | None = None,
    settings: dict | None = None,
) -> PlacementRun:
    """Search the best placement, as ``weldplace optimize``.

    ``method`` one of ``weldplace.optimize.METHODS`` (default multistart), ``seed`` an
    integer in [0, 2³²), ``budget`` objective evaluations (None: the method's own),
    ``settings`` the method's settings (docs/settings.md). With a `Case`, what is not
    given comes from its ``[optimizer]`` section. The same seed gives the same result.

    Returns a `PlacementRun`: ``.S_P``, ``.feasible``, ``.result.x`` (the placement),
    ``.result.nfev``, ``.agreement``, ``.evaluation``, ``.record()`` (result.json's run
    record).
    """
    from weldplace.optimize import METHODS

    c = case if isinstance(case, Case) else None
    if method is None:
        method = c.method if c else DEFAULT_METHOD
    if method not in METHODS:
        raise InputError(f"method: {method!r} is not one of {', '.join(METHODS)}")
    if seed is None:
        seed = c.seed if c else 0
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or not 0 <= seed < 2**32:
        raise InputError(f"seed: must be an integer in [0, 2^32), got {seed!r}")
    if budget is None and c is not None:
        budget = c.budget
    if budget is not None and (
        isinstance(budget, bool) or not isinstance(budget, int | np.integer) or budget < 1
    ):
        raise InputError(f"budget: must be an integer >= 1, got {budget!r}")
    if settings is None:
        settings = c.settings if c is not None and c.method == method else {}
    if not isinstance(settings, dict):
        raise InputError(f"settings: must be a dict of setting = value, got {settings!r}")
    opts = coerce(method, settings, "settings")
    return _optimize_placement(problem(case), method, int(seed), budget, opts)


def compensate(
    case: CaseLike | None, placement, max_iterations: int = MAX_ITERATIONS
) -> CompensatedPath | PartCompensation:
    """The offline-compensated path of ``placement`` (6,), as ``weldplace compensate``
    (of a case of several seams: a `PartCompensation`, ``.paths`` one per seam).

    Returns a `CompensatedPath`: ``.summary()`` (compensation.json's residuals before and
    after, iterations, feasibility), ``.rows()`` (compensated_points.csv's rows),
    ``.result`` (commanded poses and joints). Raises `InputError` if the nominal path is
    infeasible, `RunError` if a point does not converge within ``max_iterations``.
    """
    if (
        isinstance(max_iterations, bool)
        or not isinstance(max_iterations, int)
        or not (1 <= max_iterations <= 1000)
    ):
        raise InputError(f"max_iterations: must be an integer in [1, 1000], got {max_iterations!r}")
    p = problem(case)
    if isinstance(p, PartProblem):  # every seam at the one placement (docs/multiseam.md)
        return compensate_part(p, _one(placement), max_iterations)
    return compensate_placement(p, _one(placement), max_iterations)


def seam_modes(case: CaseLike | None, placement) -> SeamModes | tuple[SeamModes, ...]:
    """The lowest three natural frequencies at every seam point of ``placement`` (6,), as
    ``weldplace modes``.

    Returns a `SeamModes`: ``.f`` (n, 3) [Hz] (NaN where the robot cannot weld the point),
    ``.shapes`` (n, 6, 3), ``.s_mm`` arc length. Margins and safe spindle speeds:
    `weldplace.objective.modes.modes_doc(sm, rpm, margin_pct)`. Needs link inertias in the
    robot file (`RobotFileError` otherwise; fsw-heavy's are estimates). Of a case of
    several seams: a tuple of one `SeamModes` per seam (docs/multiseam.md).
    """
    p = problem(case)
    if isinstance(p, PartProblem):
        return part_modes(p, _one(placement))
    return _seam_modes(p, _one(placement))


def _one(placement) -> np.ndarray:
    x = _placement(placement)
    if x.shape != (6,):
        raise InputError(f"placement: must be one placement of 6 numbers, got shape {x.shape}")
    return x
