"""The README is the front door: its Python example runs, its commands are the real ones,
every page of docs/ is reachable from it, and every link in the docs resolves."""

import contextlib
import io
import re
from pathlib import Path

import pytest

from weldplace.cli.main import COMMANDS

ROOT = Path(__file__).parents[1]
README = ROOT / "README.md"
#: a Markdown link to a file of the repository: [text](path) or [text](path#anchor)
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def section(text: str, title: str) -> str:
    """The body of the ``## title`` section of a Markdown text."""
    match = re.search(rf"(?ms)^## {re.escape(title)}\n(.*?)(?=^## |\Z)", text)
    assert match, f"README.md has no section '## {title}'"
    return match.group(1)


def code_blocks(text: str, lang: str) -> list[str]:
    return re.findall(rf"(?ms)^```{lang}\n(.*?)^```", text)


def local_links(path: Path) -> list[Path]:
    out = []
    for target in LINK.findall(path.read_text(encoding="utf-8")):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue  # a web address or an anchor of the same page
        out.append((path.parent / target.split("#")[0]).resolve())
    return out


def test_python_use_example_runs():
    """The "Python use" block, run as written: each call prints its line."""
    blocks = code_blocks(section(README.read_text(encoding="utf-8"), "Python use"), "python")
    assert len(blocks) == 1, "the Python use section holds one python code block"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(blocks[0], str(README), "exec"), {"__name__": "__readme__"})
    lines = out.getvalue().splitlines()
    assert len(lines) == 4, lines
    assert lines[0].startswith("feasible True, S_P ")
    assert float(lines[1].split()[2]) > 100.0  # best S_P of the coarse default seam
    assert lines[2].startswith("residual ") and "mm after compensation" in lines[2]
    f = [float(v) for v in re.findall(r"[\d.]+", lines[3].split(":", 1)[1])]
    assert len(f) == 3 and 0.0 < f[0] < f[1] < f[2]


def test_quick_start_is_the_commands_ci_runs():
    text = README.read_text(encoding="utf-8")
    quick = code_blocks(section(text, "Quick start"), "bash")
    assert quick == [
        "python3 -m venv .venv && . .venv/bin/activate && pip install -e . && weldplace optimize\n",
        'pip install -e ".[test]" && pytest\n',
    ]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert 'pip install -e ".[test]" && pytest' in ci.splitlines()


def test_commands_table_has_one_row_per_command():
    table = section(README.read_text(encoding="utf-8"), "Commands")
    rows = re.findall(r"(?m)^\| `weldplace ([a-z]+)", table)
    assert sorted(set(rows)) == sorted(COMMANDS), "one README row per command of cli.main"
    assert len(rows) == len(COMMANDS)


def test_readme_fits_on_a_few_screens():
    assert len(README.read_text(encoding="utf-8").splitlines()) <= 200


@pytest.mark.parametrize(
    "page", [README, *sorted((ROOT / "docs").glob("*.md"))], ids=lambda p: p.name
)
def test_links_resolve(page):
    missing = [str(p) for p in local_links(page) if not p.exists()]
    assert not missing, f"{page.name} links to files that do not exist: {missing}"


def test_every_docs_page_is_reachable_from_the_readme():
    seen, todo = set(), [README.resolve()]
    while todo:
        page = todo.pop()
        if page in seen:
            continue
        seen.add(page)
        todo += [p for p in local_links(page) if p.suffix == ".md" and p.exists()]
    pages = {p.resolve() for p in (ROOT / "docs").glob("*.md")}
    unreachable = sorted(p.name for p in pages - seen)
    assert not unreachable, f"docs pages no link from README.md leads to: {unreachable}"
