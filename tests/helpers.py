"""Plain helpers for the tests."""

import numpy as np


def random_q(robot, n, seed):
    """``n`` joint vectors drawn uniformly inside the joint limits [rad]."""
    rng = np.random.default_rng(seed)
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    return lo + (hi - lo) * rng.random((n, 6))


def rotation_error(Ra, Rb):
    """Frobenius norm of ``Ra − Rb`` (≈ √2 × the angle between them [rad] when small)."""
    return np.linalg.norm(np.asarray(Ra) - np.asarray(Rb), axis=(-2, -1))


def assert_clean_error(res, code=None, *, as_json=True):
    """A CLI failure as the error boundary promises: one line ``error: …`` on stderr, no
    traceback, and with ``--json`` stdout holding only ``{"error": {"type", "message"}}``."""
    import json

    assert res.exit_code != 0, res.output
    if code is not None:
        assert res.exit_code == code, (res.exit_code, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) >= 1 and lines[-1].startswith("error: "), res.stderr
    assert "Traceback" not in res.stderr and "Traceback" not in res.stdout
    errors = [ln for ln in lines if ln.startswith("error: ")]
    assert len(errors) == 1, res.stderr
    if as_json:
        doc = json.loads(res.stdout)
        assert set(doc) == {"error"} and set(doc["error"]) == {"type", "message"}
        assert doc["error"]["message"] == errors[0][len("error: ") :]
    else:
        assert res.stdout == ""
    return errors[0]
