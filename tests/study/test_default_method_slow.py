"""The target of the optimizer issue, as a slow test: pytest -m slow."""

import numpy as np
import pytest

from weldplace.objective.spec import ProblemSpec
from weldplace.study.run import DEFAULT_METHOD, PAPER_BUDGET, optimize_placement
from weldplace.study.study import run_seed

BEST_KNOWN = 532.39  # curved-panel, front/up/noflip, cell on (CMA-ES, 20 × 200,000 evals)


@pytest.mark.slow
def test_default_method_finds_the_best_known_placement():
    problem = ProblemSpec().build()
    sp = np.array(
        [
            optimize_placement(
                problem, DEFAULT_METHOD, run_seed(0, DEFAULT_METHOD, k), PAPER_BUDGET
            ).S_P
            or 0.0
            for k in range(20)
        ]
    )
    assert np.mean(sp >= 0.99 * BEST_KNOWN) >= 0.95
    assert sp.max() <= BEST_KNOWN * (1 + 1e-4)  # nothing better than the best known
