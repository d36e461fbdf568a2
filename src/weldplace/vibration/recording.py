"""Accelerometer recordings: three axes in g at a known sampling rate, from CSV or TDMS."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from weldplace.errors import VibrationError
from weldplace.files import read_text

G = 9.80665  # m/s² per g
UNITS = {"g": 1.0, "m/s2": 1.0 / G}
#: consecutive NaN samples that make a recording unusable (shorter gaps are too)
AXES = ("x", "y", "z")


@dataclass(frozen=True, eq=False)
class Recording:
    """``data (n, 3)`` accelerations [g] sampled at ``fs`` [Hz], starting at ``t0`` [s]."""

    data: np.ndarray
    fs: float
    t0: float = 0.0
    source: str = ""
    axes: tuple[str, ...] = AXES

    @property
    def n(self) -> int:
        return len(self.data)

    @property
    def duration(self) -> float:
        return self.n / self.fs

    @property
    def time(self) -> np.ndarray:
        return self.t0 + np.arange(self.n) / self.fs

    def window(self, start: float, end: float) -> np.ndarray:
        """Samples with ``start ≤ t < end`` [s], ``(k, 3)``."""
        if not (self.t0 <= start < end <= self.t0 + self.duration + 1e-9):
            raise VibrationError(
                f"{self.source}: window {start:g}–{end:g} s lies outside the recording "
                f"({self.t0:g}–{self.t0 + self.duration:g} s)"
            )
        i0 = round((start - self.t0) * self.fs)
        i1 = round((end - self.t0) * self.fs)
        return self.data[i0:i1]


def _check(data: np.ndarray, source: str, names) -> None:
    bad = ~np.isfinite(data)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise VibrationError(
            f"{source}: {int(bad.sum())} missing or non-numeric samples, the first at sample "
            f"{row + 1} of column {names[col]!r}; fill or cut the gap before analysing"
        )


def _rate_from_time(t: np.ndarray, source: str, fs: float | None) -> float:
    if len(t) < 2:
        raise VibrationError(f"{source}: {len(t)} sample(s): a recording needs at least 2")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0)) + 2
        raise VibrationError(f"{source}: the time column is not increasing (at sample {i})")
    rate = 1.0 / float(np.median(dt))
    if np.max(np.abs(dt - 1.0 / rate)) > 0.01 / rate:
        raise VibrationError(f"{source}: the time column is not evenly sampled")
    if fs is not None and abs(rate - fs) > 1e-3 * fs:
        raise VibrationError(
            f"{source}: --fs {fs:g} Hz disagrees with the time column ({rate:.6g} Hz)"
        )
    return rate


def read_csv(
    path: str | Path,
    fs: float | None = None,
    columns: list[str] | None = None,
    time_column: str | None = "auto",
    unit: str = "g",
) -> Recording:
    """Read a CSV with a header. ``columns`` names (or 1-based positions) the x, y, z
    columns (default: x, y, z or the first three after the time); ``time_column`` "auto"
    takes a column named t, time or time_s if present, None means use ``fs``."""
    path = Path(path)
    unit = unit.lower()
    if unit not in UNITS:
        raise VibrationError(f"unit {unit!r}: use one of {', '.join(UNITS)}")
    if not path.is_file():
        raise VibrationError(f"{path}: no such file")
    text = read_text(path, VibrationError, "recording")
    reader = csv.reader(row for row in text.splitlines() if not row.startswith("#"))
    try:
        header = [h.strip() for h in next(reader)]
    except StopIteration:
        raise VibrationError(f"{path}: empty file") from None
    rows = list(reader)
    lower = [h.lower() for h in header]

    def col(spec: str) -> int:
        if spec.isdigit() and 1 <= int(spec) <= len(header):
            return int(spec) - 1
        if spec.lower() in lower:
            return lower.index(spec.lower())
        raise VibrationError(f"{path}: no column {spec!r} (columns: {', '.join(header)})")

    t_idx = None
    if time_column == "auto":
        t_idx = next((lower.index(n) for n in ("t", "time", "time_s") if n in lower), None)
    elif time_column is not None:
        t_idx = col(time_column)
    if columns:
        if len(columns) != 3:
            raise VibrationError("give exactly three columns: x y z")
        idx = [col(c) for c in columns]
    elif all(a in lower for a in AXES):
        idx = [lower.index(a) for a in AXES]
    else:
        rest = [i for i in range(len(header)) if i != t_idx]
        if len(rest) < 3:
            raise VibrationError(f"{path}: need three acceleration columns, found {len(rest)}")
        idx = rest[:3]
    want = ([t_idx] if t_idx is not None else []) + idx
    arr = np.full((len(rows), len(want)), np.nan)
    for r, row in enumerate(rows):
        for c, i in enumerate(want):
            try:
                arr[r, c] = float(row[i])
            except (ValueError, IndexError):
                pass
    names = [header[i] for i in want]
    _check(arr, str(path), names)
    if t_idx is not None:
        rate = _rate_from_time(arr[:, 0], str(path), fs)
        t0, data = float(arr[0, 0]), arr[:, 1:]
    else:
        if fs is None:
            raise VibrationError(f"{path}: no time column; give the sampling rate with --fs")
        rate, t0, data = fs, 0.0, arr
    return Recording(data * UNITS[unit], float(rate), t0, str(path))


def read_tdms(
    path: str | Path,
    fs: float | None = None,
    columns: list[str] | None = None,
    group: str | None = None,
    unit: str = "g",
) -> Recording:
    """Read a LabVIEW TDMS file (npTDMS): three channels of one group; the rate from
    ``wf_increment`` when the file has it, else ``fs``."""
    from nptdms import TdmsFile

    path = Path(path)
    if not path.is_file():
        raise VibrationError(f"{path}: no such file")
    with path.open("rb") as fh:
        if fh.read(4) != b"TDSm":  # every TDMS segment starts with this lead-in tag
            raise VibrationError(
                f"{path}: not a TDMS file (no TDSm lead-in)",
                "give a LabVIEW .tdms recording, or name a CSV recording .csv",
            )
    try:
        tdms = TdmsFile.read(path)
    except Exception as exc:  # npTDMS raises ValueError, KeyError, struct.error...
        raise VibrationError(
            f"{path}: not a readable TDMS file ({type(exc).__name__}: {exc})",
            "give a LabVIEW .tdms recording, or a CSV",
        ) from None
    groups = tdms.groups()
    if not groups:
        raise VibrationError(f"{path}: no groups")
    g = next((x for x in groups if x.name == group), None) if group else groups[0]
    if g is None:
        raise VibrationError(f"{path}: no group {group!r} ({', '.join(x.name for x in groups)})")
    chans = g.channels()
    names = [c.name for c in chans]
    if columns:
        missing = [c for c in columns if c not in names]
        if missing:
            raise VibrationError(
                f"{path}: no channel {missing[0]!r} in {g.name!r} (channels: {', '.join(names)})"
            )
        chans = [g[c] for c in columns]
    elif len(chans) < 3:
        raise VibrationError(f"{path}: group {g.name!r} has {len(chans)} channels, need 3")
    chans = chans[:3]
    n = min(len(c) for c in chans)
    data = np.stack([np.asarray(c[:n], dtype=float) for c in chans], axis=1)
    _check(data, str(path), [c.name for c in chans])
    inc = chans[0].properties.get("wf_increment")
    if inc:
        rate = 1.0 / float(inc)
        if fs is not None and abs(rate - fs) > 1e-3 * fs:
            raise VibrationError(
                f"{path}: --fs {fs:g} Hz disagrees with wf_increment ({rate:.6g} Hz)"
            )
    elif fs is None:
        raise VibrationError(f"{path}: no wf_increment; give the sampling rate with --fs")
    else:
        rate = fs
    return Recording(data * UNITS[unit], rate, 0.0, str(path))


def read_recording(path: str | Path, **kw) -> Recording:
    """CSV or TDMS by extension."""
    if str(path).lower().endswith(".tdms"):
        kw.pop("time_column", None)
        return read_tdms(path, **kw)
    return read_csv(path, **kw)
