import json

import numpy as np
import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli

PLACEMENT = ["1.8", "0", "0.3", "0", "0", "0"]


def run(*args):
    return CliRunner().invoke(cli, list(args))


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    from tests.vibration.test_recording import signal, write_csv

    path = tmp_path_factory.mktemp("rec") / "r.csv"
    write_csv(path, *signal())
    return [str(path), "--window", "a", "0", "1", "--window", "b", "1", "2"]


@pytest.fixture(scope="module")
def modes_json(tmp_path_factory):
    path = tmp_path_factory.mktemp("modes") / "modes.json"
    res = run("modes", "--placement", *PLACEMENT, "--spacing", "40", "--json")
    assert res.exit_code == 0, res.output
    path.write_text(res.stdout)  # the same document as modes.json of --out
    return path


def test_spectrum_marks_the_predicted_modes(tmp_path, modes_json, recording):
    res = run("vibration", *recording, "--modes", str(modes_json), "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    saved = json.loads(modes_json.read_text())
    assert doc["predicted_modes"]["f_min_hz"] == saved["f_min_hz"]
    assert doc["predicted_modes"]["placement"] == saved["placement"]


def test_spectrum_figure_shades_each_mode():
    from weldplace.plots.vibration import spectrum_figure

    f = np.linspace(0, 100, 201)
    spectra = {"w": (f, np.ones((201, 3)))}
    modes = {"f_min_hz": [5.0, 7.0, 22.0], "f_max_hz": [6.0, 8.0, 26.0]}
    fig = spectrum_figure(spectra, 50.0, modes=modes)
    assert len(spectrum_figure(spectra, 50.0).axes[0].patches) == 0
    spans = fig.axes[0].patches  # the figure draws no other patches
    assert len(spans) == 3 and "predicted modes" in fig.axes[0].get_legend_handles_labels()[1]


def test_modes_recomputed_from_an_optimize_result(tmp_path, modes_json, recording):
    saved = json.loads(modes_json.read_text())
    result = tmp_path / "result.json"  # as optimize writes it: placement and problem
    result.write_text(json.dumps({"placement": saved["placement"], "problem": saved["problem"]}))
    doc = json.loads(run("vibration", *recording, "--modes", str(result), "--json").stdout)
    np.testing.assert_allclose(doc["predicted_modes"]["f_max_hz"], saved["f_max_hz"], rtol=1e-12)


@pytest.mark.parametrize(
    "text, what",
    [
        ("{", "damaged results file"),
        ('{"a": 1}', "no placement"),
        ('{"placement": [1, 0, 0.5, 0, 0, 0]}', "problem"),
        ('{"placement": [1], "f_min_hz": [5], "f_max_hz": [6]}', "placement: must be 6"),
        (
            '{"placement": [1, 0, 0.5, 0, 0, "abc"], "f_min_hz": [5], "f_max_hz": [6]}',
            "placement: must be 6",
        ),
        (
            '{"placement": [1, 0, 0.5, 0, 0, 0], "f_min_hz": [5], "f_max_hz": "x"}',
            "f_min_hz / f_max_hz",
        ),
    ],
)
def test_bad_results_file(tmp_path, text, what):
    path = tmp_path / "r.json"
    path.write_text(text)
    msg = assert_clean_error(run("vibration", "--demo", "--modes", str(path), "--json"), 2)
    assert what in msg and str(path) in msg


def test_an_unweldable_result_names_the_file_not_an_option(tmp_path, modes_json, recording):
    """A results file whose placement the robot cannot weld named ``--placement``, an
    option ``vibration`` does not have: the message names the file's placement."""
    doc = json.loads(modes_json.read_text())
    del doc["f_min_hz"], doc["f_max_hz"]  # recomputed from placement and problem
    doc["placement"] = [2.9, 0.0, 2.0, 0.0, 0.0, 0.0]
    path = tmp_path / "result.json"
    path.write_text(json.dumps(doc))
    msg = assert_clean_error(run("vibration", *recording, "--modes", str(path), "--json"), 2)
    assert f"{path}: placement: the robot reaches no seam point" in msg
    assert "--placement" not in msg.split("—")[0]
