"""The error boundary, case by case: every bad input of issue #10 gets one clear line.

Each case asserts the exit code, one ``error:`` line naming the file, field or option, no
traceback, and with ``--json`` a stdout of only ``{"error": {"type", "message"}}``.
"""

import json
import subprocess
import sys
from importlib import resources

import numpy as np
import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli
from weldplace.seams.builtin import BUILTIN_SEAMS
from weldplace.seams.csvfile import write_seam_csv

PLACEMENT = ["--placement", "1.54", "0", "0.5645", "-0.47", "-35.67", "-18.2"]
QUICK = ["--spacing", "40", "--budget", "300"]
ROBOT = (resources.files("weldplace.robot") / "data" / "fsw-heavy.toml").read_text("utf-8")


@pytest.fixture(scope="module")
def d(tmp_path_factory):
    """A folder of good inputs that the cases spoil one by one."""
    d = tmp_path_factory.mktemp("inputs")
    write_seam_csv(BUILTIN_SEAMS["curved-panel"](spacing=0.04), d / "seam.csv")
    (d / "robot.toml").write_text(ROBOT, encoding="utf-8")
    t = np.arange(0, 6, 1 / 2000)
    x = np.stack([np.sin(2 * np.pi * 36.7 * t), 0.5 * np.cos(t), 0.1 * np.sin(9 * t)], axis=1)
    (d / "rec.csv").write_text(
        "t,x,y,z\n"
        + "".join(f"{a:.6f},{b:.5f},{c:.5f},{e:.5f}\n" for a, (b, c, e) in zip(t, x, strict=True))
    )
    (d / "silent.csv").write_text("t,x,y,z\n" + "".join(f"{a:.6f},0,0,0\n" for a in t))
    return d


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def seam_text(d):
    return (d / "seam.csv").read_text()


def robot_with(old, new):
    assert old in ROBOT
    return ROBOT.replace(old, new, 1)


# (id, files to write {name: text or bytes}, command line with {d} for the folder, exit
# code, a text the one-line message must hold)
CASES = [
    (
        "binary robot",
        {"r.toml": b"\x7fELF\x02\x01\x00\x00"},
        ["evaluate", *PLACEMENT, "--robot", "{d}/r.toml"],
        2,
        "binary",
    ),
    (
        "utf-16 robot",
        {"r.toml": ROBOT.encode("utf-16")},
        ["evaluate", *PLACEMENT, "--robot", "{d}/r.toml"],
        2,
        "UTF-16",
    ),
    (
        "latin-1 seam",
        {"s.csv": "# unit: mm\n# Schweißnaht\n".encode("latin-1")},
        ["evaluate", *PLACEMENT, "--seam", "{d}/s.csv"],
        2,
        "not UTF-8",
    ),
    (
        "latin-1 recording",
        {"r.csv": "t,x,y,z\n# µ\n".encode("latin-1")},
        ["vibration", "{d}/r.csv"],
        2,
        "not UTF-8",
    ),
    (
        "robot stiffness 1e308",
        {"r.toml": robot_with("1.1676e6", "1e308")},
        ["evaluate", *PLACEMENT, "--robot", "{d}/r.toml"],
        2,
        "joint 1.stiffness",
    ),
    (
        "robot stiffness 1e-308",
        {"r.toml": robot_with("1.1676e6", "1e-308")},
        ["evaluate", *PLACEMENT, "--robot", "{d}/r.toml"],
        2,
        "joint 1.stiffness",
    ),
    (
        "robot link 1e300 mm",
        {"r.toml": robot_with("d = 1050.0", "d = 1e300")},
        ["evaluate", *PLACEMENT, "--robot", "{d}/r.toml"],
        2,
        "joint 1.d",
    ),
    (
        "robot limits in radians?",
        {"r.toml": robot_with("[-180.0, 180.0]", "[-1e4, 1e4]")},
        ["evaluate", *PLACEMENT, "--robot", "{d}/r.toml"],
        2,
        "joint 1.limits",
    ),
    (
        "fixture inf",
        {"s.csv": lambda d: seam_text(d).replace("# fixture: -450", "# fixture: inf")},
        ["evaluate", *PLACEMENT, "--seam", "{d}/s.csv"],
        2,
        "fixture",
    ),
    (
        "fixture nan",
        {"s.csv": lambda d: seam_text(d).replace("# fixture: -450", "# fixture: nan")},
        ["evaluate", *PLACEMENT, "--seam", "{d}/s.csv"],
        2,
        "fixture",
    ),
    (
        "decimal comma",
        {"s.csv": lambda d: seam_text(d).replace("\n-390.738462", "\n-390,738462", 1)},
        ["evaluate", *PLACEMENT, "--seam", "{d}/s.csv"],
        2,
        "line 4: 10 fields",
    ),
    (
        "unit furlong",
        {"s.csv": lambda d: seam_text(d).replace("# unit: mm", "# unit: furlong")},
        ["evaluate", *PLACEMENT, "--seam", "{d}/s.csv"],
        2,
        "furlong",
    ),
    # (the memory guard itself: tests/objective/test_memory.py)
    ("spacing too fine", {}, ["evaluate", *PLACEMENT, "--spacing", "0.0001"], 2, "[0.01, 10000]"),
    (
        "placement inf",
        {},
        ["evaluate", "--placement", "1", "0", "0", "0", "0", "inf"],
        2,
        "--placement",
    ),
    ("tilt nan", {}, ["evaluate", *PLACEMENT, "--tilt", "nan"], 2, "--tilt"),
    ("tilt 90", {}, ["evaluate", *PLACEMENT, "--tilt", "90"], 2, "--tilt"),
    ("keepout inf", {}, ["evaluate", *PLACEMENT, "--keepout-radius", "inf"], 2, "--keepout-radius"),
    ("force nan", {}, ["directions", "--fd", "nan"], 2, "--fd"),
    ("seed -1", {}, ["optimize", *QUICK, "--seed", "-1"], 2, "--seed"),
    ("study seed -1", {}, ["study", *QUICK, "--seed", "-1", "--out", "{d}/st"], 2, "--seed"),
    ("bound nan", {}, ["optimize", *QUICK, "--bound", "x", "nan", "2"], 2, "--bound"),
    (
        "all fixed",
        {},
        ["optimize", *QUICK, *[a for v in "xyzABC" for a in ("--fix", v, "0")]],
        2,
        "--fix",
    ),
    (
        "multistart popsize=2",
        {},
        ["optimize", *QUICK, "--set", "popsize=2"],
        2,
        "multistart.popsize",
    ),
    (
        "de popsize=0",
        {},
        ["optimize", *QUICK, "--method", "de", "--set", "popsize=0"],
        2,
        "de.popsize",
    ),
    (
        "de popsize=-3",
        {},
        ["optimize", *QUICK, "--method", "de", "--set", "popsize=-3"],
        2,
        "de.popsize",
    ),
    (
        "de recombination=5",
        {},
        ["optimize", *QUICK, "--method", "de", "--set", "recombination=5"],
        2,
        "de.recombination",
    ),
    (
        "de recombination=abc",
        {},
        ["optimize", *QUICK, "--method", "de", "--set", "recombination=abc"],
        2,
        "[0, 1]",
    ),
    (
        "de strategy=bogus",
        {},
        ["optimize", *QUICK, "--method", "de", "--set", "strategy=bogus"],
        2,
        "best1bin",
    ),
    ("pso w=abc", {}, ["optimize", *QUICK, "--method", "pso", "--set", "w=abc"], 2, "pso.w"),
    (
        "pso n_particles=0",
        {},
        ["optimize", *QUICK, "--method", "pso", "--set", "n_particles=0"],
        2,
        "pso.n_particles",
    ),
    (
        "cmaes sigma0=0",
        {},
        ["optimize", *QUICK, "--method", "cmaes", "--set", "sigma0=0"],
        2,
        "cmaes.sigma0",
    ),
    (
        "ddpso delta_n=60",
        {},
        ["optimize", *QUICK, "--method", "ddpso", "--set", "delta_n=60"],
        2,
        "ΔN",
    ),
    (
        "study --set typo",
        {},
        ["study", *QUICK, "--set", "ddpso.T_x=3", "--out", "{d}/st"],
        2,
        "T_x",
    ),
    (
        "study --set bad value",
        {},
        ["study", *QUICK, "--set", "pso.w=inf", "--out", "{d}/st"],
        2,
        "pso.w",
    ),
    (
        "study bad seam",
        {"s.csv": "# unit: mm\nx,y,z,nx,ny,nz\n0,0,0,0,0\n"},
        ["study", *QUICK, "--seam", "{d}/s.csv", "--out", "{d}/st"],
        2,
        "line 3",
    ),
    (
        "study reference nan",
        {},
        ["study", *QUICK, "--reference", "nan", "--out", "{d}/st"],
        2,
        "--reference",
    ),
    ("out under a file", {"f": "x"}, ["optimize", *QUICK, "--out", "{d}/f/run"], 2, "--out"),
    ("out is a file", {"f": "x"}, ["optimize", *QUICK, "--out", "{d}/f"], 2, "--out"),
    (
        "points in a missing folder",
        {},
        ["evaluate", *PLACEMENT, "--points", "{d}/no/such/p.csv"],
        2,
        "--points",
    ),
    (
        "vibration text named tdms",
        {"r.tdms": "t,x,y,z\n0,0,0,0\n"},
        ["vibration", "{d}/r.tdms", "--fs", "100"],
        2,
        "TDMS",
    ),
    ("vibration fs nan", {}, ["vibration", "{d}/rec.csv", "--fs", "nan"], 2, "--fs"),
    ("vibration lowpass -1", {}, ["vibration", "{d}/rec.csv", "--lowpass", "-1"], 2, "--lowpass"),
    ("vibration lowpass 0", {}, ["vibration", "{d}/rec.csv", "--lowpass", "0"], 2, "--lowpass"),
    (
        "vibration lowpass > Nyquist",
        {},
        ["vibration", "{d}/rec.csv", "--window", "a", "1", "2", "--lowpass", "5000"],
        2,
        "Nyquist",
    ),
    (
        "vibration band reversed",
        {},
        ["vibration", "{d}/rec.csv", "--window", "a", "1", "2", "--spindle-band", "2000", "1000"],
        2,
        "--spindle-band",
    ),
    ("vibration rpm inf", {}, ["vibration", "{d}/rec.csv", "--rpm", "inf"], 2, "--rpm"),
    (
        "vibration rpm beyond Nyquist",
        {},
        ["vibration", "{d}/rec.csv", "--window", "a", "1", "2", "--rpm", "1e6"],
        2,
        "--rpm",
    ),
    (
        "vibration window nan",
        {},
        ["vibration", "{d}/rec.csv", "--window", "a", "nan", "2"],
        2,
        "--window",
    ),
    ("vibration unit", {}, ["vibration", "{d}/rec.csv", "--unit", "furlong"], 2, "--unit"),
    (
        "report damaged result.json",
        {"run/result.json": '{"method": "de", "see'},
        ["report", "{d}/run"],
        2,
        "result.json",
    ),
    (
        "report result.json without keys",
        {"run2/result.json": "{}"},
        ["report", "{d}/run2"],
        2,
        "result.json",
    ),
    ("unknown option", {}, ["evaluate", *PLACEMENT, "--colour", "red"], 2, "--colour"),
    ("unknown command", {}, ["weld"], 2, "weld"),
]


def _write(d, files):
    for name, content in files.items():
        path = d / name
        path.parent.mkdir(parents=True, exist_ok=True)
        content = content(d) if callable(content) else content
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, encoding="utf-8")


@pytest.mark.parametrize("as_json", [True, False], ids=["json", "text"])
@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_input_gets_one_line(d, case, as_json):
    _, files, args, code, text = case
    _write(d, files)
    args = [a.replace("{d}", str(d)) for a in args]
    res = invoke(*args, *(["--json"] if as_json else []))
    line = assert_clean_error(res, code, as_json=as_json)
    assert text in line, line
    assert " — " in line  # what to do
    if "{d}/st" in case[2]:
        assert not (d / "st").exists()  # refused before anything was written


@pytest.mark.parametrize(
    "name, spoil",
    [
        ("utf-8 BOM robot", lambda d: ("r.toml", b"\xef\xbb\xbf" + ROBOT.encode())),
        ("utf-8 BOM seam", lambda d: ("s.csv", b"\xef\xbb\xbf" + seam_text(d).encode())),
        ("unit MM", lambda d: ("s.csv", seam_text(d).replace("# unit: mm", "# Unit: MM"))),
        (
            "length_unit MM",
            lambda d: ("r.toml", robot_with('length_unit = "mm"', 'length_unit = "MM"')),
        ),
    ],
)
def test_valid_files_in_other_dress_are_accepted(d, name, spoil):
    fname, content = spoil(d)
    _write(d, {fname: content})
    opt = "--robot" if fname.endswith(".toml") else "--seam"
    res = invoke("evaluate", *PLACEMENT, opt, d / fname, "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["feasible"]


def test_silent_recording_gives_valid_json_with_the_reason(d):
    res = invoke(
        "vibration",
        d / "silent.csv",
        "--window",
        "a",
        "1",
        "2",
        "--window",
        "b",
        "3",
        "5",
        "--json",
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["changes"]["b_vs_a"] == [None, None, None]
    assert "RMS is zero on x, y, z" in doc["changes"]["b_vs_a_note"]
    assert "Warning" not in res.stderr


def test_jobs_are_capped_at_the_cores(d):
    res = invoke(
        "study",
        "--methods",
        "random",
        "--runs",
        "2",
        *QUICK,
        "--jobs",
        "1000",
        "--out",
        d / "capped",
        "--json",
    )
    assert res.exit_code == 0, res.output
    assert "capped at the" in res.stderr
    json.loads(res.stdout)


def test_scheduler_without_dask(d, monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda n, *a: None if n == "distributed" else real(n, *a)
    )
    res = invoke(
        "study",
        "--methods",
        "random",
        "--runs",
        "1",
        *QUICK,
        "--scheduler",
        "tcp://localhost:1",
        "--out",
        d / "nodask",
        "--json",
    )
    assert "weldplace[cluster]" in assert_clean_error(res, 2)


def test_a_study_resume_says_what_it_redoes(d):
    args = ["study", "--methods", "random", "--runs", "2", *QUICK, "--out", d / "res", "--json"]
    args += ["--jobs", "1"]  # the message is the parent's: no pool to spawn (seconds)
    assert invoke(*args).exit_code == 0
    (d / "res" / "runs" / "random-001.json").write_text('{"method": "ran')
    res = invoke(*args)
    assert res.exit_code == 0, res.output
    assert "re-running 1 damaged run file(s): random-001.json" in res.stderr
    (d / "res" / "study.json").write_text("")
    line = assert_clean_error(invoke(*args), 2)
    assert "study.json" in line and "--out" in line


def test_a_run_folder_works_from_another_directory(d, tmp_path, monkeypatch):
    monkeypatch.chdir(d)
    res = invoke("optimize", *QUICK, "--seam", "seam.csv", "--out", "run", "--json")
    assert res.exit_code == 0, res.output
    record = json.loads((d / "run" / "result.json").read_text())
    assert record["problem"]["seam"] == str(d / "seam.csv")
    assert record["inputs"]["seam"]["sha256"]
    monkeypatch.chdir(tmp_path)
    res = invoke("report", d / "run")
    assert res.exit_code == 0, res.output


def test_an_unexpected_error_is_one_line_and_debug_shows_the_traceback(monkeypatch):
    def boom(*_a, **_k):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr("weldplace.cli.directions.feed_directions", boom)
    res = invoke("directions", "--json")
    line = assert_clean_error(res, 1)
    assert "ZeroDivisionError" in line and "--debug" in line
    res = invoke("directions", "--debug")
    assert "Traceback" in res.stderr and res.stderr.strip().splitlines()[-1].startswith("error:")


def test_no_traceback_from_the_real_entry_point(d):
    """The console script, not CliRunner: what a user's terminal shows."""
    (d / "bin.toml").write_bytes(b"\x00\xff" * 50)
    res = subprocess.run(
        [sys.executable, "-m", "weldplace", "directions", "--robot", d / "bin.toml", "--json"],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and res.stderr.startswith("error: ")
    assert json.loads(res.stdout)["error"]["type"] == "RobotFileError"


def test_a_study_without_a_feasible_run_says_so_in_json_text_and_report(d):
    args = ["study", "--methods", "de", "--runs", "1", "--budget", "1", "--spacing", "80"]
    args += ["--jobs", "1"]  # the notes are the parent's: no pool to spawn (seconds)
    res = invoke(*args, "--out", d / "nofeas", "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["best_known"] is None and "no run found" in doc["best_known_note"]
    assert "no run found a feasible placement" in invoke(*args, "--out", d / "nofeas").stdout
    res = invoke("report", d / "nofeas", "--json")
    assert res.exit_code == 0, res.output


def test_fuzz_found_a_spindle_peak_at_the_edge_of_its_search_band(tmp_path):
    """A period-17-sample signal at 2 kHz has no peak near 36.7 Hz: the parabola through
    the band's edge bin once threw the fundamental far outside the spectrum."""
    rows = [
        f"{k / 2000:.6f}," + ",".join(f"{(k * c % 17) / 17 - 0.5:.4f}" for c in (3, 4, 5))
        for k in range(2000)
    ]
    (tmp_path / "r.csv").write_text("t,x,y,z\n" + "\n".join(rows) + "\n")
    res = invoke(
        "vibration", tmp_path / "r.csv", "--window", "a", "0", "0.5", "--rpm", "2200", "--json"
    )
    assert res.exit_code == 0, res.output
    assert abs(json.loads(res.stdout)["windows"]["a"]["fundamental_hz"] - 36.67) < 4


def test_unbounded_number_options_show_no_fake_range_in_help():
    """A finite option with no range said "[x<=None]" in --help (click's range text)."""
    for command in ("evaluate", "optimize", "compensate", "positioner"):
        res = CliRunner().invoke(cli, [command, "--help"])
        assert res.exit_code == 0 and "None" not in res.output, command


@pytest.mark.parametrize(
    "args, where",
    [
        (["evaluate", *PLACEMENT, "--torque", "1e300"], "--torque"),
        (["positioner", "--feed-rate", "1e-20"], "--feed-rate"),
        (["modes", *PLACEMENT, "--margin", "1e9"], "--margin"),
    ],
)
def test_out_of_range_settings_are_refused(args, where):
    res = CliRunner().invoke(cli, [*args, "--json"])
    assert res.exit_code == 2, res.output
    assert where in json.loads(res.stdout)["error"]["message"]
