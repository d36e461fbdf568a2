"""What a run will cost (issue #28): the estimate against a measured run, the cap, --yes."""

import json
import time

import numba
import numpy as np
import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli
from weldplace.objective.spec import ProblemSpec
from weldplace.study import cost
from weldplace.study.run import optimize_placement


def run(*args):
    return CliRunner().invoke(cli, list(args))


@pytest.fixture(scope="module")
def problem():
    p = ProblemSpec(spacing_mm=20.0).build()
    p.evaluate(p.bounds.lo)  # compiled / loaded before anything is timed
    return p


@pytest.fixture
def one_thread():
    """The kernel on one numba thread while a test runs. On two cores beside the suite's
    other worker, a two-thread call waits for its descheduled thread: the short timing and
    the sub-second run then stall by different amounts (run/estimate 0.3-2.7 measured under
    one busy loop, 3.3-3.5 in a CI run), against 0.6-2.3 on one thread under two."""
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)


@pytest.mark.parametrize("method, budget", [("pso", 3000), ("de", 3000), ("multistart", 6000)])
def test_estimate_within_a_factor_of_three_of_the_run(problem, one_thread, method, budget):
    """Two tries (a busy machine pauses processes): the estimate of a small run and the
    run itself, measured, within a factor of 3 of each other at least once."""
    ratios = []
    for _ in range(2):
        est = cost.estimate_run(problem, method, budget)
        t = time.perf_counter()
        optimize_placement(problem, method, 0, budget)
        ratios.append((time.perf_counter() - t) / est.seconds)
        if 1 / 3 <= ratios[-1] <= 3:
            break
    assert any(1 / 3 <= r <= 3 for r in ratios), ratios
    assert est.evaluations == budget and est.n_points == problem.n_points


class _SlowFirst:
    """A problem whose first call loads for ``first`` s (as the compiled kernel's first
    call in a fresh process) and whose later calls cost ``each`` s a placement."""

    def __init__(self, first: float, each: float):
        self.bounds = ProblemSpec().build().bounds
        self.first, self.each, self.calls = first, each, []

    def fitness(self, P):
        self.calls.append(len(P))
        time.sleep(self.first if len(self.calls) == 1 else self.each * len(P))
        return np.ones(len(P))


@pytest.mark.parametrize("batch", [48, None])
def test_the_rate_is_never_the_first_calls(batch):
    """A first call past the whole timing (0.3 s against `TIMING_S`) is only the warm-up:
    the rate is that of the batches after it, timed at least once."""
    slow = _SlowFirst(0.3, 2e-5)
    rate = cost.time_evaluation(slow, batch=batch)
    assert len(slow.calls) >= 2 and 1e-5 < rate < 1e-3, (rate, slow.calls)


def test_the_timing_stops_after_enough_batches():
    """Fast batches: `TIMED_BATCHES` of them are timed, not `TIMING_S` worth."""
    fast = _SlowFirst(0.0, 1e-7)
    cost.time_evaluation(fast, batch=48)
    assert fast.calls == [1] + [48] * cost.TIMED_BATCHES


def test_study_estimate_shares_the_runs_among_workers(problem):
    one = cost.estimate_study(problem, ("pso",), 4, 1000, jobs=1)
    assert one.evaluations == 4000 and one.jobs == 1
    two = cost.CostEstimate(one.seconds / 2, one.evaluations, one.per_evaluation_s, 1, 2)
    assert "over 2 workers" in two.text() and "over" not in one.text()
    assert cost.estimate_study(problem, ("pso",), 1, 1000, jobs=8).jobs == 1  # one run


def test_duration_words():
    assert cost.duration(3.2) == "3.2 s" and cost.duration(42) == "42 s"
    assert cost.duration(600) == "10 min" and cost.duration(5400) == "1.5 h"
    assert cost.duration(86400) == "24 h" and cost.duration(3 * 86400) == "3 days"
    assert cost.duration(1e12).endswith("years")


def test_check_cost_refuses_past_the_cap_only():
    est = cost.CostEstimate(2 * cost.CAP_S, 10**9, 1e-3, 159)
    with pytest.raises(cost.InputError, match=r"^--budget: the run is estimated at about 2 days"):
        cost.check_cost(est, "--budget", "--yes", allowed=False)
    cost.check_cost(est, "--budget", "--yes", allowed=True)  # asked for: runs
    cost.check_cost(est, "--budget", "--yes", allowed=False, cap_s=3 * cost.CAP_S)


@pytest.mark.parametrize(
    "args, option",
    [
        # at 0.5 mm (1,580 seam points) these are days even on a machine 10× this one's
        # speed: an estimate under the cap would start the run itself
        (["optimize", "--method", "de", "--budget", "1000000000", "--spacing", "0.5"], "--budget"),
        (
            ["optimize", "--method", "random", "--budget", "1000000000", "--spacing", "0.5"],
            "--budget",
        ),
        (["study", "--runs", "10000", "--budget", "1000000000", "--jobs", "1"], "--runs"),
        (
            [
                "pareto",
                "--pop",
                "10000",
                "--generations",
                "100000",
                "--no-extremes",
                "--spacing",
                "0.5",
            ],
            "--pop",
        ),
    ],
)
def test_huge_request_refused_with_nothing_written(tmp_path, args, option):
    out = tmp_path / "o"
    res = run(*args, "--out", str(out), "--json")
    line = assert_clean_error(res, 2)
    assert option in line and "estimated at about" in line and "--yes" in line, line
    assert "years" in line or "days" in line, line
    assert not out.exists()


def test_cap_overridden_by_yes(tmp_path, monkeypatch):
    """With the cap lowered below any run, a small optimize is refused, and runs with
    --yes: the estimate on stderr (the run counts as long), JSON and result.json carry it."""
    monkeypatch.setattr(cost, "CAP_S", 1e-9)
    monkeypatch.setattr(cost, "LONG_S", 0.0)
    args = ["optimize", "--spacing", "40", "--budget", "300", "--out", str(tmp_path / "o")]
    res = run(*args, "--json")
    assert_clean_error(res, 2)
    assert not (tmp_path / "o").exists()
    res = run(*args, "--json", "--yes")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)  # nothing but the JSON on stdout
    assert doc["estimated_s"] > 0 and doc["feasible"] in (True, False)
    assert "estimate   about" in res.stderr
    rec = json.loads((tmp_path / "o" / "result.json").read_text())
    assert rec["estimated_s"] == doc["estimated_s"] and rec["collision_checked"] is True
