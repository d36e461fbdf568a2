"""The resonance constraint inside the objective: per-point check, chunks, Deb's ranking."""

import json
from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli
from weldplace.errors import RobotFileError
from weldplace.objective import problem as problem_module
from weldplace.objective.best_known import best_known_table
from weldplace.objective.spec import ProblemSpec
from weldplace.robot.dynamics import mass_matrix

BEST = np.array(best_known_table()["curved-panel"]["placement"])
SPEC = ProblemSpec(spacing_mm=20.0, joint_margin_deg=0.0)  # BEST is the knife edge


def plain_margins(robot, q, rpm):
    """Smallest margin [%] per point, one scipy generalised eigenproblem per point."""
    out = []
    for x in q:
        w2 = scipy.linalg.eigh(np.diag(robot.stiffness), mass_matrix(robot, x), eigvals_only=True)
        f = np.sqrt(w2[:3]) / (2 * np.pi)
        out.append(min(abs(k * rpm / 60 - fj) / fj * 100 for fj in f for k in range(1, 6)))
    return np.array(out)


def test_violations_count_the_points_below_the_margin():
    plain = SPEC.build()
    ev = plain.evaluate(BEST)
    assert ev.feasible[0] and ev.frequency_violations is None
    margins = plain_margins(plain.robot, ev.q[0], 2200.0)
    mid = np.sort(margins)[len(margins) // 2 - 1 : len(margins) // 2 + 1].mean()  # no tie
    for pct in (margins.min() - 1.0, mid, margins.max() + 1.0):
        con = replace(SPEC, min_frequency_margin_pct=float(pct)).build()
        e = con.evaluate(BEST)
        bad = margins < pct
        assert e.frequency_violations[0] == bad.sum()
        assert e.feasible[0] == (not bad.any())
        if bad.any():
            short = ((pct - margins[bad]) / pct).sum()
            assert e.violation[0] == pytest.approx(bad.sum() + short, rel=1e-9)
            assert e.fitness[0] > 1.0  # below every feasible placement (Deb)
        else:
            assert e.S_P[0] == pytest.approx(ev.S_P[0])


def test_lean_path_in_chunks_equals_the_full_evaluation(monkeypatch):
    con = replace(SPEC, min_frequency_margin_pct=38.0, spindle_rpm=2000.0).build()
    rng = np.random.default_rng(4)
    P = BEST + rng.normal(0, [0.05, 0, 0.05, 4, 4, 4], (12, 6))
    P[:, 1] = 0.0
    full = con.evaluate(P)
    three = 3 * con.n_points * problem_module.POINT_BYTES  # the lean path's kernel calls
    monkeypatch.setattr(problem_module, "CHUNK_BYTES", three)
    monkeypatch.setattr(problem_module, "REUSED_TABLE_BYTES", three)
    np.testing.assert_array_equal(con.fitness(P), full.fitness)
    assert 0 < full.feasible.sum() < len(P) or full.frequency_violations.any()


def test_constraint_needs_inertias(tmp_path):
    from tests.robot.test_model import robot_text

    path = tmp_path / "arm.toml"
    path.write_text(robot_text())
    with pytest.raises(RobotFileError, match=r"joint 1\.mass \(link 1\): missing"):
        replace(SPEC, robot=str(path), min_frequency_margin_pct=10.0).build()


def test_optimize_keeps_the_margin(tmp_path):
    args = ["optimize", "--method", "de", "--budget", "600", "--seed", "1", "--spacing", "40"]
    res = CliRunner().invoke(
        cli, [*args, "--min-frequency-margin", "40", "--out", str(tmp_path), "--json"]
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["min_frequency_margin_pct"] == 40 and doc["rpm"] == 2200
    saved = json.loads((tmp_path / "result.json").read_text())
    assert saved["problem"]["min_frequency_margin_pct"] == 40
    assert doc["feasible"]
    problem = ProblemSpec(spacing_mm=40.0).build()
    q = problem.evaluate(np.array(doc["placement"])).q[0]
    assert plain_margins(problem.robot, q, 2200.0).min() >= 40.0
    bad = CliRunner().invoke(cli, [*args, "--min-frequency-margin", "0", "--json"])
    assert "--min-frequency-margin" in assert_clean_error(bad, 2)
