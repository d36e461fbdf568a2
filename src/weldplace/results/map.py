"""The folder of ``weldplace map --out``: ``map.json`` (grids, settings, bench, summary:
`map_record`), ``map.csv`` (one row per cell: TCP in mm, S, reason, configuration) and the
figure ``map.png``/``map.svg`` (drawn by the CLI's plotting layer, handed in as bytes).
A ``map.json`` in another results folder is drawn as a layer over its view."""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from weldplace.errors import StudyError
from weldplace.files import json_safe, load_json
from weldplace.io import check_targets, write_bytes_atomic, write_csv_atomic, write_text_atomic
from weldplace.objective.spec import ProblemSpec
from weldplace.objective.workspace import OK_CODE, PLANES, REASONS, WorkspaceMap
from weldplace.robot.ik import CONFIGURATIONS
from weldplace.stability.directions import FEEDS
from weldplace.version import __version__

RESULT_FILE = "map.json"
TABLE_FILE = "map.csv"
FIGURE_FILES = ("map.png", "map.svg")
FILES = (RESULT_FILE, TABLE_FILE, *FIGURE_FILES)
CSV_COLUMNS = ("x_mm", "y_mm", "z_mm", "S", "reason", "configuration")
KIND = "workspace_map"
#: largest |S| a map file may hold: beyond it the file was not written by weldplace
MAX_S = 1e6
#: 2: the reason codes are `Failure` (format 1 had 4 for the cell, 5 for a collision)
FORMAT_VERSION = 2
_HINT = "rerun weldplace map to write it again"
#: the keys of a map record that are not the grids: what ``map --json`` showed before it
#: printed the whole record
SUMMARY_KEYS = ("feasible_fraction", "S_max", "S_max_tcp_mm", "bench_S", "counts", "files")


def _sig6(x: float) -> float | None:
    return float(f"{x:.6g}") if math.isfinite(x) else None


def map_doc(m: WorkspaceMap, command: str = "") -> dict:
    """map.json of ``m``: settings, axes, grids (S to 6 significant digits, null where
    infeasible), the reason and configuration tables, the bench and a summary; the
    summary's numbers also at the top (`SUMMARY_KEYS`), as ``map --json`` prints them."""
    s = m.summary()
    tcp = s["S_max_tcp_m"]
    return {
        "kind": KIND,
        "version": __version__,
        "format": FORMAT_VERSION,
        "command": command,
        "settings": m.settings,
        "axes": list(m.axes),
        "u_m": m.u.tolist(),
        "v_m": m.v.tolist(),
        "S": [[_sig6(x) for x in row] for row in m.S.tolist()],
        "reason": m.reason.tolist(),
        "reasons": {str(k): name for k, name in REASONS.items()},
        "configuration": m.configuration.tolist(),
        "configurations": list(CONFIGURATIONS),
        "bench": m.bench,
        "summary": s,
        "feasible_fraction": s["feasible_fraction"],
        "S_max": s["S_max"],
        "S_max_tcp_mm": None if tcp is None else [1e3 * c for c in tcp],
        "bench_S": m.bench["S"][m.feed],
        "counts": {name: int((m.reason == k).sum()) for k, name in REASONS.items()},
        "files": list(FILES),
    }


def map_text(doc: dict) -> str:
    """Strict JSON text of a `map_doc`: one grid row per line (a 200 × 200 map stays a few
    hundred kB and readable), everything else indented."""
    safe = json_safe(doc)
    parts = []
    for key, value in safe.items():
        if key in ("S", "reason", "configuration"):
            rows = ",\n    ".join(
                json.dumps(r, separators=(",", ":"), allow_nan=False) for r in value
            )
            body = f"[\n    {rows}\n  ]"
        elif key in ("u_m", "v_m"):
            body = json.dumps(value, allow_nan=False)
        else:
            body = json.dumps(value, indent=2, allow_nan=False).replace("\n", "\n  ")
        parts.append(f"  {json.dumps(key)}: {body}")
    return "{\n" + ",\n".join(parts) + "\n}\n"


def _fail(path, what: str):
    raise StudyError(f"{path}: damaged map file: {what}", _HINT)


def _grid(path, doc, key, nv, nu, kind):
    """The ``(nv, nu)`` grid ``doc[key]``: numbers (or null for S) / integers."""
    rows = doc.get(key)
    if not (isinstance(rows, list) and len(rows) == nv):
        _fail(path, f"{key} must be {nv} rows")
    for r, row in enumerate(rows):
        if not (isinstance(row, list) and len(row) == nu):
            _fail(path, f"{key} row {r} must hold {nu} values")
        for x in row:
            ok = (
                x is None or (isinstance(x, int | float) and not isinstance(x, bool))
                if kind == "S"
                else isinstance(x, int) and not isinstance(x, bool) and x in kind
            )
            if not ok or (kind == "S" and x is not None and not abs(x) <= MAX_S):
                _fail(path, f"{key} row {r} holds {x!r}")
    if kind == "S":
        return np.array([[np.nan if x is None else x for x in row] for row in rows], dtype=float)
    return np.array(rows, dtype=np.int8)


def _axis(path, doc, key) -> np.ndarray:
    vals = doc.get(key)
    if not (
        isinstance(vals, list)
        and len(vals) >= 2
        and all(isinstance(x, int | float) and not isinstance(x, bool) for x in vals)
        and all(math.isfinite(x) for x in vals)
        and all(b > a for a, b in itertools.pairwise(vals))
    ):
        _fail(path, f"{key} must be at least 2 increasing finite numbers")
    return np.array(vals, dtype=float)


def _check_bench(path, bench) -> None:
    """``bench``: ``tcp_m`` 3 finite numbers [m], ``S`` per feed a number or null,
    ``on_plane`` true or false."""

    def num(x, lim):
        return isinstance(x, int | float) and not isinstance(x, bool) and abs(x) <= lim

    if not isinstance(bench, dict):
        _fail(path, "bench must be an object")
    tcp, S = bench.get("tcp_m"), bench.get("S")
    if not (isinstance(tcp, list) and len(tcp) == 3 and all(num(x, 1e3) for x in tcp)):
        _fail(path, "bench.tcp_m must be 3 finite numbers within ±1000 m")
    if not (isinstance(S, dict) and set(S) == set(FEEDS)):
        _fail(path, f"bench.S must give {', '.join(FEEDS)}")
    for f, x in S.items():
        if not (x is None or num(x, MAX_S)):
            _fail(path, f"bench.S[{f}] {x!r}")
    if not isinstance(bench.get("on_plane"), bool):
        _fail(path, "bench.on_plane must be true or false")


def rows(m: WorkspaceMap):
    """map.csv's rows, one per grid cell, as they are written (a 1000 × 1000 map would
    not fit in memory as a list of dicts)."""
    tcp = 1e3 * m.tcps()
    for i in range(len(m.v)):
        for j in range(len(m.u)):
            S = float(m.S[i, j])
            yield {
                "x_mm": float(tcp[i, j, 0]),
                "y_mm": float(tcp[i, j, 1]),
                "z_mm": float(tcp[i, j, 2]),
                "S": S if math.isfinite(S) else None,
                "reason": REASONS[int(m.reason[i, j])],
                "configuration": CONFIGURATIONS[int(m.configuration[i, j])],
            }


def write_map(folder: Path, m: WorkspaceMap, doc: dict, figure: dict[str, bytes]) -> None:
    """Every file of the folder, each written atomically once the map, its JSON text and
    the figure (``{"png": bytes, "svg": bytes}``) are computed (only the CSV's formatting
    runs while writing)."""
    folder = Path(folder)
    text = map_text(doc)
    check_targets([folder, *(folder / f for f in FILES)], dirs=(folder,))
    folder.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(folder / TABLE_FILE, rows(m), CSV_COLUMNS)
    write_text_atomic(folder / RESULT_FILE, text)
    for ext, data in figure.items():
        write_bytes_atomic(folder / f"map.{ext}", lambda fh, data=data: fh.write(data))


def map_spec(path: Path, m: WorkspaceMap) -> ProblemSpec:
    """The case a map file records (``settings.problem``)."""
    if not isinstance(m.settings.get("problem"), dict):
        _fail(path, "no settings.problem (the case)")
    try:
        return ProblemSpec.from_dict(m.settings["problem"])
    except (KeyError, TypeError, ValueError) as exc:
        _fail(path, f"settings.problem: {exc}")


@dataclass
class MapFolder:
    """A map folder read back: the map and its case."""

    folder: Path
    map: WorkspaceMap
    spec: ProblemSpec
    kind: str = "map"
    placement = None  #: no placement: the robot stands at the map's stiffest cell

    @property
    def record(self) -> dict:
        return {"settings": self.map.settings}


def read_map_folder(folder: Path) -> MapFolder:
    folder = Path(folder)
    m = read_map(folder / RESULT_FILE)
    return MapFolder(folder, m, map_spec(folder / RESULT_FILE, m))


def read_map(path) -> WorkspaceMap:
    """Read a map.json written by `map_doc`; a damaged or truncated file raises
    `StudyError` naming the file and the field."""
    doc = load_json(path, StudyError, "map file", _HINT)
    if not isinstance(doc, dict) or doc.get("kind") != KIND:
        _fail(path, f'kind is not "{KIND}"')
    try:
        s = doc["settings"]
        plane, level, feed = s["plane"], s["level_m"], s["feed"]
        tilt = s["tilt_deg"]
        bench = doc["bench"]
    except KeyError as exc:
        _fail(path, f"no {exc} field")
    except TypeError:
        _fail(path, "settings is not an object")
    if plane not in PLANES:
        _fail(path, f"settings.plane {plane!r}")
    if feed not in FEEDS:
        _fail(path, f"settings.feed {feed!r}")
    for name, x in (("settings.level_m", level), ("settings.tilt_deg", tilt)):
        if not (isinstance(x, int | float) and math.isfinite(x)):
            _fail(path, f"{name} {x!r}")
    if doc.get("axes") != (["x", "y"] if plane == "xy" else ["x", "z"]):
        _fail(path, f"axes {doc.get('axes')!r} do not fit plane {plane}")
    if abs(level) > 1e3 or abs(tilt) > 45.0:
        _fail(path, "settings.level_m beyond ±1000 m or settings.tilt_deg beyond ±45°")
    _check_bench(path, bench)
    u, v = _axis(path, doc, "u_m"), _axis(path, doc, "v_m")
    S = _grid(path, doc, "S", len(v), len(u), "S")
    if doc.get("reasons") != {str(k): name for k, name in REASONS.items()}:
        _fail(path, "its reasons table is not this weldplace's (an older map format)")
    reason = _grid(path, doc, "reason", len(v), len(u), REASONS)
    config = _grid(path, doc, "configuration", len(v), len(u), range(len(CONFIGURATIONS)))
    if np.any(np.isfinite(S) != (reason == OK_CODE)):
        _fail(path, "S and reason disagree (S is null exactly where the reason is not ok)")
    return WorkspaceMap(plane, float(level), feed, float(tilt), u, v, S, reason, config, bench, s)
