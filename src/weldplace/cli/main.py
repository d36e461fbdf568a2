"""``weldplace`` command line: one group, one module per command."""

from __future__ import annotations

import importlib

import click

from weldplace import __version__
from weldplace.errors import WeldplaceError

#: command name → "module:function"; imported only when the command runs (fast start-up)
COMMANDS = {
    "optimize": "weldplace.cli.optimize:optimize",
    "evaluate": "weldplace.cli.evaluate:evaluate",
    "study": "weldplace.cli.study:study",
    "report": "weldplace.cli.report:report",
    "landscape": "weldplace.cli.report:landscape",
    "directions": "weldplace.cli.directions:directions",
    "vibration": "weldplace.cli.vibration:vibration",
}


class _Group(click.Group):
    """Loads commands lazily and turns every deliberate weldplace error into a one-line
    message and exit code 1."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(COMMANDS)

    def get_command(self, ctx: click.Context, name: str):
        if name not in COMMANDS:
            return None
        module, attr = COMMANDS[name].split(":")
        return getattr(importlib.import_module(module), attr)

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except WeldplaceError as exc:
            raise click.ClickException(str(exc)) from None


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="weldplace")
def cli() -> None:
    """Where to install a weldment so the FSW robot is stiff and stable along the weld.

    Defaults everywhere are the case of Zong et al. (2024): robot fsw-heavy, the paper's
    welding force, configuration front/up/noflip.
    """


def main() -> None:
    cli(prog_name="weldplace")
