"""Hostile pass over what round 3 (#28) added: the library face, ``--joint-margin`` /
``[cell] joint_margin_deg``, ``--yes``, the results layer read back by ``report`` and
``view`` (an edited result.json), ``--json`` against its file, ``landscape --range``,
``modes --rpm`` and ``robot import --out``.

Each bad input: exit 2, one ``error:`` line naming the file, field or option, no
traceback, valid JSON, nothing written; in the api an `InputError` naming the argument.
"""

import json
import math
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import weldplace as wp
from tests.helpers import assert_clean_error
from weldplace.cli.main import cli
from weldplace.errors import InputError, WeldplaceError
from weldplace.objective.spec import FIELDS

PLACEMENT = ["--placement", "1.54", "0", "0.5645", "-0.47", "-35.67", "-18.2"]
P = [1.54, 0.0, 0.5645, -0.47, -35.67, -18.2]
Q = ["--spacing", "40"]
ROBOT = Path(wp.__file__).parent / "robot" / "data" / "fsw-heavy.toml"
KUKA = Path(__file__).parents[1] / "robot" / "data" / "kuka-like-heavy.urdf"
K = "1.1676e6,1.2731e8,1.7187e6,7.3227e5,1.1011e6,8.8932e5"
FAST = settings(max_examples=25, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])  # fmt: skip


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


# ---------------------------------------------------------------- --joint-margin


@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "-1", "30.001", "1e300", "abc", ""])
def test_joint_margin_option_out_of_range(value):
    msg = assert_clean_error(invoke("evaluate", *PLACEMENT, *Q, "--joint-margin", value,
                                    "--json"), 2)  # fmt: skip
    assert "--joint-margin" in msg


@pytest.mark.parametrize(
    "toml, said",
    [
        ('"5"', "must be a finite number, got '5'"),
        ("-1", "must be in [0, 30] °, got -1"),
        ("nan", "must be a finite number"),
        ("inf", "must be a finite number"),
        ("1e9", "must be in [0, 30] °"),
        ("true", "must be a finite number, got True"),
        ("[1, 2]", "must be a finite number"),
        ("{ a = 1 }", "must be a finite number"),
    ],
)
def test_joint_margin_in_a_case_file(tmp_path, toml, said):
    case = tmp_path / "c.toml"
    case.write_text(f"[cell]\njoint_margin_deg = {toml}\n")
    msg = assert_clean_error(invoke("evaluate", *PLACEMENT, *Q, "--case", case, "--json"), 2)
    assert "c.toml" in msg and "[cell] joint_margin_deg" in msg and said in msg, msg


def test_a_margin_that_leaves_no_joint_range(tmp_path):
    """A robot with a 40° joint 5 and a 25° margin: no range left, named, nothing written."""
    robot = tmp_path / "narrow.toml"
    text = ROBOT.read_text().replace("limits = [-120.0, 120.0]", "limits = [-20.0, 20.0]")
    robot.write_text(text)
    out = tmp_path / "o"
    for cmd in (["evaluate", *PLACEMENT], ["optimize", "--budget", "50", "--out", out]):
        msg = assert_clean_error(invoke(*cmd, *Q, "--robot", robot, "--joint-margin", "25",
                                        "--json"), 2)  # fmt: skip
        assert "joint margin 25°" in msg and "joint 5" in msg, msg
    assert not out.exists()
    with pytest.raises(InputError, match="leaves no range of joint 5"):
        wp.problem(robot=str(robot), joint_margin_deg=25.0)


def test_the_largest_margin_narrows_and_stays_clean():
    res = invoke("evaluate", *PLACEMENT, *Q, "--joint-margin", "30", "--json")
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert isinstance(doc["feasible"], bool) and doc["collision_checked"] is True
    assert doc["n_points"] > 0 and math.isfinite(doc["S_P"])


# ---------------------------------------------------------------- the library face


@given(
    key=st.sampled_from(
        [
            "tilt_deg",
            "joint_margin_deg",
            "spacing_mm",
            "keepout_radius",
            "collision_margin_mm",
            "spindle_rpm",
            "torque_Nm",
            "max_step_deg",
        ]
    ),
    value=st.one_of(
        st.sampled_from([math.nan, math.inf, -math.inf, -1e300, 1e300, -1.0]),
        st.text(max_size=3),
        st.none(),
        st.lists(st.floats(), max_size=2),
        st.booleans(),
    ),
)
@FAST
def test_spec_refuses_bad_values_naming_the_attribute(key, value):
    try:
        wp.spec(**{key: value})
    except InputError as exc:
        assert str(exc).startswith(f"{key}:") or "|F|" in str(exc), str(exc)
    else:  # only finite numbers within the field's declared range get through
        f = next(f for f in FIELDS if f.attr == key)
        assert (key == "spacing_mm" and value is None) or (
            isinstance(value, float)
            and math.isfinite(value)
            and (f.lo is None or value > f.lo or (value == f.lo and not f.lo_open))
            and (f.hi is None or value < f.hi or (value == f.hi and not f.hi_open))
        ), (key, value)


@pytest.mark.parametrize(
    "values, message",
    [
        ({"tilt_deg": 50.0}, r"tilt_deg: must be in \[-45, 45\] °, got 50"),
        ({"joint_margin_deg": 99.0}, r"joint_margin_deg: must be in \[0, 30\] °, got 99"),
        ({"joint_margin_deg": "1"}, "joint_margin_deg: must be a number, got '1'"),
        ({"configuration": "bad"}, "configuration: 'bad' is not one of"),
        ({"seam": None}, "seam: must be given"),
        ({"seam": 3}, "seam: must be a string, got 3"),
        ({"collision": "yes"}, "collision: must be true or false, got 'yes'"),
        ({"lower": (1.0, 2.0)}, "bounds need 6 lower and 6 upper"),
    ],
)
def test_spec_edges_found_by_the_pass(values, message):
    """Before: tilt 50°, margin 99°, configuration 'bad' and seam None were accepted by
    wp.spec (check_case had lost the per-field checks in the options-table merge)."""
    with pytest.raises(InputError, match=message):
        wp.spec(**values)


@pytest.mark.parametrize(
    "placement, said",
    [
        ([1, 2, 3], "shape (3,)"),
        ("abc", "got 'abc'"),
        (None, "shape ()"),
        ([math.nan] * 6, "x = nan m"),
        ([1e300] * 6, "x = 1e+300 m"),
        ([[[1.0] * 6]], "shape (1, 1, 6)"),
        ([1, 2, 3, 4, 5, "x"], "6 numbers"),
    ],
)
def test_api_placements(placement, said):
    with pytest.raises(InputError, match="placement: ") as info:
        wp.evaluate(wp.spec(spacing_mm=40.0), placement)
    assert said in str(info.value)


@pytest.mark.parametrize("case", ["x", 3, [1], {"tilt_deg": 0}])
def test_api_case_of_the_wrong_type(case):
    with pytest.raises(InputError, match="expected a ProblemSpec, a Case or a Problem"):
        wp.evaluate(case, P)


@pytest.mark.parametrize(
    "kw, said",
    [
        ({"seed": -1}, "seed: "),
        ({"seed": 1.5}, "seed: "),
        ({"seed": "0"}, "seed: "),
        ({"seed": True}, "seed: "),
        ({"seed": 2**32}, "seed: "),
        ({"budget": 0}, "budget: "),
        ({"budget": -5}, "budget: "),
        ({"budget": 1.5}, "budget: "),
        ({"method": 3}, "method: "),
        ({"method": "newton"}, "method: "),
        ({"settings": "x"}, "settings: must be a dict"),
        ({"settings": [1]}, "settings: must be a dict"),
        ({"settings": {"bogus": 1}}, "settings: multistart has no setting 'bogus'"),
    ],
)
def test_api_optimize_arguments(kw, said):
    """settings='x' and settings=[1] raised AttributeError before."""
    kw = {"budget": 50, **kw}
    with pytest.raises(WeldplaceError) as info:
        wp.optimize_placement(wp.spec(spacing_mm=40.0), **kw)
    assert str(info.value).startswith(said), str(info.value)


@pytest.mark.parametrize("n", ["x", None, 1.5, 0, 1001, True])
def test_api_compensate_iterations(n):
    with pytest.raises(InputError, match="max_iterations: "):
        wp.compensate(wp.spec(spacing_mm=40.0), P, n)


def test_api_one_placement_only_for_compensate_and_modes():
    for f in (wp.compensate, wp.seam_modes):
        with pytest.raises(InputError, match="one placement of 6 numbers"):
            f(wp.spec(spacing_mm=40.0), [P, P])


@pytest.mark.parametrize("path", [None, 3, ["a.toml"]])
def test_api_load_case_of_the_wrong_type(path):
    """None and 3 raised TypeError before."""
    with pytest.raises(InputError, match="path: must be a case file's path"):
        wp.load_case(path)


def test_api_load_case_bad_margin(tmp_path):
    case = tmp_path / "c.toml"
    case.write_text("[cell]\njoint_margin_deg = 31\n")
    with pytest.raises(WeldplaceError, match=r"c.toml: \[cell\] joint_margin_deg: must be in"):
        wp.load_case(case)


# ---------------------------------------------------------------- --yes, --out


def test_yes_is_harmless_on_a_short_run_and_repeatable(tmp_path):
    res = invoke("optimize", *Q, "--budget", "200", "--yes", "--yes", "--json")
    assert res.exit_code == 0, res.stderr
    assert json.loads(res.stdout)["estimated_s"] >= 0


@pytest.mark.parametrize("cmd", [["optimize"], ["study", "--runs", "1"], ["pareto"]])
def test_yes_does_not_take_a_value(cmd):
    msg = assert_clean_error(invoke(*cmd, *Q, "--yes", "true", "--json"), 2)
    assert "true" in msg or "argument" in msg.lower(), msg


@pytest.mark.parametrize("cmd", [["optimize", "--budget", "50"],
                                 ["compensate", *PLACEMENT]])  # fmt: skip
def test_out_that_is_a_file(tmp_path, cmd):
    f = tmp_path / "f.txt"
    f.write_text("keep")
    msg = assert_clean_error(invoke(*cmd, *Q, "--out", f, "--json"), 2)
    assert "--out" in msg or "f.txt" in msg, msg
    assert f.read_text() == "keep"


def test_out_under_a_file(tmp_path):
    f = tmp_path / "f.txt"
    f.write_text("keep")
    msg = assert_clean_error(invoke("optimize", *Q, "--budget", "50", "--out", f / "o",
                                    "--json"), 2)  # fmt: skip
    assert "f.txt" in msg, msg
    assert f.read_text() == "keep"


def test_robot_import_out_onto_a_directory_or_a_missing_folder(tmp_path):
    d = tmp_path / "dir"
    d.mkdir()
    for out in (d, tmp_path / "nope" / "r.toml"):
        res = invoke("robot", "import", KUKA, "--stiffness", K, "--out", out, "--json")
        msg = assert_clean_error(res, 2)
        assert str(out.name) in msg or "--out" in msg, msg
    assert list(d.iterdir()) == []


# ---------------------------------------------------------------- landscape, modes


@pytest.mark.parametrize(
    "rng, said",
    [
        (["x", "nan", "1"], "--range"),
        (["x", "inf", "1"], "--range"),
        (["x", "1", "1"], "range of x is empty"),
        (["x", "2", "1"], "range of x is empty"),
        (["q", "0", "1"], "--range"),
        (["y", "0", "1"], "--range: y is not a variable"),
        (["x", "a", "1"], "--range"),
    ],
)
def test_landscape_range(tmp_path, rng, said):
    out = tmp_path / "ls"
    msg = assert_clean_error(invoke("landscape", "--grid", "5", *Q, "--range", *rng,
                                    "--out", out, "--json"), 2)  # fmt: skip
    assert said in msg, msg
    assert not out.exists()


@pytest.mark.parametrize("rpm", ["0", "-1", "nan", "inf", "-inf", "x"])
def test_modes_rpm(rpm):
    msg = assert_clean_error(invoke("modes", *PLACEMENT, *Q, "--rpm", rpm, "--json"), 2)
    assert "--rpm" in msg


def test_modes_huge_rpm_is_valid_json():
    res = invoke("modes", *PLACEMENT, *Q, "--rpm", "1e12", "--json")
    assert res.exit_code == 0, res.stderr
    json.loads(res.stdout, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))


# ---------------------------------------------------------------- results read back


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "o"
    res = invoke("optimize", *Q, "--budget", "300", "--out", out, "--json")
    assert res.exit_code == 0, res.stderr
    return out, json.loads(res.stdout)


def test_optimize_json_is_its_result_file(run_folder):
    out, doc = run_folder
    rec = json.loads((out / "result.json").read_text())
    assert {k: v for k, v in doc.items() if k != "out"} == rec
    assert doc["out"] == str(out) and doc["collision_checked"] is True


def test_compensate_json_is_its_result_file(tmp_path):
    out = tmp_path / "c"
    res = invoke("compensate", *PLACEMENT, *Q, "--out", out, "--json")
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    rec = json.loads((out / "compensation.json").read_text())
    assert set(doc) - {"out"} == set(rec)
    for k, v in rec.items():
        if not isinstance(v, str):
            assert doc[k] == v, k


def _spoiled(src, tmp_path, edit):
    d = tmp_path / "d"
    shutil.copytree(src, d)
    f = d / "result.json"
    if callable(edit):
        doc = json.loads(f.read_text())
        edit(doc)
        f.write_text(json.dumps(doc))
    else:
        f.write_text(edit)
    return d


def _set(*path, value):
    def edit(doc):
        for k in path[:-1]:
            doc = doc[k]
        doc[path[-1]] = value

    return edit


EDITS = [
    ("empty", "", "empty result.json"),
    ("truncated", '{"method": "multistart", "seed"', "damaged result.json"),
    ("a list", "[1, 2]", "damaged result.json: no problem"),
    ("null", "null", "damaged result.json: no problem"),
    ("short placement", _set("placement", value=[1, 2]), "placement malformed"),
    ("nan placement", _set("placement", value=[math.nan] * 6), "placement malformed"),
    ("string seed", _set("seed", value="x"), "seed malformed"),
    ("history null", _set("history", value=None), "history malformed"),
    ("problem null", _set("problem", value=None), "damaged problem"),
    ("tilt 99", _set("problem", "tilt_deg", value=99), "damaged problem: tilt_deg: must be in"),
    ("margin 99", _set("problem", "joint_margin_deg", value=99),
     "damaged problem: joint_margin_deg: must be in [0, 30]"),
    ("margin text", _set("problem", "joint_margin_deg", value="x"),
     "damaged problem: joint_margin_deg: must be a finite number"),
    ("F_d nan", _set("problem", "F_d", value=math.nan), "damaged problem: F_d: must be a finite"),
    ("F huge", _set("problem", "F_d", value=1e12), "damaged problem: force: |F| must lie in"),
    ("spacing -1", _set("problem", "spacing_mm", value=-1), "damaged problem: spacing_mm"),
    ("configuration", _set("problem", "configuration", value="sideways"),
     "damaged problem: configuration: 'sideways' is not one of"),
]  # fmt: skip


@pytest.mark.parametrize("cmd", ["report", "view"])
@pytest.mark.parametrize("name, edit, said", EDITS, ids=[e[0] for e in EDITS])
def test_an_edited_result_json(run_folder, tmp_path, cmd, name, edit, said):
    """Before: tilt 99, margin 99 (unnamed), F_d nan (unnamed), configuration 'sideways'
    and spacing -1 (unnamed) were drawn or refused without naming result.json."""
    d = _spoiled(run_folder[0], tmp_path, edit)
    before = sorted(p.name for p in d.iterdir())
    msg = assert_clean_error(invoke(cmd, d, "--json"), 2)
    assert "result.json" in msg and said in msg, msg
    assert sorted(p.name for p in d.iterdir()) == before
