"""Studies that survive damage: checked run files, hashed inputs, Ctrl-C, dead parents."""

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from weldplace.errors import InputError, StudyError
from weldplace.objective.spec import ProblemSpec
from weldplace.study.study import StudyPlan, run_path, run_study

SPEC = ProblemSpec(spacing_mm=40.0)


def plan(spec=SPEC, **kw):
    args = {"problem": spec, "methods": ("random",), "runs": 3, "budget": 200, "seed": 1}
    args.update(kw)
    return StudyPlan(**args)


def test_damaged_and_missing_runs_are_rerun_and_said(tmp_path):
    p = plan()
    run_study(p, tmp_path)
    good = json.loads(run_path(tmp_path, "random", 0).read_text())
    text = run_path(tmp_path, "random", 0).read_text()
    run_path(tmp_path, "random", 0).write_text(text[: len(text) // 2])  # truncated
    run_path(tmp_path, "random", 1).unlink()  # missing
    notes, seen = [], []
    run_study(p, tmp_path, on_run=lambda d, t, r: seen.append(d), notify=notes.append)
    assert seen == [2, 3]  # two re-run, one kept
    assert len(notes) == 1 and "random-000.json" in notes[0] and "damaged" in notes[0]
    again = json.loads(run_path(tmp_path, "random", 0).read_text())
    assert again["placement"] == good["placement"]  # the same run again


def test_run_file_of_another_run_counts_as_damaged(tmp_path):
    p = plan()
    run_study(p, tmp_path)
    rec = json.loads(run_path(tmp_path, "random", 2).read_text())
    rec["seed"] += 1
    run_path(tmp_path, "random", 2).write_text(json.dumps(rec))
    notes = []
    run_study(p, tmp_path, notify=notes.append)
    assert "random-002.json" in notes[0]


@pytest.mark.parametrize("text", ["", "{", "[1, 2]", "\x00\x01binary"])
def test_damaged_study_json_is_refused(tmp_path, text):
    run_study(plan(), tmp_path)
    (tmp_path / "study.json").write_text(text)
    with pytest.raises(StudyError, match=r"study\.json") as err:
        run_study(plan(), tmp_path)
    assert "--out" in err.value.hint or "remove" in err.value.hint


def test_resume_with_an_edited_seam_file_is_refused_naming_it(tmp_path):
    seam = tmp_path / "seam.csv"
    seam.write_text(
        "# unit: mm\nx,y,z,nx,ny,nz\n-300,0,100,0,0,1\n0,0,100,0,0,1\n300,0,100,0,0,1\n"
    )
    spec = ProblemSpec(seam=str(seam)).absolute()
    assert Path(spec.seam).is_absolute()
    run_study(plan(spec), tmp_path / "s")
    head = json.loads((tmp_path / "s" / "study.json").read_text())
    assert head["inputs"]["seam"]["path"] == str(seam) and head["inputs"]["seam"]["sha256"]
    assert len(head["inputs_sha256"]) == 64
    with seam.open("a") as fh:
        fh.write("400,0,100,0,0,1\n")
    with pytest.raises(InputError, match=r"seam file .*seam\.csv changed"):
        run_study(plan(spec), tmp_path / "s")


def test_resume_with_other_settings_names_the_difference(tmp_path):
    run_study(plan(), tmp_path)
    with pytest.raises(InputError, match=r"settings\.random\.batch: null → 20"):
        run_study(plan(settings={"random": {"batch": 20}}), tmp_path)


def test_results_follow_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        run_study(plan(), tmp_path)
    finally:
        os.umask(old)
    for f in (tmp_path / "study.json", tmp_path / "stats.json", run_path(tmp_path, "random", 0)):
        assert f.stat().st_mode & 0o777 == 0o644, f


@contextlib.contextmanager
def _study_process(out: Path):
    """A long study in its own process group; the group is killed on the way out, so a
    failed check leaves no study running (it would load the machine for minutes)."""
    args = ["study", "--methods", "pso", "--runs", "8", "--budget", "6000", "--spacing", "2"]
    args += ["--tolerance-position", "0", "--tolerance-angle", "0"]  # runs of seconds
    proc = subprocess.Popen(
        [sys.executable, "-m", "weldplace", *args, "--jobs", "2", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's foreground job
        # Ctrl-C as in a terminal, however the suite was started: a shell's background job
        # (`cmd &`) ignores SIGINT, and an ignored signal stays ignored across exec
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        yield proc
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def _wait(cond, timeout=300.0):
    """Until ``cond()``; the study's first run may take minutes on a loaded 2-core machine
    (the suite runs two files at once): what is timed is the stop, not this wait."""
    t0 = time.monotonic()
    while not cond():
        assert time.monotonic() - t0 < timeout
        time.sleep(0.05)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_stops_a_study_at_once_and_keeps_finished_runs(tmp_path):
    out = tmp_path / "s"
    with _study_process(out) as proc:
        _wait(lambda: len(list((out / "runs").glob("*.json"))) >= 1 if out.exists() else False)
        t0 = time.monotonic()
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C in a terminal does
        _, err = proc.communicate(timeout=30)
        stop = time.monotonic() - t0
    assert proc.returncode == 130, err
    assert stop < 5.0, stop
    lines = err.strip().splitlines()
    assert lines[-1].startswith("error: ") and "interrupted" in lines[-1] and "resume" in lines[-1]
    assert "Traceback" not in err
    kept = sorted((out / "runs").glob("*.json"))
    assert 1 <= len(kept) < 8
    for f in kept:
        json.loads(f.read_text())  # every kept run is whole
    assert not list((out / "runs").glob(".*.tmp"))


def _children(pid: int) -> list[int]:
    kids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid and fields[0] != "Z":
                kids.append(int(d.name))
    return kids


def _running(pid: int) -> bool:
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")
def test_workers_exit_when_the_parent_is_killed(tmp_path):
    with _study_process(tmp_path / "s") as proc:
        _wait(lambda: len(_children(proc.pid)) >= 2)
        kids = _children(proc.pid)
        time.sleep(0.5)
        proc.kill()
        proc.wait()
        # a worker notices its parent gone at its next poll: seconds, more under load
        _wait(lambda: not any(_running(k) for k in kids), timeout=30.0)


def test_resume_diff_shows_where_obstacle_lists_differ(tmp_path):
    """A resume into a study with other obstacles cut both lists at 57 characters, so both
    sides of the diff read the same; it names the obstacle and field that differ."""
    from weldplace.cell.obstacles import Box

    boxes = [Box(f"column-{k}", (0.4, 0.4, 2.5), (1.5, 1.5 + k, 1.25), 15.0) for k in range(3)]
    moved = [*boxes[:2], Box("column-2", (0.4, 0.4, 2.5), (1.5, 3.6, 1.25), 15.0)]
    run_study(plan(spec=ProblemSpec(spacing_mm=40.0, obstacles=tuple(boxes)), runs=1), tmp_path)
    other = plan(spec=ProblemSpec(spacing_mm=40.0, obstacles=tuple(moved)), runs=1)
    with pytest.raises(InputError) as err:
        run_study(other, tmp_path)
    msg = str(err.value)
    assert "problem.obstacles[2].centre[1]: 3.5 → 3.6" in msg, msg
    fewer = plan(spec=ProblemSpec(spacing_mm=40.0, obstacles=tuple(boxes[:2])), runs=1)
    with pytest.raises(InputError, match=r"obstacles: 3 → 2 items \(dropped from \[2\]"):
        run_study(fewer, tmp_path)


def test_long_values_are_cut_where_they_differ():
    from weldplace.study.study import _differences

    a, b = "x" * 100 + "A" + "y" * 50, "x" * 100 + "B" + "y" * 50
    (line,) = _differences({"k": a}, {"k": b})
    old, new = line.removeprefix("k: ").split(" → ")
    assert old != new and "A" in old and "B" in new
