"""Writing result files atomically: a failure leaves nothing half-written.

Used by every layer that writes results (optimize, study, report, vibration); reading the
user's files is `weldplace.files`.
"""

from __future__ import annotations

import csv
import os
import shutil
import tempfile
from collections.abc import Callable, Iterable
from contextlib import contextmanager
from pathlib import Path

from weldplace.files import file_mode


def check_targets(paths: Iterable, dirs: Iterable = ()) -> None:
    """Refuse, before anything is written, a target file that is a directory (or a
    target directory in ``dirs`` that is a file): naming it, not a temporary file."""
    from weldplace.errors import InputError

    dirs = {Path(d) for d in dirs}
    for p in map(Path, paths):
        if p in dirs and p.exists() and not p.is_dir():
            raise InputError(f"{p}: is a file, not a folder", "move it away and try again")
        if p not in dirs and p.is_dir():
            raise InputError(f"{p}: is a folder, not a file", "move it away and try again")


@contextmanager
def _temporary(path: Path):
    """A temporary file beside ``path`` (yields its descriptor and name), removed on any
    failure. An `OSError` on the way (no space, no permission, the rename) names ``path``,
    the file the user asked for, not the temporary file nor none at all."""
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:  # it names the temporary file it tried
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from None
    try:
        yield fd, tmp
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        if exc.filename in (None, tmp) and exc.filename2 in (None, tmp, str(path)):
            raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from None
        raise  # about another file (a source being read): its own name
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_atomic(path: str | Path, write: Callable) -> None:
    """Call ``write(fh)`` on a temporary file beside ``path``, then rename it into place."""
    path = Path(path)
    with _temporary(path) as (fd, tmp):
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
            write(fh)
        os.chmod(tmp, file_mode())  # mkstemp makes 0600; colleagues share results folders
        os.replace(tmp, path)


def write_bytes_atomic(path: str | Path, write: Callable) -> None:
    """Call ``write(fh)`` on a binary temporary file beside ``path``, then rename it into
    place (figures)."""
    path = Path(path)
    with _temporary(path) as (fd, tmp):
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.chmod(tmp, file_mode())
        os.replace(tmp, path)


def copy_file_atomic(src: str | Path, dst: str | Path) -> None:
    """Copy ``src`` byte for byte to ``dst`` (a temporary file renamed into place)."""
    dst = Path(dst)
    with _temporary(dst) as (fd, tmp):
        os.close(fd)
        shutil.copyfile(src, tmp)
        os.chmod(tmp, file_mode())
        os.replace(tmp, dst)


def write_text_atomic(path: str | Path, text: str) -> None:
    write_atomic(path, lambda fh: fh.write(text))


def write_csv_atomic(path: str | Path, rows: list[dict], columns: Iterable[str]) -> None:
    """Write ``rows`` (dicts) as CSV with ``columns``; empty cells for None, floats to 9
    significant digits, booleans as 1/0."""
    columns = list(columns)

    def write(fh):
        w = csv.DictWriter(fh, fieldnames=columns)
        w.writeheader()
        for row in rows:
            w.writerow({c: "" if row[c] is None else _fmt(row[c]) for c in columns})

    write_atomic(path, write)


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return f"{v:.9g}"
    return str(v)
