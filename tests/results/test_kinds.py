"""One table of folder kinds (`results.KINDS`), in one order, that the report follows."""

import pytest

from weldplace import results
from weldplace.errors import InputError
from weldplace.report.html import PAGES


def test_every_kind_has_a_page():
    assert list(PAGES) == list(results.KINDS)


def test_kind_order_decides_mixed_folders(tmp_path):
    for name in ("result.json", "pareto.json", "map.json"):
        (tmp_path / name).write_text("{}")
    assert results.folder_kind(tmp_path) == "run"
    (tmp_path / "positioner.json").write_text("{}")
    assert results.folder_kind(tmp_path) == "positioner"


def test_a_folder_of_no_kind_names_every_kind(tmp_path):
    with pytest.raises(InputError) as exc:
        results.open(tmp_path)
    for marks, _read in results.KINDS.values():
        assert all(m in str(exc.value) for m in marks)
