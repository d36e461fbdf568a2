"""Programs from templates (jinja2): the package's ``templates/`` or a folder of the user's
with files of the same names, which take their place (docs/export.md §Templates)."""

from __future__ import annotations

import textwrap
from pathlib import Path

import jinja2
import numpy as np

from weldplace.errors import ExportError
from weldplace.export.frames import abc_deg, num, xyz_mm
from weldplace.export.path import WeldPath
from weldplace.robot.controller import convention
from weldplace.version import __version__

#: the template values a user's template may use besides the post's (`context`)
NUMBERS = {
    "tool_no": 1,
    "base_no": 1,
    "uframe_no": 1,
    "utool_no": 1,
    "pr_no": 90,
    "machine_no": 2,
    "ptp_velocity_pct": 10,
    "approach_speed_pct": 10,
    "approach_speed": "v100",
    "weld_zone": "z1",
}


def environment(templates: Path | None) -> jinja2.Environment:
    loaders = [jinja2.PackageLoader("weldplace.export", "templates")]
    if templates is not None:
        if not Path(templates).is_dir():
            raise ExportError(f"--templates {templates}: not a folder")
        loaders.insert(0, jinja2.FileSystemLoader(str(templates)))
    return jinja2.Environment(
        loader=jinja2.ChoiceLoader(loaders),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        autoescape=False,
    )


def _pose_text(T: np.ndarray) -> str:
    x, y, z = (num(v, 3) for v in xyz_mm(T))
    a, b, c = (num(v, 4) for v in abc_deg(T))
    return f"x {x} y {y} z {z} mm, A {a} B {b} C {c} deg"


def header(path: WeldPath, post: str, folder: bool = True) -> list[str]:
    """What a program states first: its source, the frames, the joint convention and the
    process values (docs/export.md)."""
    s, pr, robot = path.source, path.process, path.robot
    conv = convention(robot)
    if conv == "controller":
        coupled = ", J3 from the horizontal" if robot.j2_j3_coupled else ""
        joints = f"the robot file's controller convention (direction, zero{coupled})"
    else:
        joints = "the model's (the robot file gives no direction/zero)"
    lines = [
        f"weldplace {__version__}, post {post}: the {s['path']} of {s['kind']} folder"
        + (f" {s['folder']}" if folder else ""),
    ]
    if path.n_seams < 2:
        lines.append(
            f"seam {s['seam']} ({s['points']} points), robot {s['robot']}, configuration "
            f"{path.configuration}"
        )
    else:  # a part: its seams in weld order, each with its own configuration
        lines.append(f"{s['seam']} in weld order ({s['points']} points), robot {s['robot']}")
        lines += [
            f"seam {k}: {r['label']} ({r['seam']}, {r['points']} points), configuration "
            f"{path.seam_configuration(k)}"
            for k, r in enumerate(s["seams"], start=1)
        ]
    lines += [
        f"joint angles: {joints}",
        f"tool (in the flange = the model's frame 6): {_pose_text(robot.tool)}",
    ]
    co = path.coordination
    if co is None:
        lines.append(
            "base: the workpiece frame of the placement in the robot base frame "
            f"(WORLD = ROBROOT): {_pose_text(path.base_data)}"
        )
    else:
        axes = ", ".join(f"E{i + 1} = {n}" for i, n in enumerate(co.axis_names))
        lines += [
            f"coordinated motion: the base rides on positioner {co.name} ({axes}, deg)",
            f"base: the mount on the positioner's faceplate: {_pose_text(co.mount)}",
            f"positioner base in the robot base frame: {_pose_text(co.T_base)}",
        ]
    lines.append(
        f"process: feed {pr.feed_rate_mm_s:g} mm/s, plunge {pr.plunge_depth_mm:g} mm at "
        f"{pr.plunge_speed_mm_s:g} mm/s, dwell {pr.dwell_s:g} s, approach {pr.approach_mm:g} mm, "
        f"retract {pr.retract_mm:g} mm, spindle {pr.spindle_rpm:g} rpm"
    )
    return lines


def render(path: WeldPath, post, templates: Path | None = None) -> dict[str, str]:
    """File name → text of the program ``path`` for vendor module ``post``."""
    env = environment(templates)
    pr = path.process
    base = {
        "name": path.name,
        "post": post.NAME,
        "header": header(path, post.NAME),
        "process": {k: getattr(pr, k) for k in pr.__dataclass_fields__},
        "coordinated": path.coordination is not None,
        "n_ext": path.ext.shape[1],
        "machine": "" if path.coordination is None else path.coordination.name,
        "mech_unit": "STN1",
        "base_note": "the workpiece frame in WORLD"
        if path.coordination is None
        else "the mount, relative to the positioner's faceplate",
        "coord": " COORD" if path.coordination is not None else "",
        "joints": False,
        **NUMBERS,
        **post.context(path),
    }
    for i, p in enumerate(base["points"]):  # what every post's targets share
        p |= {
            "seam": int(path.seam[i]),
            "seam_note": path.seam_note(i),
            "last_weld": path.last_weld(i),
        }
    if post.NAME == "fanuc-tp":  # TP comments are short: one fact a line
        short = header(path, post.NAME, folder=False)
        base["header"] = [w for line in short for w in _wrap(line, 29)]
    out = {}
    for key, pattern in post.FILES.items():
        tname, _, flag = key.partition("|")
        try:
            text = env.get_template(tname).render({**base, **({flag: True} if flag else {})})
        except jinja2.TemplateError as exc:
            raise ExportError(
                f"template {tname}: {exc}", "fix the template (docs/export.md)"
            ) from None
        out[pattern.format(name=path.name)] = text
    return out


def _wrap(text: str, width: int) -> list[str]:
    return textwrap.wrap(text, width) or [""]
