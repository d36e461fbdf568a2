"""``weldplace --help`` lists every command with its summary (`cli.main.SUMMARIES`, each
command's own short help) without importing the commands."""

import subprocess
import sys

import click
from click.testing import CliRunner

from weldplace.cli.main import COMMANDS, SUMMARIES, cli


def test_summaries_are_the_commands_own_short_help():
    assert list(SUMMARIES) == list(COMMANDS)
    ctx = click.Context(cli)
    for name in COMMANDS:
        assert SUMMARIES[name] == cli.get_command(ctx, name).get_short_help_str(limit=1000), name


def test_group_help_lists_every_summary_in_full():
    text = " ".join(CliRunner().invoke(cli, ["--help"]).output.split("Commands:")[1].split())
    for name in COMMANDS:
        assert f"{name} {SUMMARIES[name]}" in text, name
    assert "..." not in text  # none cut short


def test_group_help_imports_no_command():
    code = (
        "import sys; from weldplace.cli.main import cli\n"
        "try:\n    cli(['--help'])\nexcept SystemExit:\n    pass\n"
        "print(sorted(m for m in sys.modules if m.startswith(('weldplace.cli.', 'scipy', "
        "'numba'))))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = eval(out.stdout.strip().splitlines()[-1])
    assert loaded == ["weldplace.cli.boundary", "weldplace.cli.main"], loaded
