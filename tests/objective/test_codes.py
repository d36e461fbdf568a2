"""One table of failure codes (`objective.codes.Failure`) for every user of them."""

from pathlib import Path

import numpy as np
import pytest

from weldplace.objective import kernel, landscape, layout, workspace
from weldplace.objective.codes import PLACEMENT_ORDER, Failure, markdown

DOCS = Path(__file__).parents[2] / "docs" / "failure-codes.md"


def test_docs_table_is_up_to_date():
    assert DOCS.read_text(encoding="utf-8") == markdown(), (
        "regenerate: python -m weldplace.objective.codes > docs/failure-codes.md"
    )


def test_the_kernel_writes_the_codes_it_always_wrote():
    """Kernel outputs stay bit-identical: its per-point numbers are unchanged."""
    assert (kernel.OK, kernel.UNREACHABLE, kernel.LIMIT, kernel.JUMP, kernel.COLLISION) == (
        0,
        1,
        2,
        3,
        4,
    )
    assert list(Failure)[:5] == [0, 1, 2, 3, 4] and Failure.CELL == 5


def test_keys_and_labels_are_distinct_and_read_back():
    assert len({c.key for c in Failure}) == len({c.label for c in Failure}) == len(Failure)
    assert all(Failure.from_key(c.key) is c for c in Failure)
    with pytest.raises(ValueError, match="no failure code"):
        Failure.from_key("bogus")
    assert sorted(PLACEMENT_ORDER) == [c for c in Failure if c != Failure.OK]


def test_landscape_map_and_positioner_use_the_table():
    assert landscape.REASONS == tuple(c.label for c in Failure)
    assert workspace.REASONS == {int(c): c.key for c in Failure}
    assert workspace.REASON_TEXT[Failure.COLLISION] == Failure.COLLISION.label
    assert workspace.OK_CODE == Failure.OK


class _Ev:
    """The fields of an `Evaluation` that `failure_reasons` reads."""

    def __init__(self, reason, cell, feasible):
        self.reason = np.array(reason, np.int8)
        self.cell_violation = np.array(cell, float)
        self.feasible = np.array(feasible)


def test_placement_reason_follows_the_order():
    F = Failure
    ev = _Ev(
        [[F.OK, F.OK], [F.COLLISION, F.JUMP], [F.COLLISION, F.OK], [F.COLLISION, F.OK],
         [F.LIMIT, F.UNREACHABLE]],
        [0.0, 0.0, 0.0, 1.0, 1.0],
        [True, False, False, False, False],
    )  # fmt: skip
    got = landscape.failure_reasons(ev).tolist()
    assert got == [F.OK, F.JUMP, F.COLLISION, F.CELL, F.UNREACHABLE]


def test_point_bytes_follows_the_layout():
    out = layout.allocate(3, 7, 3)
    per_point = sum(x.nbytes for x in out[len(layout.SUMMARIES) :]) / (3 * 7)
    assert layout.POINT_BYTES == per_point == (6 + 5 + 1 + 5) * 8 + 1 + 2
