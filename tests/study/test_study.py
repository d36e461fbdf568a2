"""Studies: files, deterministic seeds, resume, parallel and Dask paths, statistics."""

import json

import numpy as np
import pytest
from scipy.stats import mannwhitneyu

from weldplace.errors import InputError
from weldplace.objective.spec import ProblemSpec
from weldplace.study.stats import study_stats
from weldplace.study.study import StudyPlan, run_path, run_seed, run_study

SPEC = ProblemSpec(spacing_mm=40.0)  # 21 seam points: quick


def plan(**kw):
    args = {"problem": SPEC, "methods": ("pso", "ddpso"), "runs": 3, "budget": 600, "seed": 5}
    args.update(kw)
    return StudyPlan(**args)


def test_seeds_depend_on_method_and_run_only():
    assert run_seed(0, "pso", 3) == run_seed(0, "pso", 3)
    assert len({run_seed(0, m, k) for m in ("pso", "ddpso") for k in range(20)}) == 40
    a = dict(((m, k), s) for m, k, s in plan(methods=("pso",)).tasks())
    b = dict(((m, k), s) for m, k, s in plan(methods=("ddpso", "pso")).tasks())
    assert all(b[key] == s for key, s in a.items())


def test_study_files_and_resume(tmp_path):
    p = plan()
    seen = []
    stats = run_study(p, tmp_path, on_run=lambda d, t, r: seen.append((d, t)))
    assert seen[-1] == (6, 6)
    for name in ("study.json", "stats.json", "runs.csv", "anytime.csv"):
        assert (tmp_path / name).is_file()
    assert set(stats["methods"]) == {"pso", "ddpso"}
    assert stats["versus_reference"]["ddpso"]["mann_whitney_p"] is not None
    first = json.loads(run_path(tmp_path, "ddpso", 1).read_text())
    assert first["nfev"] <= 600 and first["seed"] == run_seed(5, "ddpso", 1)

    # kill one run and restart: only that run is redone, and it comes out the same
    run_path(tmp_path, "ddpso", 1).unlink()
    seen.clear()
    run_study(p, tmp_path, on_run=lambda d, t, r: seen.append((d, t)))
    assert seen == [(6, 6)]
    again = json.loads(run_path(tmp_path, "ddpso", 1).read_text())
    assert again["placement"] == first["placement"] and again["S_P"] == first["S_P"]

    with pytest.raises(InputError, match="different study"):
        run_study(plan(runs=4), tmp_path)


def test_parallel_processes_give_the_same_runs(tmp_path):
    """Runs in worker processes equal the serial ones: to 1e-9 relative, not bit for bit,
    as any result of another process (its BLAS may run other threads or kernels: see
    tests/optimize/seeded_cases.py); the evaluation counts exactly."""
    p = plan(methods=("pso",), runs=2)
    run_study(p, tmp_path / "serial", jobs=1)
    run_study(p, tmp_path / "parallel", jobs=2)
    for k in range(2):
        a = json.loads(run_path(tmp_path / "serial", "pso", k).read_text())
        b = json.loads(run_path(tmp_path / "parallel", "pso", k).read_text())
        np.testing.assert_allclose(b["placement"], a["placement"], rtol=1e-9, atol=1e-12)
        assert b["S_P"] == pytest.approx(a["S_P"], rel=1e-9) and b["nfev"] == a["nfev"]


def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        p = plan(methods=("random",), runs=2, budget=200)
        stats = run_study(p, tmp_path, scheduler=cluster.scheduler_address)
    assert stats["methods"]["random"]["runs"] == 2
    serial = run_study(p, tmp_path / "serial")
    assert serial["methods"]["random"]["max"] == stats["methods"]["random"]["max"]


def _record(sp, x, n=(10, 20), s=None):
    return {
        "S_P": sp,
        "placement": x,
        "elapsed_s": 0.1,
        "history": {"nfev": list(n), "S_P": s or [None, sp]},
    }


def test_statistics_against_direct_computation():
    rng = np.random.default_rng(0)
    a = rng.normal(200, 18, 20)
    b = rng.normal(220, 4, 20)
    xa, xb = rng.normal(size=(20, 6)), rng.normal(size=(20, 6)) * 0.3
    by = {
        "pso": [_record(v, x.tolist()) for v, x in zip(a, xa, strict=True)],
        "ddpso": [_record(v, x.tolist()) for v, x in zip(b, xb, strict=True)],
    }
    free = np.array([True, False, True, True, True, True])
    st = study_stats(by, free, budget=20)
    m = st["methods"]
    assert m["pso"]["max"] == pytest.approx(a.max())
    assert m["ddpso"]["mean"] == pytest.approx(b.mean())
    assert m["ddpso"]["std"] == pytest.approx(b.std(ddof=1))
    assert m["pso"]["variables"]["x"]["std"] == pytest.approx(xa[:, 0].std(ddof=1))
    assert "y" not in m["pso"]["variables"]  # fixed
    v = st["versus_reference"]["ddpso"]
    assert v["max_change_pct"] == pytest.approx(100 * (b.max() / a.max() - 1))
    assert v["concentration_S_P"] == pytest.approx(1 - b.std(ddof=1) / a.std(ddof=1))
    assert v["concentration"]["A"] == pytest.approx(1 - xb[:, 3].std(ddof=1) / xa[:, 3].std(ddof=1))
    assert v["mann_whitney_p"] == pytest.approx(mannwhitneyu(b, a).pvalue)
    best = max(a.max(), b.max())
    assert m["ddpso"]["within_1pct"] == pytest.approx(np.mean(b >= 0.99 * best))
    assert st["best_known"] == best
    # with a reference value given, the share is against it
    st2 = study_stats(by, free, budget=20, reference_value=1000.0)
    assert st2["methods"]["ddpso"]["within_1pct"] == 0.0
    # anytime: step function of the history
    curve = st["anytime"]["pso"]
    assert curve["median"][-1] == pytest.approx(np.median(a))


def test_infeasible_runs_count_as_missing():
    by = {"pso": [_record(None, [0] * 6), _record(10.0, [0] * 6)]}
    st = study_stats(by, np.ones(6, bool), budget=20)
    assert st["methods"]["pso"]["feasible_runs"] == 1
    assert st["methods"]["pso"]["max"] == 10.0


def test_unknown_method_fails_before_work(tmp_path):
    with pytest.raises(InputError, match="unknown method"):
        run_study(plan(methods=("pso", "nope")), tmp_path)
    with pytest.raises(InputError, match="ddpso"):
        run_study(plan(settings={"ddpso": {"T_x": 3}}), tmp_path)
    assert not (tmp_path / "study.json").exists()
