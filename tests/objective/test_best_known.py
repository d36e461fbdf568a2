"""The stored best-known placements: feasible, and the kernel and the plain reference agree
on their S_P (so a change to the model that moves an optimum cannot pass unnoticed)."""

import numpy as np
import pytest

from weldplace.objective.best_known import (
    KNIFE_EDGE,
    best_known_for,
    best_known_table,
    case_problem,
    robust_best_known_table,
)
from weldplace.objective.reference import reference_evaluate
from weldplace.objective.spec import ProblemSpec
from weldplace.seams.builtin import BUILTIN_SEAMS
from weldplace.seams.suite import SUITE

TABLE = best_known_table()
ROBUST = robust_best_known_table()


def test_every_builtin_and_suite_seam_has_a_best_known():
    assert set(TABLE) == set(BUILTIN_SEAMS) | set(SUITE)
    assert len(SUITE) >= 10


@pytest.mark.parametrize("name", sorted(TABLE))
def test_best_known_is_confirmed(name):
    entry = TABLE[name]
    problem = case_problem(name)
    x = np.array(entry["placement"])
    ev = problem.evaluate(x)
    assert ev.feasible[0]
    assert ev.S_P[0] == pytest.approx(entry["S_P"], rel=1e-9)
    if name in ("curved-panel", "saddle", "helix"):  # the slow reference on a few
        ref = reference_evaluate(problem, x)
        assert ref.feasible and ref.S_P == pytest.approx(entry["S_P"], rel=1e-9)


@pytest.mark.parametrize("name", sorted(ROBUST))
def test_robust_best_known_is_confirmed(name):
    """The robust default case's best: feasible at itself and over its tolerance box (the
    search's check), its S_P re-evaluated to 1e-9."""
    entry = ROBUST[name]
    problem = case_problem(name, robust=True)
    assert problem.robust
    x = np.array(entry["placement"])
    ev = problem.evaluate(x)
    assert ev.feasible[0] and problem.robust_feasible(x)[0]
    assert ev.S_P[0] == pytest.approx(entry["S_P"], rel=1e-9)
    assert entry["S_P"] <= TABLE[name]["S_P"] * (1 + 1e-9)  # robustness costs, never pays


def test_every_seam_has_a_robust_best_known():
    assert set(ROBUST) == set(TABLE)


def test_best_known_applies_only_to_the_stored_case():
    # the stored values are the knife edge's (no tolerance, no margins: issue #22)
    assert best_known_for(ProblemSpec(**KNIFE_EDGE)) == TABLE["curved-panel"]["S_P"]
    assert best_known_for(ProblemSpec(seam="saddle", **KNIFE_EDGE)) == TABLE["saddle"]["S_P"]
    assert best_known_for(ProblemSpec()) == ROBUST["curved-panel"]["S_P"]  # robust default
    assert best_known_for(ProblemSpec(seam="saddle")) == ROBUST["saddle"]["S_P"]
    assert best_known_for(ProblemSpec(tilt_deg=2.0)) is None
    assert best_known_for(ProblemSpec(seam="my-seam.csv")) is None
