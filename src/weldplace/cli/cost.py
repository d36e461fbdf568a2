"""The run-cost rule of the commands that search (optimize, study, pareto): an estimate
said before the work (`study.cost`), and runs past the cap refused unless ``--yes``."""

from __future__ import annotations

import sys

import click

from weldplace.study.cost import CAP_S, CostEstimate, check_cost, duration

yes_option = click.option(
    "--yes",
    "long_ok",
    is_flag=True,
    help=f"Start a run estimated to take more than {duration(CAP_S)} (refused without this "
    "flag). The estimate, a short timing of the case × the evaluations asked for, is shown "
    "on stderr before the work starts.",
)


def announce_cost(estimate: CostEstimate, options: str, long_ok: bool) -> None:
    """Refuse a run past the cap (one line naming ``options``) unless ``long_ok``; else
    say the estimate on stderr where someone watches or the run is long."""
    check_cost(estimate, options, "--yes", long_ok)
    if sys.stderr.isatty() or estimate.long:
        click.echo(f"estimate   {estimate.text()}", err=True)
