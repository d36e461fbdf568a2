"""The case file's fields, section by section: the problem's settings (`objective.spec.FIELDS`,
their one declaration), the checksums of its files, the bounds table, the optimizer's and
the obstacles'. The reader and writer (`case.file`), the click options (`cli.options`) and
docs/case.md read this one table."""

from __future__ import annotations

from weldplace.cell.placement import UNITS, VARIABLES
from weldplace.objective.spec import FIELDS, Field
from weldplace.optimize import METHODS

#: the optimizer a case runs when it names none (as `study.run.DEFAULT_METHOD`: `study`
#: imports `case`, not the other way round)
DEFAULT_METHOD = "multistart"

SECTION_ORDER = (
    "robot",
    "seam",
    "force",
    "placement",
    "bounds",
    "cell",
    "objective",
    "process",
    "optimizer",
)


def _sha(section: str) -> Field:
    return Field(
        section, "sha256", None, "str", None,
        f"SHA-256 of the {section} file (hex, any case); checked when given", optional=True,
    )  # fmt: skip


#: the optimizer's run (attributes of `case.file.Case`); method settings in
#: ``[optimizer.settings]``
OPTIMIZER_FIELDS: tuple[Field, ...] = (
    Field("optimizer", "method", "method", "str", DEFAULT_METHOD,
          "optimizer: multistart (the default) reaches within 1 % of the best known S_P in at "
          "least 95 % of seeds on every built-in seam and a suite of 12 others; pso and ddpso "
          "are the paper's methods", choices=tuple(METHODS), option="--method"),
    Field("optimizer", "seed", "seed", "int", 0, "random seed of the run", lo=0, hi=2**32 - 1,
          option="--seed"),
    Field("optimizer", "budget", "budget", "int", None,
          "objective evaluations (placements) of the run (none: the method's own, 750,000 "
          "for multistart, 25,000 = the paper's 50 × 500 for the others)", lo=1, hi=10**9,
          optional=True, option="--budget", metavar="EVALS", example=750000),
)  # fmt: skip

#: the bounds table: one key per placement variable
BOUND_FIELDS: tuple[Field, ...] = tuple(
    Field("bounds", v, None, "bounds", None, "[lo, hi] to search, or one number to fix",
          u, option="--bound/--fix")
    for v, u in zip(VARIABLES, UNITS, strict=True)
)  # fmt: skip


def _sections() -> dict[str, tuple[Field, ...]]:
    out: dict[str, list[Field]] = {name: [] for name in SECTION_ORDER}
    for f in FIELDS:
        out[f.section].append(f)
        if f.key == "name":
            out[f.section].append(_sha(f.section))
    out["bounds"] = list(BOUND_FIELDS)
    out["optimizer"] = list(OPTIMIZER_FIELDS)
    return {k: tuple(v) for k, v in out.items()}


SECTIONS: dict[str, tuple[Field, ...]] = _sections()

#: every field that an option sets, by attribute (`cli.options` makes the options)
OPTION_FIELDS: dict[str, Field] = {
    f.attr: f for flds in SECTIONS.values() for f in flds if f.option and f.attr
}


def _obstacle(kind: str, key: str, attr: str, type_: str, help: str, unit: str = "",
              optional: bool = False) -> Field:  # fmt: skip
    return Field(f"cell.{kind}", key, attr, type_, None, help, unit, optional=optional)


#: obstacle tables in ``[cell]``: ``[[cell.box]]`` and ``[[cell.cylinder]]``
OBSTACLE_FIELDS: dict[str, tuple[Field, ...]] = {
    "box": (
        _obstacle("box", "name", "name", "str", "unique name, used in the reasons"),
        _obstacle("box", "size", "size", "vector3", "edge lengths along its x, y, z (all > 0)",
                  "m"),
        _obstacle("box", "centre", "centre", "vector3", "centre in the robot base frame", "m"),
        _obstacle("box", "yaw_deg", "yaw", "float", "rotation about the vertical axis", "°",
                  True),
    ),
    "cylinder": (
        _obstacle("cylinder", "name", "name", "str", "unique name, used in the reasons"),
        _obstacle("cylinder", "radius", "radius", "float", "radius (> 0)", "m"),
        _obstacle("cylinder", "height", "height", "float", "height (> 0)", "m"),
        _obstacle("cylinder", "centre", "centre", "vector2",
                  "axis position x, y in the robot base frame", "m"),
        _obstacle("cylinder", "base_z", "base_z", "float", "height of its bottom", "m", True),
    ),
    "mesh": (
        _obstacle("mesh", "name", "name", "str", "unique name, used in the reasons"),
        _obstacle("mesh", "file", "file", "str",
                  "closed triangle mesh: STL, OBJ, PLY (trimesh) or a STEP/IGES body "
                  "(relative to the case file)"),
        _obstacle("mesh", "frame", "frame", "str",
                  "base (the robot base frame) or workpiece (moves with the placement); "
                  "default base", "", True),
        _obstacle("mesh", "xyz_mm", "xyz_mm", "vector3",
                  "origin of the mesh's coordinates in that frame; default 0 0 0", "mm", True),
        _obstacle("mesh", "rpy_deg", "rpy_deg", "vector3",
                  "rotations about x, y, z of that frame (Rz·Ry·Rx); default 0 0 0", "°", True),
        _obstacle("mesh", "unit", "unit", "str",
                  "length unit of the file's coordinates: mm, m or inch; default mm (STEP/IGES: "
                  "always mm, as OpenCASCADE reads them)", "", True),
        _obstacle("mesh", "grid_mm", "grid_mm", "float",
                  "spacing of its signed-distance grid; the clearance error is at most "
                  "(√3/2 + 1/4) × it (docs/model.md); default 5, coarser (by 0.5) where the "
                  "grid would pass 8 million points", "mm", True),
    ),
}  # fmt: skip
#: what the writer puts above each section
SECTION_HELP = {
    "robot": "the robot",
    "seam": "the weld seam and the tool path along it",
    "force": "welding force on the tool, constant in the tool frame",
    "placement": "robot configuration and the continuity rule",
    "bounds": "placement P_w = [x, y, z, A, B, C]: workpiece origin [m], rotations about "
    "z, y, x [°]",
    "cell": "the cell in the robot base frame; obstacles as [[cell.box]], [[cell.cylinder]] "
    "and [[cell.mesh]]",
    "objective": "what the search optimises, and the resonance constraint",
    "process": "the moves around the weld in an exported robot program (weldplace export)",
    "optimizer": "the search; method settings in [optimizer.settings] (docs/settings.md)",
}


def described(f: Field) -> str:
    """``f``'s help with its unit and range, as the case file's comment and the docs say
    it: ``tool tilt: … [°], in [-45, 45] °``."""
    text = f.help + (f" [{f.unit}]" if f.unit else "")
    rng = f.range_text(with_unit=False)
    return f"{text}; {rng}" if rng else text


def _kind(f: Field) -> str:
    kind = f"one of {', '.join(f.choices)}" if f.choices else f.kind
    return kind + (", optional" if f.optional else "")


def _default(f: Field) -> str:
    if f.default is None or f.kind == "bounds" or f.section.startswith("cell."):
        return ""
    if isinstance(f.default, bool):
        return f"`{str(f.default).lower()}`"
    return f"`{f.default!r}`" if isinstance(f.default, str) else f"`{f.default:g}`"


def markdown() -> str:
    """Every case-file field as Markdown tables (``docs/case.md``)."""
    lines = [
        "# Case file fields",
        "",
        "`weldplace case init FILE` writes them with these comments; `--case FILE` reads them.",
        "Options given on the command line override the file; a value from either passes the",
        "same check (an error names the file and key, or the option).",
        "Generated from `src/weldplace/objective/spec.py` (`FIELDS`) and",
        "`src/weldplace/case/schema.py` (`python -m weldplace.case.schema > docs/case.md`);",
        "a test keeps it current.",
    ]
    tables = [(f"[{n}]", SECTION_HELP[n], f) for n, f in SECTIONS.items()]
    tables += [(f"[[cell.{k}]]", f"a {k} obstacle", f) for k, f in OBSTACLE_FIELDS.items()]
    for title, help, flds in tables:
        lines += ["", f"## {title}", "", help, "", "| key | type | default | meaning | option |"]
        lines.append("|---|---|---|---|---|")
        for f in flds:
            option = f.option and f"`{f.option}`"
            lines.append(f"| `{f.key}` | {_kind(f)} | {_default(f)} | {described(f)} | {option} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown(), end="")
