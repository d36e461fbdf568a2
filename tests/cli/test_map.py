"""``weldplace map``: files, the JSON contract, --case, and clean refusals."""

import csv
import json

import numpy as np
import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli
from weldplace.objective.codes import Failure
from weldplace.results.map import read_map
from weldplace.stability.directions import BENCH_S


def run(*args):
    return CliRunner().invoke(cli, ["map", *args])


def test_files_json_and_summary(tmp_path):
    out = tmp_path / "m"
    res = run("--grid", "21", "--feed", "-x", "--out", str(out), "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)  # one object, nothing else on stdout
    assert sorted(p.name for p in out.iterdir()) == ["map.csv", "map.json", "map.png", "map.svg"]
    assert doc["files"] == [str(out / f) for f in ("map.json", "map.csv", "map.png", "map.svg")]
    m = read_map(out / "map.json")
    raw = json.loads((out / "map.json").read_text())
    assert raw["kind"] == "workspace_map" and raw["axes"] == ["x", "y"]
    assert raw["settings"]["level_m"] == 0.7 and raw["settings"]["n"] == 21
    assert raw["settings"]["force_N"] == [4842.58, 899.8, 1350.87]
    assert doc["bench_S"] == pytest.approx(BENCH_S["-x"], abs=1e-4)
    assert doc["bench_S"] == m.bench["S"]["-x"]
    assert doc["feasible_fraction"] == pytest.approx(np.isfinite(m.S).mean())
    assert doc["S_max"] == pytest.approx(np.nanmax(m.S), rel=1e-5)
    assert sum(doc["counts"].values()) == 21 * 21
    with open(out / "map.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["x_mm", "y_mm", "z_mm", "S", "reason", "configuration"]
    assert len(rows) == 21 * 21
    ok = [r for r in rows if r["reason"] == "ok"]
    assert len(ok) == int(np.isfinite(m.S).sum()) and all(r["S"] for r in ok)
    assert all(r["S"] == "" for r in rows if r["reason"] != "ok")
    best = max(ok, key=lambda r: float(r["S"]))
    assert [float(best[k]) for k in ("x_mm", "y_mm", "z_mm")] == pytest.approx(doc["S_max_tcp_mm"])


def test_human_output_and_xz_plane(tmp_path):
    res = run("--plane", "xz", "--y", "-2.1", "--grid", "15", "--out", str(tmp_path / "m"))
    assert res.exit_code == 0, res.output
    assert "feasible" in res.stdout and "S max" in res.stdout and "bench" in res.stdout
    m = read_map(tmp_path / "m" / "map.json")
    assert m.plane == "xz" and m.level == -2.1 and m.v[0] == 0.0


def test_case_file_obstacle_and_tilt(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text(
        "[seam]\ntilt_deg = 5.0\n[cell]\nkeepout_radius = 0.5\n"
        '[[cell.box]]\nname = "column"\nsize = [0.6, 0.6, 2.5]\ncentre = [1.5, 1.5, 1.25]\n'
    )
    res = run("--case", str(case), "--grid", "30", "--out", str(tmp_path / "m"), "--json")
    assert res.exit_code == 0, res.output
    m = read_map(tmp_path / "m" / "map.json")
    assert m.tilt_deg == 5.0
    cell = m.settings["cell"]
    assert cell["keepout_radius"] == 0.5 and cell["obstacles"][0]["name"] == "column"
    inside = (np.abs(m.u - 1.5) < 0.25)[None, :] & (np.abs(m.v - 1.5) < 0.25)[:, None]
    assert inside.any() and np.all(m.reason[inside] == Failure.CELL)  # in the column
    res = run("--case", str(case), "--tilt", "0", "--grid", "4", "--out", str(tmp_path / "n"))
    assert res.exit_code == 0, res.output
    assert read_map(tmp_path / "n" / "map.json").tilt_deg == 0.0  # the option wins


@pytest.mark.parametrize(
    "args, where",
    [
        (["--grid", "0"], "--grid"),
        (["--grid", "1001"], "--grid"),
        (["--plane", "xz", "--z", "0.5"], "--z"),
        (["--y", "-1"], "--y"),
        (["--feed", "+z"], "--feed"),
        (["--z", "nan"], "--z"),
        (["--tilt", "inf"], "--tilt"),
        (["--u-range", "1", "1"], "--u-range"),
        (["--v-range", "0", "inf"], "--v-range"),
        (["--fd", "0", "--fr", "0", "--fl", "0"], "force"),
    ],
)
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, args, where):
    out = tmp_path / "m"
    grid = [] if "--grid" in args else ["--grid", "5"]
    res = run(*args, *grid, "--out", str(out), "--json")
    line = assert_clean_error(res)
    assert where in line
    assert not out.exists()


def test_a_failure_while_drawing_leaves_nothing(tmp_path, monkeypatch):
    import weldplace.plots.workspace as plot

    def broken(*_a, **_k):
        raise RuntimeError("no fonts")

    monkeypatch.setattr(plot, "workspace_figure", broken)
    res = run("--grid", "5", "--out", str(tmp_path / "m"))
    assert_clean_error(res, as_json=False)
    assert not (tmp_path / "m").exists()


def test_help_names_units_and_the_default_folder():
    res = run("--help")
    assert res.exit_code == 0
    text = " ".join(res.output.split())
    assert "N/µm" in text and "[m]" in text and "[default: map]" in text
