"""Figures, the landscape, and the self-contained HTML report."""

import json
import re
from html.parser import HTMLParser

import numpy as np
import pytest
from click.testing import CliRunner

from weldplace.cli.main import cli
from weldplace.objective.landscape import REASONS, failure_reason, landscape
from weldplace.objective.report import ellipsoid_at, placed_geometry, robot_chains
from weldplace.objective.spec import ProblemSpec
from weldplace.report.view import CHROMIUM_FLAGS

BEST = np.array([1.54, 0.0, 0.5645, -0.4697, -35.67, -18.2])
QUICK = ["--spacing", "40", "--budget", "600"]


@pytest.fixture(scope="module")
def problem():
    return ProblemSpec(spacing_mm=40.0).build()


def titled(fig) -> bool:
    return bool(fig._suptitle and fig._suptitle.get_text())


def labelled(fig) -> bool:
    """Every plot axis has a y label; some x label carries a unit."""
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    return all(ax.get_ylabel() for ax in axes) and any("[" in ax.get_xlabel() for ax in axes)


def test_failure_reasons(problem):
    P = np.array([BEST, [5, 0, 0.5, 0, 0, 0], [0.2, 0, 0, 0, 0, 0]])
    ev = problem.evaluate(P)
    reasons = [REASONS[failure_reason(ev, k)] for k in range(3)]
    assert reasons[0] == "feasible" and reasons[1] == "out of reach (IK)"
    assert reasons[2] in (
        "cell (floor, keep-out)",
        "out of reach (IK)",
        "joint limit",
        "joint jump",
    )


def test_landscape_grid_matches_direct_evaluation(problem):
    ls = landscape(problem, "x", "z", BEST, (1.4, 2.0), (0.3, 1.0), n=7)
    assert ls.S_P.shape == (7, 7)
    j, i = 3, 4
    P = BEST.copy()
    P[0], P[2] = ls.x[i], ls.y[j]
    ev = problem.evaluate(P)
    expected = ev.S_P[0] if ev.feasible[0] else np.nan
    np.testing.assert_allclose(ls.S_P[j, i], expected)
    assert np.isfinite(ls.S_P).any() and np.isnan(ls.S_P).any()


def test_ellipsoid_data(problem):
    ev = problem.evaluate(BEST)
    ell = ellipsoid_at(problem, ev, 3)
    assert np.all(np.diff(ell["axes"]) >= 0)
    assert ell["axes"][0] <= ell["L_e"] <= ell["axes"][2]
    assert ell["L_e"] == pytest.approx(ev.L_e[0, 3], rel=1e-9)  # the kernel's L_e
    np.testing.assert_allclose(np.linalg.norm(ell["force_dir"]), 1.0)


def test_geometry_for_the_cell_view(problem):
    ev = problem.evaluate(BEST)
    chains = robot_chains(problem, ev, [0, 5])
    assert len(chains) == 2 and chains[0].shape == (8, 3)
    geo = placed_geometry(problem, BEST)
    np.testing.assert_allclose(chains[0][-1], geo["seam"][0], atol=1e-9)  # TCP on the seam
    assert geo["box"].shape == (8, 3) and geo["box"][:, 2].min() >= -1e-9


def test_figures_have_titles_and_labels(problem):
    from weldplace.plots.landscape import feasibility_figure, landscape_figure
    from weldplace.plots.placement import cell_figure, ellipsoid_figure, seam_profile_figure

    ev = problem.evaluate(BEST)
    s = np.arange(problem.n_points) * 40.0
    figs = [
        seam_profile_figure(s, ev.S[0], ev.L_e[0], ev.L_a2[0], ev.L_a3[0]),
        ellipsoid_figure(ellipsoid_at(problem, ev, 0)),
    ]
    geo = placed_geometry(problem, BEST)
    figs.append(cell_figure(robot_chains(problem, ev, [0]), geo["seam"], geo["box"], 1.0, 1.5))
    ls = landscape(problem, "A", "B", BEST, None, None, n=5)
    figs += [landscape_figure(ls), feasibility_figure(ls)]
    for fig in figs:
        assert titled(fig)
        assert labelled(fig), fig._suptitle.get_text()
    assert all(ax.get_legend() is not None for ax in figs[0].axes)


class _Resources(HTMLParser):
    def __init__(self):
        super().__init__()
        self.srcs, self.imgs, self.links = [], 0, []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.imgs += 1
            self.srcs.append(a.get("src", ""))
        external = tag == "link" or (tag == "script" and "src" in a)  # inline scripts are fine
        if external or (tag == "a" and a.get("href", "").startswith("http")):
            self.links.append(tag)


def check_self_contained(path):
    text = path.read_text()
    p = _Resources()
    p.feed(text)
    assert p.imgs >= 3 and all(s.startswith("data:image/png;base64,") for s in p.srcs)
    markup = re.sub(r"<script>.*?</script>", "", text, flags=re.S)  # plotly.js names URLs
    assert not p.links and not re.search(r"(src|href)=\"https?:", markup)
    return text


def test_run_report(tmp_path):
    out = tmp_path / "run"
    res = CliRunner().invoke(cli, ["optimize", *QUICK, "--out", str(out)])
    assert res.exit_code == 0, res.output
    res = CliRunner().invoke(cli, ["report", str(out)])
    assert res.exit_code == 0, res.output
    text = check_self_contained(out / "report.html")
    assert "T_w" in text and "Weakest seam points" in text and "fsw-heavy" in text
    assert "independent restarts reach this S_P" in text  # the default method's agreement
    assert "Natural frequencies" in text and "smallest margin of a mode" in text  # issue #13
    for name in ("modes_along_seam", "modes_campbell"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 1000


def test_study_report_and_landscape_cli(tmp_path):
    out = tmp_path / "study"
    res = CliRunner().invoke(
        cli,
        [
            "study",
            "--methods",
            "pso,ddpso",
            "--runs",
            "2",
            *QUICK,
            "--jobs",
            "1",
            "--out",
            str(out),
        ],
    )
    assert res.exit_code == 0, res.output
    res = CliRunner().invoke(cli, ["report", str(out)])
    assert res.exit_code == 0, res.output
    text = check_self_contained(out / "report.html")
    for name in ("convergence", "ddpso_swarms", "solutions", "seam_profile", "ellipsoid", "cell"):
        for ext in ("png", "svg"):
            assert (out / "figures" / f"{name}.{ext}").stat().st_size > 1000
    assert "paper ddpso" in text and "Mann–Whitney" in text and "225.36" in text

    res = CliRunner().invoke(
        cli,
        [
            "landscape",
            "--vars",
            "x",
            "z",
            "--grid",
            "9",
            "--spacing",
            "40",
            "--out",
            str(tmp_path / "ls"),
            "--json",
        ],
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert sum(doc["counts"].values()) == 81
    assert (tmp_path / "ls" / "feasibility_x_z.png").stat().st_size > 5000


def test_report_of_a_random_folder_fails(tmp_path):
    res = CliRunner().invoke(cli, ["report", str(tmp_path)])
    assert res.exit_code == 2 and "no results to view or report" in res.stderr
    # one message, naming every folder kind by its marking file (`results.KINDS`)
    assert "a run folder (result.json)" in res.stderr and "a map folder (map.json)" in res.stderr


def test_report_renders_in_headless_chromium(tmp_path):
    """Debian's chromium (installed by .ci/run) loads the report and draws it."""
    import shutil
    import subprocess

    exe = shutil.which("chromium")
    if exe is None:
        pytest.skip("chromium not installed (apt-get install chromium)")
    out = tmp_path / "run"
    assert CliRunner().invoke(cli, ["optimize", *QUICK, "--out", str(out)]).exit_code == 0
    assert CliRunner().invoke(cli, ["report", str(out)]).exit_code == 0
    shot = tmp_path / "shot.png"
    flags = [*CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'profile'}"]
    dom = subprocess.run(
        [exe, *flags, "--dump-dom", (out / "report.html").as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert "Weakest seam points" in dom.stdout and dom.stdout.count("<img") >= 3
    subprocess.run(
        [
            exe,
            *flags,
            f"--screenshot={shot}",
            "--window-size=1200,2400",
            (out / "report.html").as_uri(),
        ],
        capture_output=True,
        timeout=120,
    )
    assert shot.stat().st_size > 50_000  # a drawn page, not a blank one
