"""Reading CSV and TDMS recordings, and the bad-input cases."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli
from weldplace.errors import VibrationError
from weldplace.vibration.recording import G, read_csv, read_recording, read_tdms

FS = 2000.0


def signal(n=4000):
    t = np.arange(n) / FS
    return t, np.stack(
        [
            0.5 * np.sin(2 * np.pi * 36.7 * t),
            0.2 * np.cos(2 * np.pi * 50 * t),
            0.1 * np.sin(2 * np.pi * 10 * t),
        ],
        axis=1,
    )


def write_csv(path, t, x, header="time,x,y,z"):
    rows = [header] + [",".join(f"{v:.9g}" for v in (ti, *xi)) for ti, xi in zip(t, x, strict=True)]
    path.write_text("\n".join(rows) + "\n")


def test_csv_with_time_column(tmp_path):
    t, x = signal()
    write_csv(tmp_path / "r.csv", t, x)
    rec = read_csv(tmp_path / "r.csv")
    assert rec.fs == pytest.approx(FS)
    np.testing.assert_allclose(rec.data, x, atol=1e-9)


def test_csv_by_position_fs_and_unit(tmp_path):
    t, x = signal()
    write_csv(tmp_path / "r.csv", t, x * G, header="t,a1,a2,a3")
    rec = read_csv(
        tmp_path / "r.csv", columns=["4", "3", "2"], time_column=None, fs=FS, unit="m/s2"
    )
    np.testing.assert_allclose(rec.data, x[:, ::-1], atol=1e-9)


def test_tdms_round_trip(tmp_path):
    from nptdms import ChannelObject, TdmsWriter

    _, x = signal()
    path = tmp_path / "r.tdms"
    with TdmsWriter(path) as w:
        w.write_segment(
            [
                ChannelObject("accel", name, x[:, k], properties={"wf_increment": 1 / FS})
                for k, name in enumerate("xyz")
            ]
        )
    rec = read_tdms(path)
    assert rec.fs == pytest.approx(FS)
    np.testing.assert_allclose(rec.data, x)
    rec2 = read_recording(path, columns=["z", "y", "x"])
    np.testing.assert_allclose(rec2.data, x[:, ::-1])
    with pytest.raises(VibrationError, match="no channel 'w'"):
        read_tdms(path, columns=["w", "y", "x"])
    with pytest.raises(VibrationError, match="disagrees"):
        read_tdms(path, fs=1000.0)


@pytest.mark.parametrize(
    "mutate, kw, message",
    [
        (lambda t, x: (t, x), {"columns": ["x", "y", "q"]}, "no column 'q'"),
        (lambda t, x: (t, np.where(np.arange(len(t))[:, None] == 10, np.nan, x)), {}, "sample 11"),
        (lambda t, x: (np.concatenate([t[:50], t[49:-1]]), x), {}, "not increasing"),
        (lambda t, x: (t, x), {"fs": 1000.0}, "disagrees"),
        (lambda t, x: (t * np.linspace(1, 1.5, len(t)), x), {}, "evenly"),
    ],
)
def test_bad_recordings(tmp_path, mutate, kw, message):
    t, x = mutate(*signal())
    write_csv(tmp_path / "r.csv", t, x)
    with pytest.raises(VibrationError, match=message):
        read_csv(tmp_path / "r.csv", **kw)


def test_no_time_no_fs(tmp_path):
    _, x = signal()
    (tmp_path / "r.csv").write_text("x,y,z\n" + "\n".join(",".join(map(str, r)) for r in x))
    with pytest.raises(VibrationError, match="--fs"):
        read_csv(tmp_path / "r.csv")


def test_cli_demo_json_and_figures(tmp_path):
    res = CliRunner().invoke(cli, ["vibration", "--demo", "--json", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["fs"] == 25000.0
    w = doc["windows"]["weld"]
    assert len(w["rms"]) == 3 and w["harmonics"][0]["order"] == 1
    assert w["harmonics"][0]["freq_hz"] == pytest.approx(36.67, abs=0.2)
    assert "weld_vs_idle" in doc["changes"]
    assert (tmp_path / "vibration_signal.png").stat().st_size > 10_000
    assert (tmp_path / "analysis.json").is_file()


def test_cli_file_with_windows(tmp_path):
    t, x = signal(20000)
    write_csv(tmp_path / "r.csv", t, x)
    res = CliRunner().invoke(
        cli,
        [
            "vibration",
            str(tmp_path / "r.csv"),
            "--rpm",
            "2202",
            "--window",
            "a",
            "0",
            "4",
            "--window",
            "b",
            "5",
            "9",
        ],
    )
    assert res.exit_code == 0, res.output
    assert "36.7" in res.output and "b_vs_a" in res.output


@pytest.mark.parametrize(
    "args, message",
    [
        ([], "--demo"),
        (["--demo", "--window", "a", "5", "2"], "must follow"),
        (["missing.csv"], "missing.csv"),
        (["--demo", "--window", "a", "50", "70"], "outside the recording"),
    ],
)
def test_cli_bad_input(args, message):
    res = CliRunner().invoke(cli, ["vibration", *args, "--json"])
    assert_clean_error(res, 2)
    assert message in res.stderr


def test_an_all_zero_idle_window_says_so(tmp_path):
    """An all-zero recording (a sensor unplugged) printed ``weld_vs_idle +nan% +nan% +nan%``:
    the text says n/a and why, the JSON has null with a note beside it."""
    t = np.arange(0, 4.0, 1 / 2000)
    write_csv(tmp_path / "zero.csv", t, np.zeros((len(t), 3)))
    args = ["vibration", str(tmp_path / "zero.csv"), "--window", "idle", "0", "1.5"]
    args += ["--window", "weld", "2", "3.5"]
    res = CliRunner().invoke(cli, args)
    assert res.exit_code == 0, res.output
    assert "nan" not in res.stdout.lower()
    line = next(ln for ln in res.stdout.splitlines() if ln.startswith("weld_vs_idle"))
    assert line.split()[1:] == ["n/a"] * 3
    assert "note: window 'idle': the RMS is zero on x, y, z (a sensor unplugged" in res.stdout
    doc = json.loads(CliRunner().invoke(cli, [*args, "--json"]).stdout)
    assert doc["changes"]["weld_vs_idle"] == [None, None, None]
    assert "RMS is zero on x, y, z" in doc["changes"]["weld_vs_idle_note"]


def test_a_silent_axis_alone_is_null_the_others_are_numbers():
    from weldplace.vibration.analysis import WindowResult, percent_change, silent_note

    assert percent_change(np.array([1.2, 1.0, 0.5]), np.array([1.0, 0.0, 0.5])) == [
        pytest.approx(20.0),
        None,
        0.0,
    ]
    ref = WindowResult("idle", 0.0, 1.0, np.array([1.0, 0.0, 0.5]), None)
    assert "zero on y " in silent_note(ref)
