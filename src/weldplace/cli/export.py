"""``weldplace export``: a robot program (KUKA KRL, ABB RAPID, FANUC TP) from a results
folder (docs/export.md)."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import click

from weldplace.case.schema import OPTION_FIELDS
from weldplace.cli.common import compile_notice, emit_json, json_option, out_option
from weldplace.cli.options import field_option
from weldplace.export import POSTS, build, default_out, write
from weldplace.export.checks import WRIST_MARGIN_DEG
from weldplace.export.path import Process
from weldplace.objective.spec import PROCESS_FIELDS

#: the case fields an option of this command may set (the folder's case gives the rest)
OVERRIDES = (*PROCESS_FIELDS, "spindle_rpm")


def _process_options(f):
    for attr in reversed(OVERRIDES):
        f = field_option(attr, default=None, note="Default: the folder's case.")(f)
    return f


@click.command(short_help="Robot program (KUKA KRL, ABB RAPID, FANUC TP) of a result.")
@click.argument("folder", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option(
    "--post",
    type=click.Choice(tuple(POSTS)),
    required=True,
    help="The controller language: KUKA KRL (.src + .dat), ABB RAPID (.mod), "
    "FANUC TP (.ls, and _J.ls in joint representation).",
)
@click.option(
    "--compensated",
    is_flag=True,
    help="Export the compensated commanded path (compensated_points.csv) of a "
    "run or compensate folder; refused, with the reason, where it has none.",
)
@click.option(
    "--name",
    default=None,
    metavar="NAME",
    help="Program name (letters, digits, _; a letter first). Default: wp_SEAM.",
)
@field_option(
    "joint_margin_deg",
    default=None,
    note="Here: a target this close to a robot-file limit is named. Default: the folder's case.",
)
@click.option(
    "--wrist-margin",
    type=click.FloatRange(0.0, 90.0),
    default=WRIST_MARGIN_DEG,
    show_default=True,
    metavar="DEG",
    help="A target with joint 5 this close to 0° or ±180° (the wrist singularity) is named.",
)
@click.option(
    "--warn",
    is_flag=True,
    help="Write the program despite what the checks name (a configuration change "
    "or wrist flip in a linear move, a joint near its limit, a point near the "
    "wrist singularity); they are printed and recorded in export.json.",
)
@click.option(
    "--templates",
    type=click.Path(exists=True, file_okay=False, path_type=Path),
    default=None,
    metavar="DIR",
    help="Folder of templates that replace the package's of the same name (docs/export.md).",
)
@_process_options
@out_option("Write the program files and export.json here. Default: FOLDER/programs/POST.")
@json_option
def export(
    folder,
    post,
    compensated,
    name,
    joint_margin_deg,
    wrist_margin,
    warn,
    templates,
    out_dir,
    as_json,
    **process,
):
    """Write a robot program of FOLDER (a run, compensate or positioner folder): a joint
    move to an approach point above the start carrying the configuration, the plunge,
    a dwell, the weld along the seam at the feed rate, the retract ([process] of the
    folder's case, or the options here). Of a part (several seams) one program welds
    them in order, each seam so, in its own configuration.

    Targets are the forward kinematics of the recorded joint angles, in the workpiece
    frame (KUKA BASE, ABB wobjdata, FANUC UFRAME) with the robot file's tool; a positioner
    run carries its axes as external axes in a base coupled to the positioner.
    Configuration data follow docs/export.md. Nothing is written when a check fails.
    """
    from weldplace import results

    res = results.open(folder)
    given = {}
    for attr in OVERRIDES:
        value = process[OPTION_FIELDS[attr].param_name]
        if value is not None:
            given[attr] = value
    proc = Process.of(replace(res.spec, **given))
    if name is not None:
        _check_name(name)
    with compile_notice():
        path, texts, warnings = build(
            res,
            post,
            compensated=compensated,
            process=proc,
            name=name,
            joint_margin_deg=joint_margin_deg,
            wrist_margin_deg=wrist_margin,
            warn=warn,
            templates=templates,
        )
    out = default_out(folder, post) if out_dir is None else out_dir
    record = write(out, path, post, texts, warnings)
    doc = {**record, "files": [str(Path(out) / f) for f in record["files"]], "out": str(out)}
    if as_json:
        emit_json(doc)
        return
    for w in warnings:
        click.echo(f"warning: {w}", err=True)
    if path.n_seams > 1:  # a part: its seams in weld order
        click.echo(f"{post}: {len(path.q)} targets ({path.source['path']}, {path.n_seams} seams)")
        for s in record["seams"]:
            click.echo(
                f"  {s['label']}: {s['points']} points, {s['configuration']}, targets "
                f"{s['first_target'] + 1}-{s['last_target'] + 1}"
            )
    else:
        click.echo(f"{post}: {len(path.q)} targets ({path.source['path']}, {path.configuration})")
    click.echo("written  " + ", ".join(doc["files"]))


def _check_name(name: str) -> None:
    if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,23}", name):
        raise click.BadParameter(
            f"{name!r}: a letter, then up to 23 letters, digits or _", param_hint="--name"
        )
