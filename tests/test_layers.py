"""The import contracts of pyproject.toml (``[tool.importlinter]``) hold, so ``pytest`` fails
on an upward import or an import cycle as ``lint-imports`` does in CI."""

import pkgutil
import re
import tomllib
from pathlib import Path

from importlinter.cli import lint_imports

import weldplace

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"
CONFIG = tomllib.loads(PYPROJECT.read_text())["tool"]["importlinter"]


def check(config: Path, capsys) -> tuple[int, str]:
    code = lint_imports(config_filename=str(config), no_cache=True, no_logo=True)
    return code, capsys.readouterr().out


def test_layers_and_no_cycles(capsys):
    code, out = check(PYPROJECT, capsys)
    assert code == 0, out


def test_every_module_of_the_package_is_in_a_layer():
    (layers,) = [c["layers"] for c in CONFIG["contracts"] if c["type"] == "layers"]
    named = {n.strip().strip("()") for layer in layers for n in re.split(r"[|:]", layer)}
    here = {m.name for m in pkgutil.iter_modules(weldplace.__path__)}
    assert here <= named, f"not in a layer of pyproject.toml: {sorted(here - named)}"


def test_the_check_sees_an_upward_import(tmp_path, capsys):
    # files imports errors: with errors put above files that import points upward
    (tmp_path / "pyproject.toml").write_text(
        '[tool.importlinter]\nroot_package = "weldplace"\n'
        '[[tool.importlinter.contracts]]\nname = "upside down"\ntype = "layers"\n'
        'containers = ["weldplace"]\nlayers = ["errors", "files"]\n'
    )
    code, out = check(tmp_path / "pyproject.toml", capsys)
    assert code != 0
    assert "weldplace.files is not allowed to import weldplace.errors" in out
