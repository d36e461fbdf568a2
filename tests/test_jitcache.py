"""The numba cache is keyed on all jitted source (`weldplace.jitcache`): never stale."""

import ast
import importlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from weldplace import jitcache

SRC = Path(jitcache.__file__).resolve().parent


@pytest.fixture
def package(tmp_path):
    """A copy of the weldplace package to edit (``tmp_path/weldplace``)."""
    root = tmp_path / "weldplace"
    shutil.copytree(SRC, root, ignore=shutil.ignore_patterns("__pycache__"))
    return root


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert old in text
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


def test_dependencies_are_the_jitted_modules_and_their_imports():
    names = {p.relative_to(SRC).as_posix() for p in jitcache.dependencies()}
    jitted = {"objective/kernel.py", "cell/collision.py", "cell/distance.py", "cell/keepout.py"}
    imported = {"tolerances.py", "objective/layout.py", "objective/codes.py", "robot/capsules.py"}
    assert jitted | imported <= names
    assert "cli/main.py" not in names and "jitcache.py" not in names


def _ast_imports(root: Path, text: str) -> set[Path]:
    """The reference for `jitcache._imports`: every import statement of the module's AST."""
    found = set()
    for node in ast.walk(ast.parse(text)):
        names = []
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [f"{node.module}.{a.name}" for a in node.names] + [node.module]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        for dotted in names:
            f = jitcache._module_file(root, dotted) if dotted.startswith(root.name) else None
            if f is not None:
                found.add(f)
    return found


def test_the_import_scan_finds_what_the_syntax_tree_holds():
    """On every module of the package; a docstring that reads as an import may add more."""
    extra = 0
    for path in SRC.rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        want, got = _ast_imports(SRC, text), jitcache._imports(SRC, text)
        assert want <= got, path
        extra += len(got - want)
    assert extra <= 3  # api.py's docstring example ``import weldplace as wp``


def test_the_import_scan_reads_every_form():
    text = (
        "from weldplace.cell import (  # a comment\n    distance,\n    keepout as k,\n)\n"
        "import weldplace.tolerances as tol, weldplace.errors\n"
        "def f():\n    from weldplace.robot.model import \\\n        Robot\n"
        "from .codes import Failure\n"
    )
    assert jitcache._imports(SRC, text) == _ast_imports(SRC, text) == {
        SRC / "cell" / "distance.py", SRC / "cell" / "keepout.py", SRC / "cell" / "__init__.py",
        SRC / "tolerances.py", SRC / "errors.py", SRC / "robot" / "model.py",
    }  # fmt: skip


@pytest.mark.parametrize(
    ("file", "old", "new", "changes"),
    [
        ("tolerances.py", "ANGLE_TOL = 1e-9", "ANGLE_TOL = 2e-9", True),
        ("cell/distance.py", "min(max(qx, max(qy, qz)), 0.0)", "min(max(qx, qy), 0.0)", True),
        ("objective/layout.py", '"tilt_error")', '"tilt_error", "x")', True),
        ("cli/main.py", '"""', '"""Edited. ', False),
    ],
)
def test_the_key_changes_exactly_with_a_dependency(package, file, old, new, changes):
    before = jitcache.source_key(package)
    assert before == jitcache.source_key(SRC)
    _edit(package / file, old, new)
    assert (jitcache.source_key(package) != before) is changes


def test_a_new_jitted_module_brings_its_imports(package):
    before = set(jitcache.dependencies(package))
    (package / "probe.py").write_text(
        "from weldplace.jitcache import njit\nfrom weldplace.seams.seam import Seam\n\n\n"
        "@njit(cache=True)\ndef f():\n    return 1.0\n"
    )
    after = set(jitcache.dependencies(package))
    assert after - before == {package / "probe.py", package / "seams" / "seam.py"}


def test_every_cached_function_of_weldplace_is_keyed():
    """A jitted module that takes numba's own ``njit`` would cache by its own file only."""
    seen = 0
    for path in jitcache.dependencies():
        text = path.read_text(encoding="utf-8")
        if "cache=True" not in text or path.name == "jitcache.py":
            continue
        assert "from numba import njit" not in text, path
        name = "weldplace." + path.relative_to(SRC).with_suffix("").as_posix().replace("/", ".")
        module = importlib.import_module(name)
        for value in vars(module).values():
            if getattr(value, "_cache", None) is not None and hasattr(value, "py_func"):
                if value.py_func.__module__ == name and type(value._cache).__name__ != "NullCache":
                    assert jitcache.is_keyed(value), f"{name}.{value.py_func.__name__}"
                    seen += 1
    assert seen >= 20


PROBE = """
from weldplace.jitcache import njit
from weldplace.cell.distance import point_box


@njit(cache=True)
def probe():
    return point_box(2.0, 3.0, 0.5, 1.0, 1.0, 1.0)  # inlined: its code is cached in probe's


print(probe())
"""


def _run(root: Path, cache: Path) -> str:
    env = dict(os.environ, PYTHONPATH=str(root.parent), NUMBA_CACHE_DIR=str(cache))
    out = subprocess.run(
        [sys.executable, str(root / "probe.py")], env=env, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.split()[0]


def test_an_edit_of_an_inlined_dependency_is_not_loaded_stale(package, tmp_path):
    """numba stamps ``probe`` with probe.py's own mtime; the edit is in distance.py."""
    (package / "probe.py").write_text(PROBE)
    cache = tmp_path / "cache"
    first = _run(package, cache)
    assert float(first) == pytest.approx(5**0.5)
    assert list(cache.rglob("*.nbi"))  # it was cached
    assert _run(package, cache) == first  # and loads
    _edit(
        package / "cell" / "distance.py",
        "return math.sqrt(ox * ox + oy * oy + oz * oz) +",
        "return 10.0 + math.sqrt(ox * ox + oy * oy + oz * oz) +",
    )
    assert float(_run(package, cache)) == pytest.approx(10.0 + 5**0.5)


def test_the_compile_notice_speaks_only_when_numba_compiles(capsys):
    """Issue #28: a warm run slower than 2 s printed "compiling the objective" anyway."""
    import time

    from numba import njit

    from weldplace.cli.common import compile_notice

    with compile_notice():
        time.sleep(2.5)  # slow, but nothing compiles
    assert capsys.readouterr().err == ""

    @njit
    def twice(x):
        return 2.0 * x

    with compile_notice():
        assert twice(1.5) == 3.0  # compiles
    err = capsys.readouterr().err
    assert "compiling the objective" in err and "compiled in" in err
    with compile_notice():
        assert twice(2.0) == 4.0  # compiled already
    assert capsys.readouterr().err == ""


def test_noalias_reaches_the_compiled_arguments():
    """``njit(noalias=True)`` (mapped in `weldplace.jitcache`) marks every pointer argument
    ``noalias`` in the compiled function, and computes the same; without it, none is."""
    import numpy as np

    def add(a, b, out):
        for i in range(out.shape[0]):
            out[i] = a[i] + b[i]

    marked, plain = jitcache.njit(noalias=True)(add), jitcache.njit(add)
    a, b = np.arange(20.0), np.ones(20)
    got = [np.zeros(20), np.zeros(20)]
    marked(a, b, got[0])
    plain(a, b, got[1])
    np.testing.assert_array_equal(got[0], a + 1.0)
    np.testing.assert_array_equal(got[1], a + 1.0)

    def header(fn):  # the compiled function's own definition (not its wrappers)
        (ir,) = fn.inspect_llvm().values()
        lines = [s for s in ir.splitlines() if s.startswith("define") and "3add" in s]
        return next(s for s in lines if "cpython" not in s and "cfunc" not in s)

    # the return and exception pointers are noalias in both; the arrays' only when marked
    assert header(marked).count("noalias") >= header(plain).count("noalias") + 3
    from weldplace.objective.kernel import solve_points

    assert solve_points.targetoptions.get("noalias") is True
