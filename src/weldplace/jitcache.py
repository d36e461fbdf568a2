"""numba's on-disk cache for weldplace's compiled code, never stale after an edit.

numba stamps a cached function with the modification time and size of its own file only:
an edit to a jitted function it calls from another module (``cell.collision`` inside the
kernel, whose code is compiled into the kernel's), or to a constant it reads
(`weldplace.tolerances`), leaves the cached machine code stale. Here every cached function
of weldplace is stamped instead with `source_key`: one hash of the source of every jitted
module of the package and of every weldplace module they import names from. An edit to any
of them makes every stamp differ, so numba recompiles on the next run and never loads
stale code; an edit elsewhere (the CLI, the docs) keeps the cache.

Jitted modules import `njit` from here (``from weldplace.jitcache import njit``), which
installs the stamping locator before their functions are decorated. Where the files live is
numba's choice as ever (``__pycache__`` beside the source, the user-wide cache, or
``NUMBA_CACHE_DIR``).
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import re
import threading
import time
from pathlib import Path

from numba import njit
from numba.core import caching, cpu
from numba.core import event as numba_event
from numba.core.options import TargetOptions

__all__ = ["compile_watch", "dependencies", "njit", "source_key"]

#: the package whose jitted code is stamped
PACKAGE = Path(__file__).resolve().parent
_MARK = "cache=True"  # a module with a cached jitted function holds this text


def _module_file(root: Path, dotted: str) -> Path | None:
    """The source file of module ``dotted`` (``weldplace.x.y``) under ``root``, if any."""
    parts = dotted.split(".")[1:]
    base = root.joinpath(*parts)
    for cand in (base.with_suffix(".py"), base / "__init__.py"):
        if cand.is_file():
            return cand
    return None


#: an import statement at the start of a line (indented too: imports inside functions):
#: ``from X import NAMES`` (NAMES in parentheses may span lines) or ``import X, Y as Z``
_IMPORT = re.compile(
    r"^[ \t]*(?:from[ \t]+([\w.]+)[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)|import[ \t]+([^\n]+))",
    re.MULTILINE,
)


def _imports(root: Path, text: str) -> set[Path]:
    """The weldplace modules ``path`` imports (``from weldplace.a import b``: ``a/b.py`` if
    that is a module, else ``a.py`` or ``a/__init__.py``). A scan of the import statements'
    text (an AST walk took ~0.2 s at every start); text in a string that reads as an import
    adds a file to the key, never drops one."""
    found = set()
    text = text.replace("\\\n", " ")  # continued lines
    for m in _IMPORT.finditer(text):
        module, names, plain = m.group(1), m.group(2), m.group(3)
        if plain is not None:  # import a.b as c, d
            dotted = [item.split()[0] for item in _strip(plain).split(",") if item.strip()]
        else:
            items = [item.split()[0] for item in _strip(names).split(",") if item.strip()]
            dotted = [f"{module}.{name}" for name in items] + [module]
        for name in dotted:
            f = _module_file(root, name) if name.split(".")[0] == root.name else None
            if f is not None:
                found.add(f)
    return found


def _strip(names: str) -> str:
    """An import's name list without comments and parentheses."""
    return re.sub(r"#[^\n]*", "", names).replace("(", " ").replace(")", " ")


def dependencies(root: Path = PACKAGE) -> list[Path]:
    """The files `source_key` hashes: every module of the package ``root`` with a cached
    jitted function, and every module of the package they import from, sorted."""
    files = set()
    for path in root.rglob("*.py"):
        text = path.read_bytes().decode("utf-8", errors="replace")
        if _MARK in text and "njit" in text:
            files.add(path)
            files |= _imports(root, text)
    files.discard(root / "jitcache.py")  # its text compiles into nothing (the noalias
    # mapping below only passes the option on: a change to what it maps needs the cache cleared)
    return sorted(files)


def source_key(root: Path = PACKAGE) -> str:
    """SHA-256 of the relative names and bytes of `dependencies` (hex)."""
    h = hashlib.sha256()
    for path in dependencies(root):
        h.update(path.relative_to(root).as_posix().encode() + b"\0")
        h.update(path.read_bytes() + b"\0")
    return h.hexdigest()


@functools.cache
def _key() -> str:
    return source_key()


class _KeyedLocator(caching._CacheLocator):
    """numba's own locator for a weldplace function, with `source_key` as the source stamp."""

    def __init__(self, inner):
        self._inner = inner

    def ensure_cache_path(self):
        self._inner.ensure_cache_path()

    def get_cache_path(self):
        return self._inner.get_cache_path()

    def get_source_stamp(self):
        return ("weldplace-source", _key())

    def get_disambiguator(self):
        return self._inner.get_disambiguator()

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            Path(py_file).resolve().relative_to(PACKAGE)
        except ValueError:
            return None
        for other in _impl_class()._locator_classes:
            if other is not cls:
                inner = other.from_function(py_func, py_file)
                if inner is not None:
                    return cls(inner)
        return None


def _impl_class():
    return getattr(caching, "CacheImpl", None) or caching._CacheImpl


def _install() -> None:
    classes = _impl_class()._locator_classes
    if _KeyedLocator not in classes:
        classes.insert(0, _KeyedLocator)


_install()

# ``njit(noalias=True)``: numba's compiler has the flag (every pointer argument ``noalias``
# and ``captures(none)``) but no decorator option for it; this maps one. A function so
# marked promises that no two of its array arguments share memory that it writes, and it
# neither returns nor stores an argument; never with ``parallel=True`` (the flag would
# override numba's own alias analysis of the parallel loops). Its loops then vectorise without the
# runtime overlap checks LLVM otherwise emits between every pair of rows read and written,
# which cost about 2.3 µs a call of `objective.kernel.solve_points` here, more than the
# arithmetic at a coarse seam's 16 points (docs/speed.md).
if not isinstance(getattr(cpu.CPUTargetOptions, "noalias", None), TargetOptions.Mapping):
    cpu.CPUTargetOptions.noalias = TargetOptions.Mapping("noalias")


def is_keyed(dispatcher) -> bool:
    """Whether a cached numba function is stamped with `source_key` (tests)."""
    return isinstance(dispatcher._cache._impl.locator, _KeyedLocator)


class _Listener(numba_event.Listener):
    """Counts nested compiles; calls back when the outermost one starts, every ``every``
    seconds while it runs, and when it ends."""

    def __init__(self, on_start, on_end, on_tick, every):
        self.on_start_cb, self.on_end_cb, self.on_tick_cb = on_start, on_end, on_tick
        self.every = every
        self.depth = 0
        self.count = 0
        self.t0 = 0.0
        self.done = threading.Event()

    def _tick(self, done):
        while not done.wait(self.every):
            self.on_tick_cb(time.perf_counter() - self.t0)

    def on_start(self, event):
        self.depth += 1
        if self.depth == 1:
            self.t0 = time.perf_counter()
            self.count += 1
            if self.count == 1 and self.on_start_cb is not None:
                self.on_start_cb()
            if self.on_tick_cb is not None:
                self.done = threading.Event()
                threading.Thread(target=self._tick, args=(self.done,), daemon=True).start()

    def on_end(self, event):
        self.depth -= 1
        if self.depth == 0:
            self.done.set()
            if self.on_end_cb is not None:
                self.on_end_cb(time.perf_counter() - self.t0)


@contextlib.contextmanager
def compile_watch(on_start=None, on_end=None, on_tick=None, every: float = 15.0):
    """Within the block, call ``on_start()`` when numba first starts compiling (a cache miss:
    loading from the cache compiles nothing), ``on_tick(seconds)`` every ``every`` seconds
    while a compile runs and ``on_end(seconds)`` each time an outermost compile ends.
    Yields the number of outermost compiles so far (a callable)."""
    listener = _Listener(on_start, on_end, on_tick, every)
    try:
        with numba_event.install_listener("numba:compile", listener):
            yield lambda: listener.count
    finally:
        listener.done.set()
