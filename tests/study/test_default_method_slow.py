"""The target of the optimizer issue (#9), as a slow test: pytest -m slow.

The full target, on all 15 seams, is `benchmarks/bench_default.py`; this holds the default
case (robust, issue #22) and the hardest built-in seam to it, and the knife edge too."""

import numpy as np
import pytest

from weldplace.objective.best_known import best_known_table, case_problem, robust_best_known_table
from weldplace.study.run import DEFAULT_METHOD, optimize_placement
from weldplace.study.study import run_seed


@pytest.mark.slow
@pytest.mark.parametrize("robust", [True, False], ids=["robust", "knife-edge"])
@pytest.mark.parametrize("seam", ["curved-panel", "saddle"])
def test_default_method_finds_the_best_known_placement(seam, robust):
    best = (robust_best_known_table() if robust else best_known_table())[seam]["S_P"]
    problem = case_problem(seam, robust=robust)
    sp = np.array(
        [
            optimize_placement(problem, DEFAULT_METHOD, run_seed(0, DEFAULT_METHOD, k), None).S_P
            or 0.0
            for k in range(20)
        ]
    )
    assert np.mean(sp >= 0.99 * best) >= 0.95
    assert sp.max() <= best * (1 + 1e-6)  # nothing better than the best known
