"""A case as one TOML file: read (`read_case`), written with comments (`case_text`), and
stored self-contained in a result folder (`write_case_folder`).

A `Case` is the problem (`ProblemSpec`) and the optimizer run. Paths in a case file are
relative to the file, so a result folder replays from anywhere:
``weldplace optimize --case run/case.toml``.
"""

from __future__ import annotations

import difflib
import json
import math
import tomllib
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

from weldplace.case.schema import (
    DEFAULT_METHOD,
    OBSTACLE_FIELDS,
    OPTIMIZER_FIELDS,
    SECTION_HELP,
    SECTIONS,
    described,
)
from weldplace.cell.meshes import MeshObstacle
from weldplace.cell.obstacles import Box, Cylinder
from weldplace.cell.placement import PAPER_BOUNDS, VARIABLES, Bounds
from weldplace.errors import CaseFileError, WeldplaceError
from weldplace.files import read_text, sha256_file
from weldplace.io import copy_file_atomic, write_text_atomic
from weldplace.objective.spec import FIELD, LABEL, PER_SEAM_ATTRS, SEAM_ATTRS, ProblemSpec
from weldplace.optimize.settings import coerce
from weldplace.robot.model import BUILTIN_ROBOTS
from weldplace.seams.builtin import BUILTIN_SEAMS
from weldplace.seams.cad import is_cad_file
from weldplace.stability.indices import FORCE_RANGE

_OPT = {f.attr: f.default for f in OPTIMIZER_FIELDS}


@dataclass(frozen=True)
class Case:
    """The problem and how to search it; every field as the user states it."""

    problem: ProblemSpec = field(default_factory=ProblemSpec)
    method: str = DEFAULT_METHOD
    seed: int = _OPT["seed"]
    budget: int | None = _OPT["budget"]  #: None: the method's own default
    settings: dict = field(default_factory=dict)  #: the method's settings (as --set)


def _near(key: str, allowed) -> str:
    close = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


class _Reader:
    """Reads one case file; every error names the file, the section and the key."""

    def __init__(self, path: Path):
        self.path = path

    def fail(self, where: str, what: str) -> CaseFileError:
        return CaseFileError(f"{self.path}: {where}: {what}")

    def unknown(self, table: dict, allowed, where: str) -> None:
        for key in table:
            if key not in allowed:
                raise self.fail(
                    f"[{where}] {key}",
                    f"unknown key{_near(key, allowed)}; allowed: {', '.join(allowed)}",
                )

    def value(self, raw, kind: str, where: str):
        if kind == "str":
            if not isinstance(raw, str):
                raise self.fail(where, f"must be a string, got {raw!r}")
            return raw
        if kind == "bool":
            if not isinstance(raw, bool):
                raise self.fail(where, f"must be true or false, got {raw!r}")
            return raw
        if kind == "int":
            if isinstance(raw, bool) or not isinstance(raw, int):
                raise self.fail(where, f"must be an integer, got {raw!r}")
            return raw
        if kind in ("vector3", "vector2"):
            n = int(kind[-1])
            if not isinstance(raw, list) or len(raw) != n:
                raise self.fail(where, f"must be a list of {n} numbers [m], got {raw!r}")
            return tuple(self.value(v, "float", f"{where}[{k}]") for k, v in enumerate(raw))
        if isinstance(raw, bool) or not isinstance(raw, int | float) or not math.isfinite(raw):
            raise self.fail(where, f"must be a finite number, got {raw!r}")
        return float(raw)

    def section(self, doc: dict, name: str) -> dict:
        table = doc.get(name, {})
        if not isinstance(table, dict):
            raise self.fail(f"[{name}]", "must be a table")
        return table

    def file(self, spec: str, sha: str | None, builtin, what: str, table: str = "") -> str:
        if spec in builtin:
            return spec
        table = table or what
        path = (self.path.parent / spec).resolve()
        if not path.is_file():
            raise self.fail(
                f"[{table}] name",
                f"no such {what} file {path} (built-in: {', '.join(builtin)})",
            )
        if sha is not None and sha256_file(path) != sha.lower():  # certutil prints upper case
            raise self.fail(f"[{table}] sha256", f"{path} has changed since the case was written")
        return str(path)


def read_case(path: str | Path) -> Case:
    """Read and check a case file; unknown keys, wrong types, values out of range and
    missing files get a `CaseFileError` naming the file, section and key (with the near
    miss). Each value passes the check its option's value passes (`Field.problem`)."""
    path = Path(path)
    if not path.is_file():
        raise CaseFileError(f"{path}: no such case file", "weldplace case init FILE writes one")
    r = _Reader(path)
    try:
        doc = tomllib.loads(read_text(path, CaseFileError, "case file"))
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError(f"{path}: not valid TOML: {exc}") from None
    r.unknown(doc, list(SECTIONS), "top level")
    spec_kw, case_kw, sha = {}, {}, {}
    seam_rows = doc.get("seam") if isinstance(doc.get("seam"), list) else None
    for name, flds in SECTIONS.items():
        table = {} if name == "seam" and seam_rows is not None else r.section(doc, name)
        extra = (
            list(OBSTACLE_FIELDS) if name == "cell" else ["settings"] if name == "optimizer" else []
        )
        r.unknown(table, [f.key for f in flds] + extra, name)
        for f in flds:
            if f.key not in table or f.kind == "bounds":
                continue
            v = r.value(table[f.key], f.kind, f.where)
            if f.key == "sha256":
                sha[name] = v
                continue
            v = f.canonical(v)  # "MM" is "mm"
            what = f.problem(v)
            if what is not None:
                raise r.fail(f.where, what)
            (case_kw if name == "optimizer" else spec_kw)[f.attr] = v
    spec_kw["lower"], spec_kw["upper"] = _bounds(r, r.section(doc, "bounds"))
    spec_kw["obstacles"] = _obstacles(r, r.section(doc, "cell"))
    settings = r.section(doc, "optimizer").get("settings", {})
    if not isinstance(settings, dict):
        raise r.fail("[optimizer] settings", "must be a table of KEY = VALUE")
    case_kw["settings"] = dict(settings)
    spec = ProblemSpec(**spec_kw)
    spec = replace(
        spec,
        robot=r.file(spec.robot, sha.get("robot"), BUILTIN_ROBOTS, "robot"),
        seam=r.file(spec.seam, sha.get("seam"), BUILTIN_SEAMS, "seam"),
    )
    if seam_rows is not None:
        seams = _seams(r, seam_rows)
        # one [[seam]] table is the single-seam case: its fields are the case's
        single = {k: v for k, v in seams[0].items() if k != LABEL}
        spec = replace(spec, **single) if len(seams) == 1 else replace(spec, seams=seams)
    case = Case(problem=spec, **case_kw)
    check_case(case, r)
    return case


#: the keys of one ``[[seam]]`` table: the [seam] table's (its file's sha256 included), a
#: label, and its own force and configuration
SEAM_KEYS = {FIELD[a].key: FIELD[a] for a in PER_SEAM_ATTRS}


def _seams(r: _Reader, rows: list) -> tuple[dict, ...]:
    """The ``[[seam]]`` tables: each a dict of the `PER_SEAM_ATTRS` it gives (and its
    ``label``), its seam file resolved against the case file and its sha256 checked."""
    allowed = [*SEAM_KEYS, "sha256", LABEL]
    out = []
    for i, row in enumerate(rows, start=1):
        where = f"seam {i}"
        if not isinstance(row, dict):
            raise r.fail(f"[[seam]] {i}", "must be a table")
        r.unknown(row, allowed, where)
        if "name" not in row:
            raise r.fail(f"[{where}] name", "missing (the seam: a built-in, a CSV or a CAD part)")
        entry = {a: FIELD[a].default for a in SEAM_ATTRS}  # no [seam] table: the defaults
        for key, f in SEAM_KEYS.items():
            if key not in row:
                continue
            v = f.canonical(r.value(row[key], f.kind, f"[{where}] {key}"))
            what = f.problem(v)
            if what is not None:
                raise r.fail(f"[{where}] {key}", what)
            entry[f.attr] = v
        if LABEL in row:
            entry[LABEL] = r.value(row[LABEL], "str", f"[{where}] {LABEL}")
        sha = r.value(row["sha256"], "str", f"[{where}] sha256") if "sha256" in row else None
        entry["seam"] = r.file(entry["seam"], sha, BUILTIN_SEAMS, "seam", where)
        out.append(entry)
    if not out:
        raise r.fail("[[seam]]", "no seam given")
    return tuple(out)


def _bounds(r: _Reader, table: dict):
    lo, hi = list(PAPER_BOUNDS.lower), list(PAPER_BOUNDS.upper)
    for k, var in enumerate(VARIABLES):
        if var not in table:
            continue
        v = table[var]
        where = f"[bounds] {var}"
        if isinstance(v, list):
            if len(v) != 2:
                raise r.fail(where, f"must be [lo, hi] or one number, got {v!r}")
            lo[k], hi[k] = (r.value(x, "float", where) for x in v)
        else:
            lo[k] = hi[k] = r.value(v, "float", where)
    try:
        Bounds(tuple(lo), tuple(hi))
    except WeldplaceError as exc:
        raise r.fail("[bounds]", str(exc)) from None
    return tuple(lo), tuple(hi)


def _obstacles(r: _Reader, cell: dict) -> tuple:
    out = []
    for kind, cls in (("box", Box), ("cylinder", Cylinder), ("mesh", MeshObstacle)):
        rows = cell.get(kind, [])
        if not isinstance(rows, list):
            raise r.fail(f"[cell] {kind}", f"must be an array of tables [[cell.{kind}]]")
        flds = OBSTACLE_FIELDS[kind]
        for i, row in enumerate(rows, start=1):
            where = f"cell.{kind} {i}"
            if not isinstance(row, dict):
                raise r.fail(f"[[{where}]]", "must be a table")
            r.unknown(row, [f.key for f in flds], where)
            kw = {}
            for f in flds:
                if f.key not in row:
                    if not f.optional:
                        raise r.fail(f"[{where}] {f.key}", f"missing ({described(f)})")
                    continue
                kw[f.attr] = r.value(row[f.key], f.kind, f"[{where}] {f.key}")
            if kind == "mesh":  # a file relative to the case file, checked now
                path = (r.path.parent / kw["file"]).resolve()
                if not path.is_file():
                    raise r.fail(f"[{where}] file", f"no such mesh file {path}")
                kw["file"] = str(path)
            try:
                o = cls(**kw)
                if kind == "mesh":
                    o.mesh()
            except WeldplaceError as exc:
                raise r.fail(f"[{where}]", str(exc)) from None
            out.append(o)
    return tuple(out)


def check_case(case: Case, r: _Reader) -> None:
    """What no single field's range says, refused with the file and key: the force's
    size, unique obstacle names, the method's settings; and every field's own check
    again, so that a `ProblemSpec` made in code (`weldplace.spec`) or read back from a
    results file gets the case file's refusals."""
    s = case.problem
    for name, flds in SECTIONS.items():
        if name == "optimizer":
            continue
        for f in flds:
            if not f.attr or f.kind == "bounds" or not hasattr(s, f.attr):
                continue
            what = _field_problem(f, getattr(s, f.attr))
            if what is not None:
                raise r.fail(f.where, what)
    for k, one in enumerate(s.seam_specs(), start=1):
        where = f"[seam {k}] force" if s.seams else "[force]"
        norm = math.hypot(one.F_d, one.F_r, one.F_l)
        if not FORCE_RANGE[0] <= norm <= FORCE_RANGE[1]:
            raise r.fail(where, f"|F| must lie in [{FORCE_RANGE[0]:g}, {FORCE_RANGE[1]:g}] N")
    if len(s.seams) == 1:
        raise r.fail("seams", "one seam: give it as the case's own (the [seam] table)")
    for k, entry in enumerate(s.seams, start=1):
        if not isinstance(entry, dict) or "seam" not in entry:
            raise r.fail(f"[seam {k}] name", "missing")
        for attr, v in entry.items():
            if attr == LABEL:
                continue
            f = FIELD.get(attr) if attr in PER_SEAM_ATTRS else None
            if f is None:
                raise r.fail(f"[seam {k}] {attr}", "not a field of one seam")
            what = _field_problem(f, v)
            if what is not None:
                raise r.fail(f"[seam {k}] {f.key}", what)
    names = [o.name for o in s.obstacles]
    if len(set(names)) != len(names):
        raise r.fail("[cell] obstacles", f"names must be unique, got {names}")
    try:
        coerce(case.method, case.settings, f"{r.path}: [optimizer.settings]")
    except WeldplaceError as exc:
        raise CaseFileError(str(exc)) from None


_KIND_TYPES = {"str": str, "bool": bool, "int": int, "float": int | float}


def _field_problem(f, v) -> str | None:
    """`Field.problem` of a value that may not be of the field's kind yet."""
    kind = _KIND_TYPES.get(f.kind)
    if v is not None and kind is not None:
        wrong = not isinstance(v, kind) or (f.kind in ("int", "float") and isinstance(v, bool))
        if wrong:
            noun = {"str": "a string", "bool": "true or false", "int": "an integer"}
            return f"must be {noun.get(f.kind, 'a number')}, got {v!r}"
    return f.problem(v)


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {v!r}")


def _line(key: str, value, help: str, commented: bool = False) -> str:
    text = f"{'# ' if commented else ''}{key} = {_toml(value)}"
    return f"{text:<40} # {help}"


def case_text(case: Case = Case(), files: dict | None = None, title: str = "") -> str:
    """The TOML text of ``case``, every field commented with its meaning and unit.

    ``files`` gives, for ``"robot"`` and ``"seam"``, the ``(name, sha256)`` to write in place
    of the spec's (a result folder's own copies). Reads back to ``case`` (`read_case`).
    """
    s = case.problem
    files = files or {}
    out = [
        f"# weldplace case file{': ' + title if title else ''}",
        "# Units: lengths in m unless a key says _mm, angles in degrees, forces in N.",
        "# Paths are relative to this file. Options given on the command line override it.",
        "",
    ]
    values = {f.name: getattr(s, f.name) for f in fields(ProblemSpec)}
    values |= {"method": case.method, "seed": case.seed, "budget": case.budget}
    for name, flds in SECTIONS.items():
        if name == "seam" and s.seams:
            out += _seam_lines(s.seams, files.get("seams"))
            continue
        out.append(f"[{name}]  # {SECTION_HELP[name]}")
        for f in flds:
            if f.kind == "bounds":
                k = VARIABLES.index(f.key)
                lo, hi = s.lower[k], s.upper[k]
                out.append(_line(f.key, lo if lo == hi else [lo, hi], described(f)))
                continue
            if f.key == "sha256":
                name_sha = files.get(name)
                if name_sha and name_sha[1]:
                    out.append(_line("sha256", name_sha[1], described(f)))
                continue
            v = values[f.attr]
            if name in files and f.key == "name":
                v = files[name][0]
            if v is None:
                out.append(_line(f.key, f.example, described(f), commented=True))
            else:
                out.append(_line(f.key, v, described(f)))
        if name == "cell":
            out += _obstacle_lines(s.obstacles)
        if name == "optimizer":
            out.append("")
            out.append("[optimizer.settings]  # KEY = VALUE, as --set KEY=VALUE")
            out += [_line(k, v, "method setting") for k, v in case.settings.items()]
        out.append("")
    return "\n".join(out)


def _seam_lines(seams, files=None) -> list[str]:
    """The ``[[seam]]`` tables of a part, each with the keys its seam sets (``files``:
    per seam the ``(name, sha256)`` to write in place of its own, or None)."""
    out = ["# the part's seams, in weld order: one [[seam]] table each (docs/multiseam.md)"]
    for k, entry in enumerate(seams):
        out.append("[[seam]]")
        if LABEL in entry:
            out.append(_line(LABEL, entry[LABEL], "the seam's name in the outputs"))
        for key, f in SEAM_KEYS.items():
            if f.attr not in entry or entry[f.attr] is None:
                continue
            v = entry[f.attr]
            if key == "name" and files and files[k]:
                v = files[k][0]
                out.append(_line(key, v, described(f)))
                out.append(_line("sha256", files[k][1], "SHA-256 of the seam file"))
                continue
            out.append(_line(key, v, described(f)))
        out.append("")
    return out


def _obstacle_lines(obstacles) -> list[str]:
    out = []
    for o in obstacles:
        kind = (
            "box" if isinstance(o, Box) else "mesh" if isinstance(o, MeshObstacle) else "cylinder"
        )
        out += ["", f"[[cell.{kind}]]"]
        for f in OBSTACLE_FIELDS[kind]:
            if getattr(o, f.attr) is not None:  # an optional key left out: its default
                out.append(_line(f.key, getattr(o, f.attr), described(f)))
    if not obstacles:
        out += ["", "# Obstacles, for example:"]
        for kind, example in (
            ("box", Box("column", (0.4, 0.4, 2.5), (1.5, 1.5, 1.25), 0.0)),
            ("cylinder", Cylinder("post", 0.1, 2.0, (2.5, -1.0), 0.0)),
        ):
            out.append(f"# [[cell.{kind}]]")
            out += [
                _line(f.key, getattr(example, f.attr), described(f), True)
                for f in OBSTACLE_FIELDS[kind]
            ]
    return out


def write_case_folder(folder: Path, case: Case) -> Path:
    """Write ``folder/case.toml`` for ``case``, with copies of its robot and seam files
    beside it (named in the case by relative path, with their SHA-256): the folder replays
    from anywhere. Returns the case file's path."""
    files = {}
    for key, builtin, dest in (
        ("robot", BUILTIN_ROBOTS, "robot.toml"),
        ("seam", BUILTIN_SEAMS, "seam.csv"),
    ):
        name = getattr(case.problem, key)
        if name in builtin or (key == "seam" and case.problem.seams):
            continue
        src = Path(name)
        if key == "seam" and is_cad_file(src):  # a STEP/IGES part keeps its kind
            dest = f"seam{src.suffix.lower()}"
        if src.resolve() != (folder / dest).resolve():
            copy_file_atomic(src, folder / dest)
        files[key] = (dest, sha256_file(folder / dest))
    seam_files = []
    for k, entry in enumerate(case.problem.seams, start=1):
        src = Path(entry["seam"])
        if entry["seam"] in BUILTIN_SEAMS:
            seam_files.append(None)
            continue
        dest = f"seam{k}{src.suffix.lower() if is_cad_file(src) else '.csv'}"
        if src.resolve() != (folder / dest).resolve():
            copy_file_atomic(src, folder / dest)
        seam_files.append((dest, sha256_file(folder / dest)))
    if case.problem.seams:
        files["seams"] = seam_files
    path = folder / "case.toml"
    write_text_atomic(
        path, case_text(case, files, title=f"replay: weldplace optimize --case {path}")
    )
    return path
