"""Property-based fuzzing of every input a user hands weldplace: robot files, seam CSVs,
recordings and command-line arguments.

Whatever the input, a command either succeeds with one strict JSON object on stdout, or
fails with exit 2 and one ``error:`` line (and ``{"error": …}`` on stdout) — never a
traceback, never exit 1 (an unexpected error), never a half object. The short profile runs
in the default ``pytest``; the long one under ``pytest -m slow``.
"""

import json
import shutil
from importlib import resources

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli
from weldplace.seams.builtin import BUILTIN_SEAMS
from weldplace.seams.csvfile import write_seam_csv

#: a numpy warning means an overflow or 0/0 the edge let through: a failure here
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

#: examples per generator: (short profile, long profile)
EXAMPLES = {"short": 150, "long": 2000}
PLACEMENT = ["--placement", "1.54", "0", "0.5645", "-0.47", "-35.67", "-18.2"]
ROBOT = (resources.files("weldplace.robot") / "data" / "fsw-heavy.toml").read_text("utf-8")


def profile(name: str, examples: int | None = None):
    """Hypothesis settings of a profile: the short one is derandomised (the same cases in
    every run of CI), the long one explores."""
    return settings(
        max_examples=examples or EXAMPLES[name],
        deadline=None,
        derandomize=name == "short",
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    )


def _strict(text: str):
    def refuse(c):
        raise AssertionError(f"non-strict JSON constant {c}")

    return json.loads(text, parse_constant=refuse)


def _notes(doc, where=""):
    """Keys of ``doc`` that say a value was not finite (`files.json_safe`)."""
    if isinstance(doc, dict):
        return [f"{where}.{k}" for k in doc if str(k).endswith("_note")] + [
            n for k, v in doc.items() for n in _notes(v, f"{where}.{k}")
        ]
    if isinstance(doc, list):
        return [n for i, v in enumerate(doc) for n in _notes(v, f"{where}[{i}]")]
    return []


def check(args: list, nulls_allowed: bool = False) -> None:
    """The contract of every command on any input: strict JSON on success — with every
    number finite, unless ``nulls_allowed`` (a silent recording has no % change) — else
    one clean line and exit 2."""
    res = CliRunner().invoke(cli, [str(a) for a in args])
    assert "Traceback" not in res.output
    event(f"exit {res.exit_code}")  # the mix of outcomes: --hypothesis-show-statistics
    if res.exit_code == 0:
        doc = _strict(res.stdout)
        assert isinstance(doc, dict) and "error" not in doc
        # the documented non-finite values: a force along joints 2/3 has an infinite arm;
        # a study without a feasible run has no best value
        notes = [
            n
            for n in _notes(doc)
            if not n.rsplit(".", 1)[-1].startswith("L_a") and n != ".best_known_note"
        ]
        assert nulls_allowed or not notes, (args, notes)
        if doc.get("feasible"):
            assert isinstance(doc.get("S_P"), float), doc
        return
    line = assert_clean_error(res, 2)  # exit 1 would be an unexpected error: a bug
    assert "unexpected" not in line, line


# --- generators -------------------------------------------------------------------------

NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**30), 10**30),
    st.sampled_from([0, -1, 1e-308, 1e308, 5e-324, -0.0, 1e16]),
)
TOKENS = st.one_of(
    NUMBERS.map(lambda v: repr(v) if isinstance(v, float) else str(v)),
    st.sampled_from(
        ["nan", "inf", "-inf", "", "abc", "0,5", "1e", "--", "\x00", "é", "1 2", "[", '"x"']
    ),
    st.text(max_size=8),
)
ENCODINGS = st.sampled_from(["utf-8", "utf-8-sig", "utf-16", "latin-1", "cp1252"])


def _encode(text: str, encoding: str) -> bytes:
    return text.encode(encoding, errors="replace")


@st.composite
def robot_files(draw) -> bytes:
    """The built-in robot file with a few lines spoilt, dropped, repeated or garbled."""
    lines = ROBOT.splitlines()
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(lines) - 1))
        action = draw(st.sampled_from(["value", "drop", "repeat", "garble", "toml"]))
        key, eq, _value = lines[i].partition("=")
        if action == "value" and eq:
            v = draw(
                st.one_of(
                    NUMBERS.map(_toml_number),
                    st.sampled_from(['"mm"', '"MM"', '"furlong"', "[]", "[1.0]", "true", "{}"]),
                    st.lists(NUMBERS.map(_toml_number), max_size=4).map(
                        lambda xs: "[" + ", ".join(xs) + "]"
                    ),
                )
            )
            lines[i] = f"{key}= {v}"
        elif action == "drop":
            lines.pop(i)
        elif action == "repeat":
            lines.insert(i, lines[i])
        elif action == "garble":
            lines[i] = draw(st.text(max_size=30))
        else:
            lines.insert(i, draw(st.sampled_from(["[[joint]]", "[tool]", "x = 1", "[joint]"])))
    return _encode("\n".join(lines) + "\n", draw(ENCODINGS))


def _toml_number(v) -> str:
    if isinstance(v, float):
        return {"nan": "nan", "inf": "inf", "-inf": "-inf"}.get(repr(v), repr(v))
    return str(v)


_SEAM_TEXT = {}


def _seam_text() -> str:
    if not _SEAM_TEXT:
        import tempfile
        from pathlib import Path

        with tempfile.TemporaryDirectory() as d:
            write_seam_csv(BUILTIN_SEAMS["curved-panel"](spacing=0.08), Path(d) / "s.csv")
            _SEAM_TEXT["t"] = (Path(d) / "s.csv").read_text()
    return _SEAM_TEXT["t"]


@st.composite
def seam_files(draw) -> bytes:
    """A valid seam CSV with cells, rows, the header or the comment lines spoilt."""
    lines = _seam_text().splitlines()
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(lines) - 1))
        action = draw(st.sampled_from(["cell", "cell", "drop", "repeat", "fields", "comment"]))
        if action == "cell":
            cells = lines[i].split(",")
            j = draw(st.integers(0, len(cells) - 1))
            cells[j] = draw(TOKENS)
            lines[i] = ",".join(cells)
        elif action == "drop":
            lines.pop(i)
            if not lines:
                lines = [""]
        elif action == "repeat":
            lines.insert(i, lines[i])
        elif action == "fields":
            lines[i] = lines[i] + "," + draw(TOKENS)
        else:
            what = draw(st.sampled_from(["unit", "fixture"]))
            value = " ".join(draw(st.lists(TOKENS, min_size=0, max_size=7)))
            lines.insert(0, f"# {what}: {value}")
    return _encode("\n".join(lines) + "\n", draw(ENCODINGS))


@st.composite
def recordings(draw) -> tuple[bytes, list]:
    """A small accelerometer CSV (columns, rows and values drawn) and vibration options;
    mostly well-formed, so that the analysis itself is fuzzed too."""
    header = draw(
        st.sampled_from(["t,x,y,z"] * 4 + ["x,y,z", "time,a,b,c", "t,x,y", "x", "", "t;x;y;z"])
    )
    n = draw(st.sampled_from([0, 1, 2, 3, 10, 100] + [2000, 3000] * 3))
    fs = draw(st.sampled_from([1000.0, 2000.0]))
    base = draw(st.sampled_from(["sine", "sine", "zeros"]))
    cols = max(1, len(header.split(",")))
    timed = header.split(",")[0] in ("t", "time")
    rows = []
    for k in range(n):
        vals = [f"{k / fs:.6f}"]
        if base == "sine":
            vals += [f"{((k * (c + 3)) % 17) / 17 - 0.5:.4f}" for c in range(3)]
        else:
            vals += ["0"] * 3
        rows.append(",".join(vals[:cols] if timed else vals[1 : cols + 1]))
    for _ in range(draw(st.sampled_from([0, 0, 0, 1, 3]))):
        if rows:
            rows[draw(st.integers(0, len(rows) - 1))] = draw(TOKENS)
    text = "\n".join([header, *rows]) + "\n"
    opts = []
    if draw(st.booleans()) or not timed:
        opts += ["--fs", draw(st.sampled_from([str(fs)] * 4 + ["0", "-5", "nan", "1e308"]))]
    duration = n / fs
    for name in draw(st.lists(st.sampled_from(["a", "b", "a", "c"]), min_size=1, max_size=3)):
        lo = draw(st.floats(-0.05, duration * 0.8, allow_nan=False))
        hi = lo + draw(st.floats(-0.05, duration * 0.5, allow_nan=False))
        opts += ["--window", name, f"{lo:.4f}", f"{hi:.4f}"]
    sometimes = st.sampled_from([False, False, True])
    if draw(sometimes):
        opts += ["--rpm", draw(st.sampled_from(["2200", "2200", "0", "1e9", "nan", "-1", "60"]))]
    if draw(sometimes):
        opts += ["--lowpass", draw(st.sampled_from(["200", "1e-9", "499.9", "5000", "inf"]))]
    if draw(sometimes):
        opts += ["--spindle-band", *draw(st.sampled_from([["300", "400"], ["10", "5"]]))]
    if draw(sometimes):
        opts += ["--harmonics", draw(st.sampled_from(["1", "3", "0", "51", "x"]))]
    encoding = draw(st.sampled_from(["utf-8"] * 6 + ["utf-16", "latin-1"]))
    return _encode(text, encoding), opts


OPTION_VALUES = {
    "--tilt": TOKENS,
    "--fd": TOKENS,
    "--fr": TOKENS,
    "--fl": TOKENS,
    "--keepout-radius": TOKENS,
    "--keepout-height": TOKENS,
    "--spacing": st.sampled_from(["40", "80", "0", "-1", "nan", "1e-12", "abc", "1e308"]),
    "--config": st.sampled_from(["auto", "back/down/flip", "front/up/noflip", "up", ""]),
    "--seam": st.sampled_from(["straight", "saddle", "curved-panel", "nope", ""]),
    "--seam-unit": st.sampled_from(["mm", "M", "furlong"]),
    "--robot": st.sampled_from(["fsw-heavy", "nope", ""]),
}
OPT_ONLY = {
    "--method": st.sampled_from(["de", "pso", "ddpso", "spso2011", "cmaes", "random", "x"]),
    "--seed": st.sampled_from(["0", "7", "-1", "4294967296", "1.5", "abc"]),
    "--budget": st.sampled_from(["1", "50", "0", "-3", "abc"]),
}
METHOD_NAMES = ["de", "pso", "ddpso", "spso2011", "cmaes", "random"]
SETTINGS_KEYS = [
    "popsize",
    "mutation",
    "recombination",
    "strategy",
    "w",
    "c1",
    "n_particles",
    "T_s",
    "delta_n",
    "n_min",
    "sigma0",
    "incpopsize",
    "batch",
    "vmax_frac",
    "x",
]


@st.composite
def command_lines(draw) -> list:
    """evaluate / directions / optimize / study with options drawn from the case options;
    ``{out}`` stands for a fresh output folder."""
    command = draw(st.sampled_from(["evaluate", "directions", "optimize", "optimize", "study"]))
    args = [command]
    if command == "evaluate":
        args += (
            ["--placement", *[draw(TOKENS) for _ in range(6)]]
            if draw(st.booleans())
            else (PLACEMENT)
        )
    if command == "directions":
        if draw(st.booleans()):
            args += ["--tcp", *[draw(TOKENS) for _ in range(3)]]
        names = ["--tilt", "--fd", "--fr", "--fl", "--robot"]
    else:
        names = list(OPTION_VALUES)
    for name in draw(st.lists(st.sampled_from(names), max_size=4, unique=True)):
        args += [name, draw(OPTION_VALUES[name])]
    if command != "directions" and "--spacing" not in args:
        args += ["--spacing", "40"]
    if command == "study":
        methods = draw(st.lists(st.sampled_from([*METHOD_NAMES, "x", ""]), min_size=1, max_size=2))
        args += ["--methods", ",".join(methods), "--runs", draw(st.sampled_from(["1", "2", "0"]))]
        args += ["--out", "{out}", "--jobs", draw(st.sampled_from(["1", "1", "0", "64"]))]
        if draw(st.booleans()):
            args += ["--reference", draw(TOKENS)]
    if command in ("optimize", "study"):
        for name in draw(st.lists(st.sampled_from(list(OPT_ONLY)), max_size=2, unique=True)):
            if command == "optimize" or name != "--method":
                args += [name, draw(OPT_ONLY[name])]
        if "--budget" not in args:
            args += ["--budget", "100" if command == "optimize" else "40"]
        prefix = f"{draw(st.sampled_from(METHOD_NAMES))}." if command == "study" else ""
        for _ in range(draw(st.integers(0, 2))):
            key = draw(st.sampled_from(SETTINGS_KEYS))
            args += ["--set", f"{prefix}{key}={draw(TOKENS)}"]
        for _ in range(draw(st.integers(0, 2))):
            var = draw(st.sampled_from([*"xyzABC", "q"]))
            if draw(st.booleans()):
                args += ["--fix", var, draw(TOKENS)]
            else:
                args += ["--bound", var, draw(TOKENS), draw(TOKENS)]
    return [*args, "--json"]


# --- the properties, each in both profiles ----------------------------------------------


def _robot_case(tmp_path, data):
    (tmp_path / "r.toml").write_bytes(data)
    check(["directions", "--robot", tmp_path / "r.toml", "--json"])


def _seam_case(tmp_path, data):
    (tmp_path / "s.csv").write_bytes(data)
    check(["evaluate", *PLACEMENT, "--seam", tmp_path / "s.csv", "--json"])


def _recording_case(tmp_path, case):
    data, opts = case
    (tmp_path / "r.csv").write_bytes(data)
    check(["vibration", tmp_path / "r.csv", *opts, "--json"], nulls_allowed=True)


def _command_case(tmp_path, args):
    out = tmp_path / "out"
    if out.exists():
        shutil.rmtree(out)
    check([str(out) if a == "{out}" else a for a in args])


CASES = {
    "robot_files": (robot_files(), _robot_case),
    "seam_files": (seam_files(), _seam_case),
    "recordings": (recordings(), _recording_case),
    "command_lines": (command_lines(), _command_case),
}


def _make(name: str, prof: str):
    strategy, body = CASES[name]

    @profile(prof)
    @given(data=strategy)
    def test(tmp_path, data):
        body(tmp_path, data)

    test.__name__ = f"test_fuzz_{name}_{prof}"
    test.__doc__ = f"{name}: {EXAMPLES[prof]} generated inputs keep the CLI contract."
    return pytest.mark.slow(test) if prof == "long" else test


for _name in CASES:
    for _prof in EXAMPLES:
        globals()[f"test_fuzz_{_name}_{_prof}"] = _make(_name, _prof)


# --- damaged study and run folders ------------------------------------------------------

#: --jobs 1: the runs in this process (a pool's two spawned workers cost seconds per resume,
#: and the damaged folder is read and refused by the parent either way; the pool's own
#: resume and Ctrl-C are tests/study/test_resume.py's)
STUDY = ["study", "--methods", "random", "--runs", "2", "--budget", "60", "--spacing", "80"]
STUDY += ["--jobs", "1"]


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    """A finished study and a finished run, to be copied and damaged."""
    root = tmp_path_factory.mktemp("pristine")
    res = CliRunner().invoke(cli, [*STUDY, "--out", str(root / "study"), "--json"])
    assert res.exit_code == 0, res.output
    res = CliRunner().invoke(
        cli, ["optimize", "--budget", "60", "--spacing", "80", "--out", str(root / "run")]
    )
    assert res.exit_code == 0, res.output
    return root


@st.composite
def damage(draw) -> tuple:
    """Which file of the folder to spoil, and how: truncate, garble bytes, empty, delete,
    or replace by other valid JSON."""
    kind = draw(st.sampled_from(["study", "run"]))
    names = {
        "study": ["study.json", "runs/random-000.json", "runs/random-001.json", "stats.json"],
        "run": ["result.json", "result.json", "points.csv"],
    }[kind]
    name = draw(st.sampled_from(names))
    how = draw(st.sampled_from(["truncate", "garble", "empty", "delete", "json", "value"]))
    return (
        kind,
        name,
        how,
        draw(st.floats(0, 1)),
        draw(st.binary(max_size=8)),
        draw(st.sampled_from(["[]", "{}", "null", '{"method": 1}', '"x"', "1e999", "NaN"])),
    )


JSON_VALUES = [None, "x", -1, 0, 1e308, 2.5, [], {}, True, [1, 2], {"a": 1}]


def _spoil_value(raw: bytes, where: float, other: str) -> bytes:
    """One value somewhere in a JSON document replaced by another of another type."""
    try:
        doc = json.loads(raw)
    except ValueError:
        return raw
    node, path = doc, []
    while isinstance(node, dict | list) and node:
        keys = list(node) if isinstance(node, dict) else list(range(len(node)))
        key = keys[int(where * 997) % len(keys)]
        path.append(key)
        if not isinstance(node[key], dict | list) or int(where * 10_007) % 3 == 0:
            node[key] = JSON_VALUES[int(where * 7919 + len(other)) % len(JSON_VALUES)]
            break
        node = node[key]
    return json.dumps(doc).encode()


def _damage_case(tmp_path, case):
    kind, name, how, where, junk, other = case
    root = _FOLDERS["root"]
    folder = tmp_path / kind
    if folder.exists():
        shutil.rmtree(folder)
    shutil.copytree(root / kind, folder)
    path = folder / name
    raw = path.read_bytes()
    cut = int(where * len(raw))
    path.write_bytes(
        {
            "truncate": raw[:cut],
            "garble": raw[:cut] + junk + raw[cut + len(junk) :],
            "empty": b"",
            "delete": b"",
            "json": other.encode(),
            "value": _spoil_value(raw, where, other) if name.endswith(".json") else raw,
        }[how]
    )
    if how == "delete":
        path.unlink()
    if kind == "study":
        check([*STUDY, "--out", folder, "--json"])
        for f in (folder / "runs").glob("*.json"):  # a resume leaves every run whole
            json.loads(f.read_text())
    elif name == "result.json" and (how not in ("garble", "value") or _FOLDERS["full"]):
        check(["report", folder, "--json"])  # a report that works draws figures: seconds


_FOLDERS = {}
#: a damaged folder costs a resume or a report: fewer examples than the file generators
DAMAGE_EXAMPLES = {"short": 40, "long": 150}


def _make_damage(prof: str):
    @profile(prof, DAMAGE_EXAMPLES[prof])
    @given(case=damage())
    def test(tmp_path, folders, case):
        _FOLDERS["root"], _FOLDERS["full"] = folders, prof == "long"
        _damage_case(tmp_path, case)

    test.__name__ = f"test_fuzz_damaged_folders_{prof}"
    test.__doc__ = "Damaged study and run folders: resumed or refused in one line, never a crash."
    return pytest.mark.slow(test) if prof == "long" else test


test_fuzz_damaged_folders_short = _make_damage("short")
test_fuzz_damaged_folders_long = _make_damage("long")
