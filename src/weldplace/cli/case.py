"""``weldplace case``: the case file (TOML) that every command reads with ``--case``."""

from __future__ import annotations

from pathlib import Path

import click

from weldplace.cli.common import check_writable, emit_json, json_option

#: the commands that take ``--case FILE`` (a test checks this list against the commands)
CASE_COMMANDS = (
    "evaluate",
    "optimize",
    "study",
    "pareto",
    "map",
    "compensate",
    "positioner",
    "modes",
    "landscape",
    "directions",
)


@click.group(
    short_help="Case files: one TOML file for robot, seam, force, cell, optimizer.",
    help="A case file holds everything a command's case options say (robot, seam, force, "
    "configuration, bounds, cell with obstacles and collision, objective, optimizer); pass "
    f"it as --case FILE to {', '.join(CASE_COMMANDS[:-1])} or {CASE_COMMANDS[-1]}. "
    "Options given on the command line override the file; docs/case.md lists every field.",
)
def case() -> None:
    pass


@case.command(short_help="Write a commented default case file.")
@click.argument(
    "file",
    type=click.Path(dir_okay=False, path_type=Path),
    default=Path("case.toml"),
    required=False,
)
@click.option("--force", is_flag=True, help="Overwrite FILE if it exists.")
@json_option
def init(file, force, as_json):
    """Write FILE (default case.toml): the built-in default case, every field commented
    with its meaning and unit. It loads back to exactly the default."""
    from weldplace.case.file import case_text
    from weldplace.io import write_text_atomic

    check_writable(file, "FILE", False)
    if file.exists() and not force:
        raise click.BadParameter(f"{file} exists (use --force to overwrite)", param_hint="FILE")
    write_text_atomic(file, case_text(title="the built-in default (the paper's case)"))
    if as_json:
        emit_json({"case": str(file)})
        return
    click.echo(f"written {file}: edit it, then run e.g. weldplace optimize --case {file}")
