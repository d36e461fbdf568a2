"""``weldplace landscape``: its options checked before any work."""

import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli


@pytest.mark.parametrize(
    "args, where",
    [
        (["--range", "A", "-10", "10"], "--range: A is not a variable of the slice (x, z)"),
        (["--vars", "x", "A", "--range", "z", "0", "1"], "z is not a variable of the slice (x, A)"),
        (["--range", "x", "1", "2", "--range", "x", "1", "3"], "--range: x given twice"),
    ],
)
def test_a_range_the_slice_does_not_use_is_refused(tmp_path, args, where):
    """``--range A -10 10`` with A outside the slice was silently ignored (the run went on
    with the default slice)."""
    out = tmp_path / "ls"
    res = CliRunner().invoke(cli, ["landscape", *args, "--grid", "5", "--out", str(out), "--json"])
    msg = assert_clean_error(res, 2)
    assert where in msg and not out.exists()
