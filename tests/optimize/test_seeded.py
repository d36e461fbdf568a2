"""Seeded results are unchanged bit for bit by refactors: every method × problem × seed
against the record made before issue #16's ask/tell core (`seeded_cases`)."""

import json

import numpy as np
import pytest

from tests.optimize.seeded_cases import CASES, DATA, SEEDS, run
from weldplace.optimize import METHODS

RECORDED = json.loads(DATA.read_text())


def test_the_record_covers_every_method():
    assert {k.split("/")[0] for k in RECORDED} == set(METHODS)
    assert len(RECORDED) == len(METHODS) * len(CASES) * len(SEEDS)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("method", list(METHODS))
def test_seeded_result_unchanged(method, name, seed):
    want = RECORDED[f"{method}/{name}/{seed}"]
    got = run(method, name, seed)
    np.testing.assert_array_equal(got["x"], want["x"])
    assert got["fun"] == want["fun"]
    assert got["nfev"] == want["nfev"]
