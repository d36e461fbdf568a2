"""Memory bounded by design: chunked kernel calls, a lean fitness path, early refusals."""

import resource
import subprocess
import sys

import numpy as np
import pytest

from weldplace.errors import InputError, SeamError
from weldplace.objective import problem as problem_module
from weldplace.objective.problem import POINT_BYTES
from weldplace.objective.spec import ProblemSpec

#: the knife edge: `fitness` is then the lean path, ``evaluate(...).fitness`` bit for bit
SPEC = ProblemSpec(spacing_mm=20.0, tolerance_mm=0.0, tolerance_deg=0.0)


def _placements(k, seed=0):
    rng = np.random.default_rng(seed)
    P = np.array([1.54, 0.0, 0.56, 0.0, -35.7, -18.2]) + rng.normal(
        0, [0.1, 0, 0.1, 5, 5, 5], (k, 6)
    )
    return P


def test_chunks_give_the_same_answer_as_one_call(monkeypatch):
    prob = SPEC.build()
    P = _placements(13)
    whole = prob.evaluate(P)
    # three placements' per-point arrays per kernel call: five chunks, lean or not
    three = 3 * prob.n_points * problem_module.POINT_BYTES
    monkeypatch.setattr(problem_module, "CHUNK_BYTES", three)
    monkeypatch.setattr(problem_module, "REUSED_TABLE_BYTES", three)
    chunked = prob.evaluate(P)
    lean = prob.evaluate(P, keep_points=False)
    # every per-placement field (a field the chunking forgot read another chunk's rows)
    summaries = (
        *("S_P", "feasible", "ik_violations", "jumps", "collisions", "cell_violation"),
        *("violation", "configuration", "min_theta5_deg", "max_lateral_deviation_mm"),
    )
    for name in summaries:
        np.testing.assert_array_equal(getattr(chunked, name), getattr(whole, name), name)
        np.testing.assert_array_equal(getattr(lean, name), getattr(whole, name), name)
    assert np.isfinite(whole.max_lateral_deviation_mm[whole.feasible]).all()
    np.testing.assert_array_equal(chunked.S, whole.S)
    np.testing.assert_array_equal(chunked.q, whole.q)
    np.testing.assert_array_equal(chunked.deviation_mm, whole.deviation_mm)
    assert lean.q is None and lean.S is None
    np.testing.assert_array_equal(lean.fitness, whole.fitness)
    np.testing.assert_array_equal(prob.fitness(P), whole.fitness)
    for objective in ("stability", "deviation"):
        np.testing.assert_array_equal(
            lean.objective_fitness(objective), whole.objective_fitness(objective)
        )


def test_lent_tables_change_no_value_and_leak_into_no_result(monkeypatch):
    """The lean paths' per-point tables are lent from call to call (`_PointTables`): the
    fitness of a batch is the same with fresh tables, whatever was evaluated before it in
    a smaller or larger batch, on the robust default (its box check reads the lent ``q``)
    and the knife edge; a table handed out by ``evaluate`` is the caller's and stays as it
    was while others are evaluated; a table past `REUSED_TABLE_BYTES` is not kept."""
    P, other = _placements(40, seed=1), _placements(64, seed=2)
    for spec in (ProblemSpec(spacing_mm=20.0), SPEC):
        prob = spec.build()
        monkeypatch.setattr(problem_module, "REUSED_TABLE_BYTES", -1)  # fresh every call
        fresh = prob.fitness(P)
        monkeypatch.setattr(problem_module, "REUSED_TABLE_BYTES", 32 * 2**20)
        prob.fitness(other)  # a table lent for 64 placements, then for the 40 below
        kept = prob.evaluate(P)
        q, S = kept.q.copy(), kept.S.copy()
        for before in (other, other[:7], P[::-1]):
            prob.fitness(before)
            np.testing.assert_array_equal(kept.q, q)  # the caller's, untouched
            np.testing.assert_array_equal(kept.S, S)
            np.testing.assert_array_equal(prob.fitness(P), fresh)
            np.testing.assert_array_equal(prob.evaluate(P, keep_points=False).S_P, kept.S_P)
        np.testing.assert_array_equal(kept.fitness, fresh)
        assert len(prob._tables.arrays[0]) >= len(other)  # lent: kept from call to call
    big = SPEC.build()  # one placement's table past the limit (a seam of ~250,000 points)
    monkeypatch.setattr(problem_module, "REUSED_TABLE_BYTES", big.n_points * POINT_BYTES - 1)
    np.testing.assert_array_equal(big.fitness(P), prob.fitness(P))
    assert big._tables.arrays is None  # fresh every call


def test_a_table_too_large_is_refused_before_allocation(monkeypatch):
    prob = SPEC.build()
    monkeypatch.setattr(
        problem_module, "MAX_TABLE_BYTES", 10 * prob.n_points * problem_module.POINT_BYTES
    )
    with pytest.raises(InputError, match=r"11 placements × \d+ seam points need .* GiB"):
        prob.evaluate(_placements(11))
    assert len(prob.fitness(_placements(11))) == 11  # the lean path needs no table
    # the robust default's fitness keeps per-point tables, in blocks under the limit
    robust = ProblemSpec(spacing_mm=20.0).build()
    assert robust.robust and len(robust.fitness(_placements(11))) == 11


def test_a_seam_too_large_is_refused_with_its_size():
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    with pytest.raises(SeamError, match=r"7,900,001 points would need about 4\.4 GiB"):
        ProblemSpec(spacing_mm=0.0001).build()
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 50_000  # kB


_MILLION = """
from dataclasses import replace
import numpy as np
from weldplace.objective.spec import ProblemSpec
from weldplace.study.run import optimize_placement
# memory, not feasibility: the placement is a knife edge (no joint margin), checked at the
# points only (the check between them adds no table)
prob = replace(ProblemSpec(spacing_mm=0.00079, joint_margin_deg=0.0).build(), check_between=False)
assert prob.n_points == 1_000_001
ev = prob.evaluate(np.array([1.54, 0, 0.5645, -0.47, -35.67, -18.2]))
assert ev.feasible[0] and ev.S_P[0] > 3e6
# 16 placements of a population of 150: 2.2 GiB of per-point rows in one call (13 GiB for
# all 150), so the peak below holds only if the kernel is called in chunks
run = optimize_placement(prob, "de", 0, 16)
assert run.result.nfev == 16
"""


@pytest.mark.skipif(sys.platform != "linux", reason="ru_maxrss in kB is Linux's")
def test_a_million_point_seam_runs_within_2_gib():
    subprocess.run([sys.executable, "-c", _MILLION], check=True, timeout=300)
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024  # Linux: kB
    assert peak < 2 * 2**30, f"peak {peak / 2**30:.2f} GiB"
