"""Options and output helpers shared by the commands."""

from __future__ import annotations

import contextlib
import json
import math
import sys
import threading
from pathlib import Path

import click

from weldplace.robot.ik import CONFIGURATIONS, DEFAULT_CONFIGURATION
from weldplace.robot.model import DEFAULT_ROBOT, Robot, load_robot
from weldplace.stability.indices import PAPER_FORCE, WeldForce

robot_option = click.option(
    "--robot",
    "robot_spec",
    default=DEFAULT_ROBOT,
    show_default=True,
    metavar="NAME|FILE",
    help="Built-in robot name or a robot TOML file.",
)
json_option = click.option(
    "--json", "as_json", is_flag=True, help="Print one JSON object on stdout and nothing else."
)
tilt_option = click.option(
    "--tilt",
    type=float,
    default=0.0,
    show_default=True,
    metavar="DEG",
    help="Tool tilt: the spindle top leans toward the feed [°].",
)
config_option = click.option(
    "--config",
    "configuration",
    type=click.Choice(CONFIGURATIONS),
    default=DEFAULT_CONFIGURATION,
    show_default=True,
    help="Robot configuration: shoulder/elbow/wrist.",
)


def out_option(help: str, default: Path | None = None):
    """--out DIR (a folder, created when written)."""
    return click.option(
        "--out",
        "out_dir",
        type=click.Path(file_okay=False, path_type=Path),
        default=default,
        show_default=default is not None,
        metavar="DIR",
        help=help,
    )


def force_options(f):
    """--fd, --fr, --fl: the welding force components [N]."""
    for name, attr, helptext in reversed(
        [
            ("--fd", "F_d", "Axial force along the tool axis [N]."),
            ("--fr", "F_r", "Forward resistance, against the feed [N]."),
            ("--fl", "F_l", "Lateral force [N]."),
        ]
    ):
        f = click.option(
            name,
            attr,
            type=float,
            default=getattr(PAPER_FORCE, attr),
            show_default=True,
            metavar="N",
            help=helptext,
        )(f)
    return f


def make_force(F_d: float, F_r: float, F_l: float) -> WeldForce:
    values = {"--fd": F_d, "--fr": F_r, "--fl": F_l}
    for name, v in values.items():
        if not math.isfinite(v):
            raise click.BadParameter(f"must be finite, got {v}", param_hint=name)
    if math.hypot(F_d, F_r, F_l) == 0.0:
        raise click.BadParameter("the welding force must not be zero", param_hint="--fd/--fr/--fl")
    return WeldForce(F_d=F_d, F_r=F_r, F_l=F_l)


def get_robot(spec: str) -> Robot:
    return load_robot(spec)


def emit_json(obj: dict) -> None:
    sys.stdout.write(json.dumps(obj, indent=2, allow_nan=False) + "\n")


@contextlib.contextmanager
def compile_notice(seconds: float = 2.0):
    """Tell the user, on stderr, why the first run on a machine pauses (numba compiles the
    objective once, then loads it from the on-disk cache)."""
    timer = threading.Timer(
        seconds,
        lambda: click.echo(
            "compiling the objective for this machine (first run only, about 30 s)...", err=True
        ),
    )
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
