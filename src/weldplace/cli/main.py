"""``weldplace`` command line: one group, one module per command."""

from __future__ import annotations

import importlib
import os
import sys

import click

from weldplace.cli import boundary
from weldplace.version import __version__

#: command name → "module:function"; imported only when the command runs (fast start-up)
COMMANDS = {
    "optimize": "weldplace.cli.optimize:optimize",
    "evaluate": "weldplace.cli.evaluate:evaluate",
    "study": "weldplace.cli.study:study",
    "report": "weldplace.cli.report:report",
    "view": "weldplace.cli.report:view",
    "landscape": "weldplace.cli.report:landscape",
    "directions": "weldplace.cli.directions:directions",
    "vibration": "weldplace.cli.vibration:vibration",
    "compensate": "weldplace.cli.compensate:compensate",
    "pareto": "weldplace.cli.pareto:pareto",
    "modes": "weldplace.cli.modes:modes",
    "robot": "weldplace.cli.robot:robot",
    "positioner": "weldplace.cli.positioner:positioner",
    "case": "weldplace.cli.case:case",
    "map": "weldplace.cli.map:map_",
    "export": "weldplace.cli.export:export",
    "seam": "weldplace.cli.seam:seam",
}
#: command name → its short help, as `weldplace --help` lists it without importing the
#: commands (2.4 s of scipy and numba imports); tests/cli check it against each command's own
SUMMARIES = {
    "optimize": "Best placement of the weldment (default method multistart).",
    "evaluate": "S_P and feasibility of one placement.",
    "study": "R runs × methods with the paper's statistics (resumable).",
    "report": "Self-contained HTML report of a results folder.",
    "view": "Interactive 3D view of a results folder (FOLDER/view.html).",
    "landscape": "S_P and feasibility over two placement variables.",
    "directions": "S for feeds ±x, ±y at one TCP (the paper's Section 3.3).",
    "vibration": "Vibration analysis of an accelerometer recording (Section 2).",
    "compensate": "Commanded path that lands on the seam under the welding force.",
    "pareto": "Front of S_P against the largest lateral deviation (NSGA-II).",
    "modes": "Natural frequencies along the seam, safe spindle speeds.",
    "robot": "Robot files: URDF import, stiffness identification, measurement plans.",
    "positioner": "Coordinated weld on a positioner against the static baseline.",
    "case": "Case files: one TOML file for robot, seam, force, cell, optimizer.",
    "map": "S over a plane of TCP positions: where the robot is stiff.",
    "export": "Robot program (KUKA KRL, ABB RAPID, FANUC TP) of a result.",
    "seam": "Seams from CAD: list and draw the edges of a STEP/IGES part.",
}


class _Group(click.Group):
    """Loads commands lazily; `main` is the error boundary (`cli.boundary`)."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(COMMANDS)

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        """The commands with their `SUMMARIES` in full, wrapped (none imported)."""
        with formatter.section("Commands"):
            formatter.write_dl([(name, SUMMARIES[name]) for name in COMMANDS])

    def get_command(self, ctx: click.Context, name: str):
        if name not in COMMANDS:
            return None
        module, attr = COMMANDS[name].split(":")
        return getattr(importlib.import_module(module), attr)

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, False, **extra)
        args = list(sys.argv[1:] if args is None else args)
        debug = "--debug" in args or os.environ.get("WELDPLACE_DEBUG", "") not in ("", "0")
        args = [a for a in args if a != "--debug"]
        try:
            rv = super().main(args, prog_name, complete_var, False, **extra)
        except (Exception, KeyboardInterrupt) as exc:  # the boundary: one line, no traceback
            command = next((a for a in args if a in COMMANDS), "")
            sys.exit(boundary.report(exc, "--json" in args, debug, command))
        sys.exit(rv if isinstance(rv, int) else 0)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="weldplace")
@click.option(
    "--debug", is_flag=True, help="On an unexpected error, print the traceback (anywhere)."
)
def cli(debug: bool = False) -> None:
    """Where to install a weldment so the FSW robot is stiff and stable along the weld.

    Defaults everywhere are the case of Zong et al. (2024): robot fsw-heavy, the paper's
    welding force, configuration front/up/noflip.
    """


def main() -> None:
    cli(prog_name="weldplace")
