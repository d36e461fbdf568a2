"""The case file's fields, section by section: key, the setting it feeds, type, meaning
and unit. The reader, the writer (`weldplace case init`) and docs read this one table."""

from __future__ import annotations

from dataclasses import dataclass

from weldplace.cell.placement import UNITS, VARIABLES


@dataclass(frozen=True)
class Field:
    """One ``key`` of a section: ``attr`` names the `ProblemSpec` attribute (or, in the
    ``optimizer`` section, the `Case` attribute); ``kind`` is ``str``, ``float``, ``int``,
    ``bool`` or ``bounds`` (a number or ``[lo, hi]``); ``optional`` keys may be absent
    (None); ``help`` says what it means, with its unit; ``option`` the CLI option that
    overrides it."""

    key: str
    attr: str | None
    kind: str
    help: str
    optional: bool = False
    option: str = ""


SECTIONS: dict[str, tuple[Field, ...]] = {
    "robot": (
        Field(
            "name",
            "robot",
            "str",
            "built-in robot (fsw-heavy) or a robot TOML file, relative to this file",
            option="--robot",
        ),
        Field("sha256", None, "str", "SHA-256 of the robot file; checked when given", True),
    ),
    "seam": (
        Field(
            "name",
            "seam",
            "str",
            "built-in seam (curved-panel, straight, saddle) or a seam CSV, relative to this file",
            option="--seam",
        ),
        Field("sha256", None, "str", "SHA-256 of the seam file; checked when given", True),
        Field(
            "unit",
            "seam_unit",
            "str",
            'length unit of a seam CSV without a "# unit:" line: "mm" or "m"',
            True,
            "--seam-unit",
        ),
        Field(
            "spacing_mm",
            "spacing_mm",
            "float",
            "resample the seam to this point spacing [mm]; absent: the seam's own (5 mm)",
            True,
            "--spacing",
        ),
        Field(
            "tilt_deg",
            "tilt_deg",
            "float",
            "tool tilt: the spindle top leans toward the feed [°]",
            option="--tilt",
        ),
    ),
    "force": (
        Field("F_d", "F_d", "float", "axial force along the tool axis [N]", option="--fd"),
        Field("F_r", "F_r", "float", "forward resistance, against the feed [N]", option="--fr"),
        Field("F_l", "F_l", "float", "lateral force [N]", option="--fl"),
        Field(
            "torque_Nm",
            "torque_Nm",
            "float",
            "spindle reaction torque about the tool axis, for the deflection (model.md §9) [N·m]",
            option="--torque",
        ),
    ),
    "placement": (
        Field(
            "configuration",
            "configuration",
            "str",
            "shoulder/elbow/wrist (front|back, up|down, noflip|flip) or auto: best of 8",
            option="--config",
        ),
        Field(
            "max_step_deg",
            "max_step_deg",
            "float",
            "largest joint step between neighbouring seam points; more is a jump [°]",
        ),
    ),
    "bounds": tuple(
        Field(
            v,
            None,
            "bounds",
            f"[lo, hi] to search, or one number to fix [{u}]",
            option="--bound/--fix",
        )
        for v, u in zip(VARIABLES, UNITS, strict=True)
    ),
    "cell": (
        Field(
            "enabled",
            "cell",
            "bool",
            "false: the paper's bare problem (no floor, keep-out, obstacles or collisions)",
            option="--no-cell",
        ),
        Field(
            "keepout_radius",
            "keepout_radius",
            "float",
            "robot base keep-out cylinder around joint 1, radius [m]",
            option="--keepout-radius",
        ),
        Field(
            "keepout_height",
            "keepout_height",
            "float",
            "its height above the floor [m]",
            option="--keepout-height",
        ),
        Field(
            "collision",
            "collision",
            "bool",
            "check the robot's arm and tool capsules against fixture, obstacles and floor",
            option="--no-collision",
        ),
        Field(
            "collision_margin_mm",
            "collision_margin_mm",
            "float",
            "smallest clearance allowed between a capsule and anything it may hit [mm]",
            option="--collision-margin",
        ),
    ),
    "objective": (
        Field(
            "kind",
            "objective",
            "str",
            "stability: maximise S_P (the paper's); deviation: minimise the largest lateral "
            "deviation along the seam [mm]",
            option="--objective",
        ),
        Field(
            "min_frequency_margin_pct",
            "min_frequency_margin_pct",
            "float",
            "resonance constraint: every natural frequency at least this far from every "
            "spindle harmonic k = 1…5, at every point [%]; absent: off",
            True,
            "--min-frequency-margin",
        ),
        Field(
            "spindle_rpm",
            "spindle_rpm",
            "float",
            "spindle speed of the resonance constraint [rpm]",
            option="--rpm",
        ),
    ),
    "optimizer": (
        Field("method", "method", "str", "multistart, de, ddpso, pso, spso2011, cmaes, random"),
        Field("seed", "seed", "int", "random seed of the run"),
        Field(
            "budget",
            "budget",
            "int",
            "objective evaluations (placements); absent: the method's own",
            True,
        ),
    ),
}

#: obstacle tables in ``[cell]``: ``[[cell.box]]`` and ``[[cell.cylinder]]``
OBSTACLE_FIELDS: dict[str, tuple[Field, ...]] = {
    "box": (
        Field("name", "name", "str", "unique name, used in the reasons"),
        Field("size", "size", "vector3", "edge lengths along its x, y, z [m] (all > 0)"),
        Field("centre", "centre", "vector3", "centre in the robot base frame [m]"),
        Field("yaw_deg", "yaw", "float", "rotation about the vertical axis [°]", True),
    ),
    "cylinder": (
        Field("name", "name", "str", "unique name, used in the reasons"),
        Field("radius", "radius", "float", "radius [m] (> 0)"),
        Field("height", "height", "float", "height [m] (> 0)"),
        Field("centre", "centre", "vector2", "axis position x, y in the robot base frame [m]"),
        Field("base_z", "base_z", "float", "height of its bottom [m]", True),
    ),
}
#: what the writer puts above each section
SECTION_HELP = {
    "robot": "the robot",
    "seam": "the weld seam and the tool path along it",
    "force": "welding force on the tool, constant in the tool frame",
    "placement": "robot configuration and the continuity rule",
    "bounds": "placement P_w = [x, y, z, A, B, C]: workpiece origin [m], rotations about "
    "z, y, x [°]",
    "cell": "the cell in the robot base frame; obstacles as [[cell.box]] and [[cell.cylinder]]",
    "objective": "what the search optimises, and the resonance constraint (docs/model.md §11)",
    "optimizer": "the search; method settings in [optimizer.settings] (docs/settings.md)",
}


def markdown() -> str:
    """Every case-file field as Markdown tables (``docs/case.md``)."""
    lines = [
        "# Case file fields",
        "",
        "`weldplace case init FILE` writes them with these comments; `--case FILE` reads them.",
        "Generated from `src/weldplace/case/schema.py`",
        "(`python -m weldplace.case.schema > docs/case.md`); a test keeps it current.",
    ]
    tables = [(f"[{n}]", SECTION_HELP[n], f) for n, f in SECTIONS.items()]
    tables += [(f"[[cell.{k}]]", f"a {k} obstacle", f) for k, f in OBSTACLE_FIELDS.items()]
    for title, help, flds in tables:
        lines += ["", f"## {title}", "", help, "", "| key | type | meaning | option |"]
        lines.append("|---|---|---|---|")
        for f in flds:
            kind = f.kind + (", optional" if f.optional else "")
            lines.append(f"| `{f.key}` | {kind} | {f.help} | {f.option and f'`{f.option}`'} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown(), end="")
