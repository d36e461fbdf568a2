"""``weldplace`` command line: one group, one module per command."""

from __future__ import annotations

import click

from weldplace import __version__
from weldplace.errors import WeldplaceError


class _Group(click.Group):
    """Turns every deliberate weldplace error into a one-line message and exit code 1."""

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


def _register() -> None:
    from weldplace.cli.directions import directions
    from weldplace.cli.evaluate import evaluate
    from weldplace.cli.optimize import optimize
    from weldplace.cli.report import landscape, report
    from weldplace.cli.study import study
    from weldplace.cli.vibration import vibration

    cli.add_command(directions)
    cli.add_command(evaluate)
    cli.add_command(optimize)
    cli.add_command(study)
    cli.add_command(vibration)
    cli.add_command(report)
    cli.add_command(landscape)


_register()


def main() -> None:
    cli(prog_name="weldplace")
