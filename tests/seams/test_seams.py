import math

import numpy as np
import pytest

from weldplace.errors import SeamError
from weldplace.seams.builtin import CURVED_PANEL_FIXTURE, curved_panel, saddle, straight
from weldplace.seams.csvfile import load_seam, load_seam_csv, write_seam_csv


def test_curved_panel_geometry():
    s = curved_panel()
    assert s.n == 159
    np.testing.assert_allclose(np.linalg.norm(np.diff(s.points, axis=0), axis=1), 0.005, rtol=1e-4)
    assert s.points[:, 2].max() == pytest.approx(0.30)  # apex
    np.testing.assert_allclose(s.points[:, 1], 0.0)
    # on the circle of radius 1.55 m centred 1.25 m below the origin
    np.testing.assert_allclose(np.hypot(s.points[:, 0], s.points[:, 2] - (0.30 - 1.55)), 1.55)
    np.testing.assert_allclose(np.linalg.norm(s.normals, axis=1), 1.0)
    np.testing.assert_allclose(np.sum(s.normals * s.tangents, axis=1), 0.0, atol=1e-15)
    np.testing.assert_array_equal(s.fixture, CURVED_PANEL_FIXTURE)
    assert s.length == pytest.approx(0.79, rel=1e-5)


def test_tool_frame_from_tangent_and_normal():
    s = curved_panel()
    T = s.poses
    np.testing.assert_allclose(T[:, :3, 2], -s.normals, atol=1e-15)  # z into the part
    np.testing.assert_allclose(T[:, :3, 0], s.tangents, atol=1e-15)  # x along the feed
    np.testing.assert_allclose(np.cross(T[:, :3, 2], T[:, :3, 0]), T[:, :3, 1], atol=1e-15)


def test_tilt_leans_spindle_top_toward_feed():
    tilt = math.radians(2.0)
    T = straight(tilt=tilt).poses[0]
    # tool axis z' = cos·z − sin·x with z = (0, 0, −1), x = (1, 0, 0)
    np.testing.assert_allclose(T[:3, 2], [-math.sin(tilt), 0.0, -math.cos(tilt)], atol=1e-15)
    # the spindle top (−z′) is ahead, toward +x (the feed)
    assert -T[0, 2] > 0


def test_saddle_is_non_planar():
    s = saddle()
    centred = s.points - s.points.mean(axis=0)
    assert np.linalg.svd(centred, compute_uv=False)[-1] > 1e-3
    np.testing.assert_allclose(np.sum(s.normals * s.tangents, axis=1), 0.0, atol=1e-12)
    # the tangent is the derivative of the path
    chord = np.diff(s.points, axis=0)
    chord /= np.linalg.norm(chord, axis=1, keepdims=True)
    mid = 0.5 * (s.tangents[1:] + s.tangents[:-1])
    mid /= np.linalg.norm(mid, axis=1, keepdims=True)
    assert np.min(np.sum(chord * mid, axis=1)) > 0.9999


def test_csv_round_trip_and_units(tmp_path):
    s = curved_panel()
    for unit in ("mm", "m"):
        path = tmp_path / f"panel-{unit}.csv"
        write_seam_csv(s, path, unit=unit)
        back = load_seam_csv(path)
        np.testing.assert_allclose(back.points, s.points, atol=1e-9)
        np.testing.assert_allclose(back.normals, s.normals, atol=1e-8)
        np.testing.assert_allclose(back.tangents, s.tangents, atol=1e-8)
        np.testing.assert_allclose(back.fixture, s.fixture, atol=1e-9)


def test_csv_without_tangents_uses_direction_of_travel(tmp_path):
    path = tmp_path / "line.csv"
    path.write_text("# unit: mm\nx,y,z,nx,ny,nz\n0,0,0,0,0,1\n100,0,0,0,0,1\n200,0,0,0,0,1\n")
    s = load_seam(path)
    np.testing.assert_allclose(s.tangents, [[1, 0, 0]] * 3)
    np.testing.assert_allclose(s.points[-1], [0.2, 0, 0])


def test_resample_spacing():
    s = curved_panel(spacing=0.05).resample(0.01)
    step = np.linalg.norm(np.diff(s.points, axis=0), axis=1)
    np.testing.assert_allclose(step, 0.79 / (len(step)), rtol=1e-3)
    assert len(step) == 79
    np.testing.assert_allclose(np.linalg.norm(s.normals, axis=1), 1.0)


BAD = [
    ("x,y,z,nx,ny,nz\n0,0,0,0,0,1\n1,0,0,0,0,1\n", "not declared"),
    ("# unit: mm\nx,y,z,nx,ny\n0,0,0,0,0\n", "lacks column"),
    ("# unit: mm\nx,y,z,nx,ny,nz\n0,0,0,0,0,1\n1,zero,0,0,0,1\n", "line 4"),
    ("# unit: mm\nx,y,z,nx,ny,nz\n0,0,0,0,0,1\n1,nan,0,0,0,1\n", "line 4: position is not finite"),
    ("# unit: mm\nx,y,z,nx,ny,nz\n0,0,0,0,0,1\n0,0,0,0,0,1\n2,0,0,0,0,1\n", "line 4: repeats"),
    (
        "# unit: mm\nx,y,z,nx,ny,nz\n0,0,0,0,0,1\n1,0,0,1,0,0\n2,0,0,0,0,1\n",
        "line 4: normal is parallel",
    ),
    ("# unit: mm\nx,y,z,nx,ny,nz\n0,0,0,0,0,1\n", "at least 2"),
    ("# unit: mm\nx,y,z,nx,ny,nz\n0,0,0,0,0,1\n1,0,0,0,0,0\n", "line 4: normal is zero"),
    ("# unit: yard\nx,y,z,nx,ny,nz\n0,0,0,0,0,1\n1,0,0,0,0,1\n", "'yard'"),
]


@pytest.mark.parametrize("text, message", BAD)
def test_bad_csv_names_the_row(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(SeamError) as err:
        load_seam_csv(path)
    assert str(path) in str(err.value)
    assert message in str(err.value)


def test_unknown_seam_lists_builtins():
    with pytest.raises(SeamError, match="curved-panel"):
        load_seam("nothing-here")
