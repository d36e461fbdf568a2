"""Seeded results are unchanged by refactors: every method × problem × seed against the
record made before issue #16's ask/tell core (`seeded_cases`).

The record is a file, so it is compared to a stated tolerance (``x`` and ``fun`` to
`RTOL` relative, looser where a run amplifies last-bit noise: `GROWING`; ``nfev`` and
``nit`` exactly): the last bits of a run depend on the OpenBLAS kernel the CPU gets (see
`seeded_cases`). Within one process the same seed is
reproduced bit for bit (`test_optimizers.test_seed_reproduces_exactly`).
"""

import json

import numpy as np
import pytest

from tests.optimize.seeded_cases import CASES, DATA, GROWING, RTOL, SEEDS, case, run
from weldplace.optimize import METHODS

RECORDED = json.loads(DATA.read_text())


def assert_matches_record(got: dict, want: dict, span, tol=(RTOL, RTOL)) -> None:
    """``got`` equals the record ``want``: ``x`` to ``tol[0]`` × (|x| + ``span``, the
    variables' ranges), ``fun`` to ``tol[1]`` × (|fun| + 1) (the objectives are of order 1
    or more: a ``fun`` near 0, as at a sphere's optimum, moves relatively far more than
    ``x`` does), ``nfev`` and ``nit`` exactly."""
    x, x0 = np.asarray(got["x"]), np.asarray(want["x"])
    off = np.abs(x - x0) - tol[0] * (np.abs(x0) + span)
    assert np.all(off <= 0.0), f"x {x.tolist()} is not the record {x0.tolist()}"
    assert abs(got["fun"] - want["fun"]) <= tol[1] * (abs(want["fun"]) + 1.0), (got, want)
    assert got["nfev"] == want["nfev"]
    assert got["nit"] == want["nit"]


def test_the_record_covers_every_method():
    assert {k.split("/")[0] for k in RECORDED} == set(METHODS)
    assert len(RECORDED) == len(METHODS) * len(CASES) * len(SEEDS)
    assert all(set(r) == {"x", "fun", "nfev", "nit"} for r in RECORDED.values())


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("method", list(METHODS))
def test_seeded_result_unchanged(method, name, seed):
    _, lo, hi, _, _ = case(name)
    tol = GROWING.get((method, name), (RTOL, RTOL))
    want = RECORDED[f"{method}/{name}/{seed}"]
    assert_matches_record(run(method, name, seed), want, hi - lo, tol)


def test_the_comparison_sees_a_changed_algorithm():
    """The tolerance holds a run to its record: a change far below what any algorithm
    change makes (1e-7 relative in one coordinate, one evaluation or iteration more)
    fails it, while the last-bit noise of another BLAS kernel (~1e-14) passes."""
    want = RECORDED["cmaes/placement/0"]
    span = np.ones(len(want["x"]))
    noisy = {**want, "x": [v * (1 + 1e-13) for v in want["x"]], "fun": want["fun"] * (1 + 1e-13)}
    assert_matches_record(noisy, want, span)
    moved = {**want, "x": [want["x"][0] * (1 + 1e-7), *want["x"][1:]]}
    for bad in (moved, {**want, "fun": want["fun"] * (1 + 1e-7)},
                {**want, "nfev": want["nfev"] + 1}, {**want, "nit": want["nit"] + 1}):  # fmt: skip
        with pytest.raises(AssertionError):
            assert_matches_record(bad, want, span)
    grown = {**want, "x": [want["x"][0] + 1e-5, *want["x"][1:]], "fun": want["fun"] * (1 + 1e-8)}
    assert_matches_record(grown, want, span, GROWING["cmaes", "placement"])
    for bad in ({**grown, "x": [want["x"][0] + 0.01, *want["x"][1:]]},
                {**grown, "fun": want["fun"] * (1 + 1e-5)}):  # fmt: skip
        with pytest.raises(AssertionError):
            assert_matches_record(bad, want, span, GROWING["cmaes", "placement"])
