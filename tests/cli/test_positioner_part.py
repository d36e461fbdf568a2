"""``weldplace positioner`` on a part (docs/positioner.md §Parts): one base, the seams
welded in order, each by the single-seam machinery; each seam's result is the single-seam
command's on that seam alone at the same base, the part's sums and the moves between
seams are those of its points file."""

import csv
import json
import shutil
from pathlib import Path
from typing import ClassVar

import matplotlib.pyplot as plt
import numpy as np
import pytest
from click.testing import CliRunner

from tests.export.parsers import parse
from weldplace import results
from weldplace.cli import positioner as positioner_cli
from weldplace.cli.main import cli
from weldplace.export import build
from weldplace.export.checks import MOVE_SAMPLE_MM
from weldplace.objective.margins import capsule_clearances
from weldplace.positioner.kinematics import workpiece_poses
from weldplace.report.positioner import positioner_body

DATA = Path(__file__).parents[2] / "benchmarks" / "data" / "multiseam"
SEAMS = (DATA / "panel3-1.csv", DATA / "panel3-2.csv")  # 5 and 3 points at 100 mm
SMALL = ["--spacing", "100", "--grid-step", "30", "--budget", "200"]
BASE = ["--base", "1.728", "0", "0.4025", "-134.7"]
#: tilt-rotate's maximum speeds [°/s] (its file)
SPEEDS = np.array([10.0, 15.0])


def run(*args):
    return CliRunner().invoke(cli, ["positioner", *map(str, args)])


class NamedFigures:
    """`report.page.Figures` that records the names of the figures and draws none."""

    names: ClassVar[list[str]] = []

    def __init__(self, folder):
        pass

    def __call__(self, fig, alt, name):
        NamedFigures.names.append(name)
        plt.close(fig)
        return ""

    def write(self):
        return []


def rows(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def part(tmp_path_factory):
    """The two-seam part in text mode (its record read from the folder) and each seam
    alone through the single-seam command (``--json``), all at one base."""
    root = tmp_path_factory.mktemp("pospart")
    seams = [a for s in SEAMS for a in ("--seam", s)]
    with pytest.MonkeyPatch.context() as mp:  # drawing every figure would take most of the time
        mp.setattr(positioner_cli, "Figures", NamedFigures)
        res = run(*seams, *SMALL, *BASE, "--out", root / "part")
    assert res.exit_code == 0, res.output
    alone = []
    for s in SEAMS:  # no --out: its figures would take most of the test's time
        r = run("--seam", s, *SMALL, *BASE, "--json")
        assert r.exit_code == 0, r.output
        alone.append(json.loads(r.stdout))
    doc = json.loads((root / "part" / "positioner.json").read_text())
    return root / "part", doc, res.output, alone


def test_each_seam_is_the_single_seam_run_on_it(part):
    out, doc, _text, alone = part
    assert doc["n_seams"] == 2 and len(doc["seams"]) == 2
    assert doc["base"] == [1.728, 0.0, 0.4025, -134.7] and doc["part_static"] is None
    table = rows(out / "points.csv")
    for k, single in enumerate(alone, start=1):
        mine = doc["seams"][k - 1]
        for key in ("static", "coordinated", "gain_pct", "grid"):
            for field, v in single[key].items():
                if field == "q_p_deg_range":  # the same path, up to whole turns of an axis
                    turns = (np.array(mine[key][field]) - np.array(v)) / 360.0
                    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
                    np.testing.assert_allclose(turns[:, 0], turns[:, 1], atol=1e-9)
                    continue
                np.testing.assert_allclose(mine[key][field], v, rtol=1e-12, err_msg=(k, key))
        assert mine["configuration"] == single["configuration"]
        assert mine["n_points"] == single["n_points"]
        # the seam's rows: its own coordinated weld (Σ S, axes range) and static S
        ours = [r for r in table if r["seam"] == str(k)]
        assert [int(r["point"]) for r in ours] == list(range(1, single["n_points"] + 1))
        S = [float(r["S"]) for r in ours]
        assert sum(S) == pytest.approx(single["coordinated"]["S_P"], rel=1e-8)
        assert sum(float(r["S_static"]) for r in ours) == pytest.approx(
            single["static"]["S_P"], rel=1e-8
        )
        for j, (lo, hi) in enumerate(mine["coordinated"]["q_p_deg_range"], start=1):
            qp = [float(r[f"qp{j}_deg"]) for r in ours]
            assert min(qp) == pytest.approx(lo, abs=1e-6) and max(qp) == pytest.approx(hi, abs=1e-6)


def test_the_parts_sums_and_the_moves_between_seams(part):
    out, doc, _text, _alone = part
    table = rows(out / "points.csv")
    S = np.array([float(r["S"]) for r in table])
    S_static = np.array([float(r["S_static"]) for r in table])
    assert doc["n_points"] == len(table) == 8
    assert doc["coordinated"]["S_P"] == pytest.approx(S.sum(), rel=1e-8)
    assert doc["coordinated"]["S_min"] == pytest.approx(S.min(), rel=1e-8)
    assert doc["static"]["S_P"] == pytest.approx(S_static.sum(), rel=1e-8)
    assert doc["configuration"] == ", ".join(s["configuration"] for s in doc["seams"])
    qp = np.array([[float(r["qp1_deg"]), float(r["qp2_deg"])] for r in table])
    seam = np.array([int(r["seam"]) for r in table])
    (t,) = doc["transitions"]
    last, first = qp[seam == 1][-1], qp[seam == 2][0]
    np.testing.assert_allclose(t["qp_from_deg"], last, atol=1e-6)
    np.testing.assert_allclose(t["qp_to_deg"], first, atol=1e-6)
    assert t["duration_s"] == pytest.approx(np.max(np.abs(first - last) / SPEEDS), rel=1e-6)
    # of the copies of seam 2's path a whole turn apart, the one starting nearest seam 1's end
    assert np.all(np.abs(first - last) <= 180.0 + 1e-9)
    assert {"seam1_positioner_axes", "seam2_S_static_vs_coordinated"} <= set(NamedFigures.names)


def test_text_has_a_block_per_seam(part):
    _out, doc, text, _alone = part
    for k, n in ((1, 5), (2, 3)):  # --seam given twice: the labels are "seam K"
        assert doc["seams"][k - 1]["label"] == f"seam {k}"
        assert f"seam {k}     seam {k} (panel3-{k}): {n} points" in text
        st = doc["seams"][k - 1]["static"]
        assert f"  {'static':12}{st['S_P']:10.2f}{st['S_min']:10.4f}   axes held at" in text
    assert "between    seam 1 → 2: robot retracts, joint move to seam 2's approach" in text
    co = doc["coordinated"]
    assert f"  {'coordinated':12}{co['S_P']:10.2f}{co['S_min']:10.4f}" in text


def test_report_and_program_of_the_part(part, tmp_path):
    out, _doc, _text, _alone = part
    names = []

    def img(fig, alt, name):  # the page's figures named, not drawn (they are the command's)
        names.append(name)
        plt.close(fig)
        return f"<img {name}>"

    title, body = positioner_body(results.open(out), img)
    page = "\n".join(body)
    assert title == "Positioner linkage: a part of 2 seams on tilt-rotate"
    assert "<h2>Seam 1: seam 1</h2>" in page and "<h2>Seam 2: seam 2</h2>" in page
    assert "<h2>Between seams</h2>" in page
    assert {"seam1_positioner_axes", "seam2_cell_point003"} <= set(names)
    res = CliRunner().invoke(
        cli,
        ["export", str(out), "--post", "kuka-krl", "--approach", "10", "--retract", "10",
         "--plunge-depth", "2", "--joint-margin", "1", "--out", str(tmp_path / "k"), "--json"],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    files = {p.rsplit("/", 1)[-1]: Path(p).read_text() for p in json.loads(res.stdout)["files"]}
    prog = parse("kuka-krl", files)
    assert prog.coordinated
    # the joint move between the seams, checked with the workpiece riding on the axes
    (tr,) = json.loads(res.stdout)["transitions"]
    assert tr["collision_checked"] and tr["samples"] >= 9
    assert min(tr["clearance_mm"].values()) >= 10.0  # the cell's collision margin [mm]
    path = build(results.open(out), "kuka-krl", joint_margin_deg=1, warn=True)[0]
    (mv,) = path.moves
    t = np.linspace(0, 1, 201)[:, None]
    i, j, co = mv["from_target"], mv["to_target"], path.coordination
    qs, ext = path.q[i] + t * (path.q[j] - path.q[i]), path.ext[i] + t * (path.ext[j] - path.ext[i])
    Tws = workpiece_poses(co.positioner, co.T_base, co.mount, ext)
    one = results.open(out).problem.problems[0]
    for name, mm in mv["clearance_mm"].items():
        fine = min(
            capsule_clearances(one, None, qs[k : k + 1], Tws[k])[name][0] for k in range(201)
        )
        assert abs(1e3 * fine - mm) <= MOVE_SAMPLE_MM / 2, name
    table = rows(out / "points.csv")
    want = []
    for k in (1, 2):  # each seam: approach and retract at its first and last axes
        qp = [[float(r["qp1_deg"]), float(r["qp2_deg"])] for r in table if r["seam"] == str(k)]
        want += [qp[0], *qp, qp[-1]]
    np.testing.assert_allclose([t.ext[:2] for t in prog.targets], want, atol=1e-5)


def test_report_command_on_the_parts_folder(part, tmp_path):
    """`weldplace report` of a part's positioner folder: the page, with a note in place of
    the 3D view (not drawn for a part on a positioner in this version)."""
    folder = tmp_path / "copy"
    shutil.copytree(part[0], folder)
    res = CliRunner().invoke(cli, ["report", str(folder)])
    assert res.exit_code == 0, res.output
    page = (folder / "report.html").read_text()
    assert "<h2>Seam 2: seam 2</h2>" in page
    assert "3D view of a part on a positioner is not drawn" in page


def test_a_searched_base_holds_every_seam_at_one_pose(tmp_path):
    """Without --base the part's static search finds it: one held pose for both seams,
    whose Σ S_P is what evaluate gives for the part at that pose's placement."""
    seams = [a for s in SEAMS for a in ("--seam", s)]
    res = run(*seams, *SMALL, "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    ps = doc["part_static"]
    assert ps["feasible"] and ps["combine"] == "sum" and ps["value"] == pytest.approx(ps["S_P"])
    assert doc["settings"]["base_given"] is False
    ev = CliRunner().invoke(
        cli, ["evaluate", *map(str, seams), "--spacing", "100", "--placement",
              *map(repr, ps["placement"]), "--json"],
    )  # fmt: skip
    assert ev.exit_code == 0, ev.output
    part = json.loads(ev.stdout)
    assert part["feasible"] and part["S_P_sum"] == pytest.approx(ps["S_P"], rel=1e-9)
    for s in doc["seams"]:  # each seam then searched at that base: never worse held still
        assert s["static"]["S_P"] is not None and s["coordinated"]["S_P"] >= s["static"]["S_P"]
