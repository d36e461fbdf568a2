"""Options and output helpers shared by the commands."""

from __future__ import annotations

import contextlib
import math
import os
import sys
import threading
from pathlib import Path

import click

from weldplace.files import dump_json
from weldplace.robot.ik import CONFIGURATIONS, DEFAULT_CONFIGURATION
from weldplace.robot.model import DEFAULT_ROBOT, Robot, load_robot
from weldplace.stability.indices import FORCE_RANGE, PAPER_FORCE, TORQUE_LIMIT, WeldForce

robot_option = click.option(
    "--robot",
    "robot_spec",
    default=DEFAULT_ROBOT,
    show_default=True,
    metavar="NAME|FILE",
    help="Built-in robot name or a robot TOML file.",
)


class Finite(click.FloatRange):
    """A float option that must be a finite number (and inside the range, if given)."""

    name = "float"

    def convert(self, value, param, ctx):
        rv = click.types.FloatParamType.convert(self, value, param, ctx)
        if not math.isfinite(rv):
            self.fail(f"must be a finite number, got {value!r}", param, ctx)
        return super().convert(rv, param, ctx)

    def _describe_range(self) -> str:
        # click would print "x<=None" in --help for a range with neither end
        return "" if self.min is None and self.max is None else super()._describe_range()


FINITE = Finite()
POSITIVE = Finite(min=0.0, min_open=True)
NON_NEGATIVE = Finite(min=0.0)
#: seeds numpy accepts: non-negative, 32 bits (SeedSequence entropy)
SEED = click.IntRange(0, 2**32 - 1)

placement_option = click.option(
    "--placement",
    type=FINITE,
    nargs=6,
    required=True,
    metavar="X Y Z A B C",
    help="Workpiece origin in the base frame [m] and rotations A, B, C about z, y, x [°]: "
    "T_w = Trans(x, y, z) · Rz(A) · Ry(B) · Rx(C).",
)
json_option = click.option(
    "--json", "as_json", is_flag=True, help="Print one JSON object on stdout and nothing else."
)
tilt_option = click.option(
    "--tilt",
    type=Finite(-45.0, 45.0),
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
        callback=lambda _ctx, _param, value: check_writable(value, "--out", True) or value,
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
            type=FINITE,
            default=getattr(PAPER_FORCE, attr),
            show_default=True,
            metavar="N",
            help=helptext,
        )(f)
    return f


torque_option = click.option(
    "--torque",
    type=Finite(-TORQUE_LIMIT, TORQUE_LIMIT),
    default=0.0,
    show_default=True,
    metavar="N·m",
    help="Spindle reaction torque about the tool axis (+ about the axis into the "
    "workpiece) [N·m], for the deflection (docs/model.md §9).",
)


def make_force(F_d: float, F_r: float, F_l: float) -> WeldForce:
    values = {"--fd": F_d, "--fr": F_r, "--fl": F_l}
    for name, v in values.items():
        if not math.isfinite(v):
            raise click.BadParameter(f"must be finite, got {v}", param_hint=name)
    norm = math.hypot(F_d, F_r, F_l)
    if norm == 0.0:
        raise click.BadParameter(
            "the welding force must not be zero: the stability index needs its direction "
            "(a spindle torque alone does not give one)",
            param_hint="--fd/--fr/--fl",
        )
    if not FORCE_RANGE[0] <= norm <= FORCE_RANGE[1]:
        raise click.BadParameter(
            f"|F| = {norm:g} N lies outside [{FORCE_RANGE[0]:g}, {FORCE_RANGE[1]:g}] N "
            "(FSW forces: about 1e3 to 1e5 N)",
            param_hint="--fd/--fr/--fl",
        )
    return WeldForce(F_d=F_d, F_r=F_r, F_l=F_l)


def get_robot(spec: str) -> Robot:
    return load_robot(spec)


def emit_json(obj: dict) -> None:
    """Print ``obj`` as strict JSON: a non-finite number becomes null with a note beside it."""
    sys.stdout.write(dump_json(obj) + "\n")


def check_writable(path: Path | None, option: str, folder: bool) -> None:
    """Refuse, before any work, an output path that cannot be created or written.

    The nearest existing ancestor must be a writable folder; ``path`` itself, when it
    exists, must be a folder (``folder``) or a file.
    """
    if path is None:
        return
    if path.exists():
        if folder != path.is_dir():
            what = "a file" if folder else "a folder"
            raise click.BadParameter(f"{path} is {what}", param_hint=option)
        target = path if folder else path.parent
    elif not folder and not path.parent.is_dir():
        raise click.BadParameter(
            f"folder {path.parent} does not exist: create it first", param_hint=option
        )
    else:
        target = path.parent
        while not target.exists() and target != target.parent:
            target = target.parent
        if not target.is_dir():
            raise click.BadParameter(
                f"cannot create {path}: {target} is a file, not a folder", param_hint=option
            )
    if not os.access(target, os.W_OK | os.X_OK):
        raise click.BadParameter(f"{target} is not writable", param_hint=option)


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
