"""compensate and modes on a whole part (issue #26, docs/multiseam.md): every seam at the
part's one placement, each equal to the single-seam command on that seam alone."""

import csv
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace import results
from weldplace.cli.main import cli
from weldplace.errors import StudyError

DATA = Path(__file__).parents[2] / "benchmarks" / "data" / "multiseam"
CASE = DATA / "panel3.toml"
SEAMS = [("front", "panel3-1.csv"), ("side", "panel3-2.csv"), ("back", "panel3-3.csv")]
#: panel3's best known placement (best_known.json): feasible for all three seams
X = [str(v) for v in json.loads((DATA / "best_known.json").read_text())["panel3"]["placement"]]
COARSE = ("--spacing", "40")


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def _rows(path: Path) -> list[dict]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def part_comp(tmp_path_factory):
    out = tmp_path_factory.mktemp("pc") / "c"
    res = run("compensate", "--case", CASE, *COARSE, "--placement", *X, "--out", out, "--json")
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout), out


@pytest.fixture(scope="module")
def alone_comp(tmp_path_factory):
    """Each seam by the plain single-seam command at the same placement."""
    out = []
    for k, (_label, name) in enumerate(SEAMS, start=1):
        d = tmp_path_factory.mktemp(f"alone{k}")
        res = run("compensate", "--seam", DATA / name, *COARSE, "--placement", *X,
                  "--out", d, "--json")  # fmt: skip
        assert res.exit_code == 0, res.output
        out.append((json.loads(res.stdout), d))
    return out


def test_compensate_part_equals_each_seam_alone(part_comp, alone_comp):
    doc, out = part_comp
    assert doc["n_seams"] == 3 and [s["label"] for s in doc["seams"]] == [s for s, _ in SEAMS]
    rows = _rows(out / "compensated_points.csv")
    assert next(iter(rows[0])) == "seam"
    keys = ("residual_before_mm", "residual_after_mm", "max_lateral_before_mm",
            "max_lateral_after_mm", "iterations", "feasible", "configuration")  # fmt: skip
    for k, (s, (alone, d)) in enumerate(zip(doc["seams"], alone_comp, strict=True), start=1):
        assert "seams" not in alone  # one seam: today's record
        for key in keys:  # the same numbers: the same computation on the same seam
            assert s[key] == alone[key], (k, key)
        mine = [{c: v for c, v in r.items() if c != "seam"} for r in rows if r["seam"] == str(k)]
        theirs = _rows(d / "compensated_points.csv")
        assert len(mine) == s["n_points"] == len(theirs)
        assert mine == theirs  # the same commanded path, digit for digit
    # the part's keys: the largest over its seams (the single-seam contract's keys)
    for key in ("residual_before_mm", "residual_after_mm", "max_lateral_after_mm"):
        assert doc[key] == max(a[key] for a, _ in alone_comp)
    assert doc["feasible"] is True and doc["n_points"] == len(rows)
    assert doc["residual_after_mm"] < 1e-3  # below 1 µm at every point of every seam
    assert Path(doc["points_file"]) == out / "compensated_points.csv"


def test_compensate_part_text_one_block_per_seam(tmp_path):
    res = run("compensate", "--case", CASE, *COARSE, "--placement", *X, "--out", tmp_path)
    assert res.exit_code == 0, res.output
    for k, (label, name) in enumerate(SEAMS, start=1):
        assert f"seam {k}     {label} ({Path(name).stem}):" in res.output
    assert res.output.count("  residual before") == 3
    assert res.output.startswith("part       3 seams")


def test_part_compensation_folder_is_checked_per_seam(part_comp, tmp_path):
    """An edited row of one seam is refused naming that seam, even where the part's
    largest value (seam 1's) is untouched."""
    doc, out = part_comp
    for f in ("compensation.json", "compensated_points.csv"):
        (tmp_path / f).write_text((out / f).read_text())
    back = results.open(tmp_path)
    assert back.kind == "compensate" and back.problem.n_seams == 3
    assert doc["residual_after_mm"] == doc["seams"][0]["residual_after_mm"]
    rows = _rows(tmp_path / "compensated_points.csv")
    side = [r for r in rows if r["seam"] == "2"]
    side[0]["residual_mm"] = str(0.5 * max(float(r["residual_mm"]) for r in side))
    side[1]["residual_mm"] = side[0]["residual_mm"]
    for r in side[2:]:
        r["residual_mm"] = "0"
    with (tmp_path / "compensated_points.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    with pytest.raises(StudyError, match=r"seam 2: largest \|residual_mm\|"):
        results.open(tmp_path)


def test_compensate_part_bad_placement_names_the_seam(tmp_path):
    res = run("compensate", "--case", CASE, *COARSE, "--placement", 1.0, 0, 0.2, 0, 0, 0,
              "--out", tmp_path / "o", "--json")  # fmt: skip
    line = assert_clean_error(res, 2)
    assert line.startswith("error: seam 1 (front): placement ") and "nothing to compensate" in line
    assert not (tmp_path / "o").exists()


@pytest.fixture(scope="module")
def part_modes(tmp_path_factory):
    out = tmp_path_factory.mktemp("pm") / "m"
    res = run("modes", "--case", CASE, *COARSE, "--placement", *X, "--out", out, "--json")
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout), out


def test_modes_part_equals_each_seam_alone(part_modes):
    doc, out = part_modes
    assert doc["n_seams"] == 3 and len(doc["seams"]) == 3
    f1 = []
    for k, (label, name) in enumerate(SEAMS, start=1):
        res = run("modes", "--seam", DATA / name, *COARSE, "--placement", *X, "--json")
        alone = json.loads(res.stdout)
        mine = [p for p in doc["points"] if p["seam"] == k]
        assert [p["point"] for p in mine] == [p["point"] for p in alone["points"]]
        for a, b in zip(mine, alone["points"], strict=True):
            np.testing.assert_allclose(a["f_hz"], b["f_hz"], rtol=1e-12)
            assert a["margin_pct"] == pytest.approx(b["margin_pct"], rel=1e-12)
        s = doc["seams"][k - 1]
        assert s["label"] == label and s["safe_rpm"] == alone["safe_rpm"]
        assert s["f_min_hz"] == pytest.approx(alone["f_min_hz"], rel=1e-12)
        assert s["margin_pct_min"] == pytest.approx(alone["margin_pct_min"], rel=1e-12)
        f1.append(alone["f_min_hz"][0])
    # the lowest over the part named; the part's ranges span every seam's
    assert doc["lowest_seam"] == 1 + int(np.argmin(f1)) and doc["lowest_f1_hz"] == min(f1)
    assert [s["lowest"] for s in doc["seams"]] == [k == np.argmin(f1) for k in range(3)]
    assert doc["f_min_hz"][0] == pytest.approx(min(f1))
    worst = min(doc["seams"], key=lambda s: s["margin_pct_min"])
    assert doc["margin_pct_min"] == worst["margin_pct_min"]
    assert doc["worst_seam"] == worst["seam_number"] and doc["worst_point"] == worst["worst_point"]
    # a speed safe for the part is safe for every seam
    for lo, hi in doc["safe_rpm"]:
        mid = 0.5 * (lo + hi)
        assert all(any(a <= mid <= b for a, b in s["safe_rpm"]) for s in doc["seams"])
    rows = _rows(out / "modes.csv")
    assert next(iter(rows[0])) == "seam" and len(rows) == doc["n_points"]
    assert float(rows[-1]["f1_hz"]) == pytest.approx(doc["points"][-1]["f_hz"][0], rel=1e-8)
    saved = json.loads((out / "modes.json").read_text())
    assert saved["lowest_seam"] == doc["lowest_seam"] and len(saved["seams"]) == 3
    for k in (1, 2, 3):
        assert (out / f"seam{k}_modes_along_seam.png").stat().st_size > 0
    assert (out / "modes_campbell.svg").stat().st_size > 0


def test_modes_part_text(part_modes):
    doc, _ = part_modes
    res = run("modes", "--case", CASE, *COARSE, "--placement", *X)
    assert res.exit_code == 0, res.output
    assert res.output.count("<- lowest") == 1
    low = doc["seams"][doc["lowest_seam"] - 1]["label"]
    assert f"on seam {doc['lowest_seam']} ({low})" in res.output
    for k, (label, _n) in enumerate(SEAMS, start=1):
        assert f"seam {k}     {label} (" in res.output


def test_modes_part_unreachable_names_the_seam():
    res = run("modes", "--case", CASE, *COARSE, "--placement", 9, 0, 0.2, 0, 0, 0, "--json")
    line = assert_clean_error(res, 2)
    assert "--placement (seam 1, front):" in line and "no modes" in line


def test_other_commands_refuse_a_part_naming_those_that_take_one():
    res = run("pareto", "--case", CASE, "--out", "nowhere")
    line = assert_clean_error(res, 2, as_json=False)
    assert "pareto takes one seam; this case has 3" in line
    assert "compensate, modes take a whole part" in line


def test_api_takes_a_part(part_comp, part_modes):
    """The library face as the commands: a part's compensation and modes, seam by seam."""
    import weldplace.api as wp

    case = wp.load_case(CASE)
    part = replace(case.problem, seams=tuple({**s, "spacing_mm": 40.0} for s in case.problem.seams))
    cp = wp.compensate(part, [float(v) for v in X])
    assert [p.summary()["residual_after_mm"] for p in cp.paths] == [
        s["residual_after_mm"] for s in part_comp[0]["seams"]
    ]
    sm = wp.seam_modes(part, [float(v) for v in X])
    f1 = [p["f_hz"][0] for p in part_modes[0]["points"]]
    np.testing.assert_allclose(np.concatenate([m.f[:, 0] for m in sm]), f1, rtol=1e-12)
