"""Atomic writes: nothing half-written, and an error names the file the user asked for."""

import errno
import os

import pytest

from weldplace import io
from weldplace.cli.boundary import describe


def _no_space(fh):
    fh.write("half")
    raise OSError(errno.ENOSPC, "No space left on device")


@pytest.mark.parametrize(
    "writer",
    [
        lambda p: io.write_atomic(p, _no_space),
        lambda p: io.write_bytes_atomic(p, lambda fh: _raise()),
    ],
    ids=["text", "bytes"],
)
def test_a_failed_write_names_the_target_and_leaves_nothing(tmp_path, writer):
    """A disk full while writing said "unexpected OSError: [Errno 28] …" (no file named),
    a refused temporary file named ``.result.json.x1y2.tmp``."""
    target = tmp_path / "result.json"
    with pytest.raises(OSError) as err:
        writer(target)
    assert err.value.filename == str(target)
    _, msg, code = describe(err.value)
    assert msg.startswith(f"{target}: No space left on device") and code == 1
    assert list(tmp_path.iterdir()) == []


def _raise():
    raise OSError(errno.ENOSPC, "No space left on device")


def test_a_refused_temporary_file_is_named_as_the_target(tmp_path, monkeypatch):
    target = tmp_path / "modes.json"

    def refuse(dir, prefix, suffix):
        raise PermissionError(errno.EACCES, "Permission denied", f"{dir}/{prefix}abcd{suffix}")

    monkeypatch.setattr(io.tempfile, "mkstemp", refuse)
    with pytest.raises(OSError) as err:
        io.write_text_atomic(target, "{}")
    assert err.value.filename == str(target) and ".tmp" not in describe(err.value)[1]
    assert describe(err.value)[2] == 2  # bad path: exit 2


def test_a_failed_rename_names_the_target(tmp_path):
    target = tmp_path / "folder"
    (target / "inside").mkdir(parents=True)  # a non-empty folder cannot be replaced by a file
    with pytest.raises(OSError) as err:
        io.write_text_atomic(target, "x")
    assert err.value.filename == str(target) and err.value.filename2 is None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder"]


def test_an_unreadable_source_keeps_its_own_name(tmp_path):
    with pytest.raises(OSError) as err:
        io.copy_file_atomic(tmp_path / "missing.csv", tmp_path / "copy.csv")
    assert err.value.filename == str(tmp_path / "missing.csv")
    assert os.listdir(tmp_path) == []
