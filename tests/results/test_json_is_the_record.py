"""Issue #21 (6): ``--json`` of every command with ``--out`` prints the same record as its
results file — the file's keys and values, its file names as paths under ``--out``
(`results.common.printed`), plus ``out``."""

import json

import pytest
from click.testing import CliRunner

from weldplace.cli.main import cli
from weldplace.results import compensate, map, modes, pareto, positioner, run, study
from weldplace.results.common import printed

P = ["1.54", "0", "0.56", "0", "-35.7", "-18.2"]
#: command, its arguments, the record file, the record's keys that name files of the folder
COMMANDS = {
    "optimize": (["--spacing", "40", "--budget", "300"], run.RESULT_FILE, run.PATH_KEYS),
    "compensate": (
        ["--spacing", "40", "--placement", *P],
        compensate.RESULT_FILE,
        ("points_file",),
    ),
    "pareto": (
        "--spacing 40 --pop 8 --generations 2 --samples 10 --no-extremes".split(),
        pareto.RESULT_FILE,
        ("files",),
    ),
    "map": (["--grid", "4"], map.RESULT_FILE, ("files",)),
    "positioner": (
        "--spacing 40 --grid-step 15 --budget 2000 --base 1.6 0 0.7 -117.1".split(),
        positioner.RESULT_FILE,
        (),
    ),
    "modes": (["--spacing", "40", "--placement", *P], modes.RESULT_FILE, ()),
    "study": (
        "--spacing 40 --methods random --runs 2 --budget 100 --jobs 1".split(),
        study.STATS_FILE,
        (),
    ),
}


@pytest.mark.parametrize("command", list(COMMANDS))
def test_json_equals_the_results_file(tmp_path, command):
    args, name, paths = COMMANDS[command]
    out = tmp_path / command
    res = CliRunner().invoke(cli, [command, *args, "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    shown = json.loads(res.stdout)
    record = json.loads((out / name).read_text())
    assert shown == printed(record, out, paths)
    assert set(shown) - set(record) == {"out"}


def test_optimize_json_has_the_run_record():
    """The keys result.json had and --json lacked (issue #21)."""
    res = CliRunner().invoke(cli, ["optimize", "--spacing", "40", "--budget", "300", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    for key in ("stop", "message", "nit", "settings", "history", "problem", "version"):
        assert key in doc
