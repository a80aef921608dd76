"""read_scan's own checks (path, validation) and the recentring rule."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from publisher.errors import InputError
from publisher.ingest import ABSOLUTE_LIMIT, RELATIVE_LIMIT, choose_origin, read_scan, write_ply
from publisher.model import Mesh


def error_of(path) -> str:
    with pytest.raises(InputError) as err:
        read_scan(path)
    assert err.value.exit_code == 2
    return str(err.value)


def test_folder_given_as_a_file(tmp_path):
    folder = tmp_path / "scan.ply"
    folder.mkdir()
    assert error_of(folder) == f"{folder}: is a folder, not a scan file"


def test_missing_file(tmp_path):
    assert error_of(tmp_path / "nope.obj") == f"{tmp_path / 'nope.obj'}: file not found"


def test_unknown_extension(tmp_path):
    path = tmp_path / "scan.stl"
    path.write_bytes(b"solid x\nendsolid x\n")
    assert error_of(path) == (
        f"{path}: unknown file extension '.stl' "
        "(known: .e57, .glb, .gltf, .las, .laz, .obj, .ply, .pts, .txt, .xyz)"
    )


def test_no_extension(tmp_path):
    path = tmp_path / "scan"
    path.write_bytes(b"1 2 3\n")
    assert error_of(path).startswith(f"{path}: unknown file extension '(none)'")


def test_empty_file(tmp_path):
    path = tmp_path / "empty.ply"
    path.write_bytes(b"")
    assert error_of(path) == f"{path}: file is empty"


def test_ply_with_no_vertices(tmp_path):
    path = tmp_path / "none.ply"
    path.write_bytes(write_ply(Mesh(np.zeros((0, 3)))))
    assert error_of(path) == f"{path}: contains no vertices"


def test_cloud_of_three_points(tmp_path):
    path = tmp_path / "three.xyz"
    path.write_text("0 0 0\n1 0 0\n0 1 0\n")
    with_sha = path.read_bytes()
    assert error_of(path) == f"{path}: a point cloud of 3 points is too small (at least 4 are needed)"
    assert path.read_bytes() == with_sha


def test_points_all_at_one_place(tmp_path):
    path = tmp_path / "same.xyz"
    path.write_text("1 2 3\n" * 10)
    assert error_of(path) == f"{path}: all 10 vertices are at the same position"


def test_points_on_a_line(tmp_path):
    path = tmp_path / "line.xyz"
    path.write_text("".join(f"{i} {2 * i} 0\n" for i in range(10)))
    assert error_of(path) == f"{path}: all 10 points lie on one line"


def test_mesh_whose_faces_all_have_zero_area(tmp_path):
    path = tmp_path / "flat.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 1 4\n")
    assert error_of(path) == f"{path}: all 2 faces have zero area"


def test_infinite_coordinate_in_text_cloud(tmp_path):
    path = tmp_path / "inf.xyz"
    path.write_text("0 0 0\n1 0 0\n0 1 inf\n0 0 1\n")
    assert error_of(path) == (f"{path}: vertex 2, property z: coordinate is inf"
                              " (1 of 4 vertices have non-finite coordinates)")


# -- recentring ---------------------------------------------------------------------------------


def test_small_object_near_zero_keeps_origin_zero():
    v = np.random.default_rng(0).random((100, 3)) * 2 + 3  # a figurine 3..5 units from the origin
    assert choose_origin(v).tolist() == [0, 0, 0]


def test_utm_coordinates_are_recentred_on_a_round_number():
    v = np.random.default_rng(0).random((100, 3)) * [30, 20, 10] + [512345.678, 5034567.891, 215.5]
    origin = choose_origin(v)
    assert origin.tolist() == [512360.0, 5034580.0, 220.0]  # multiples of 10, the power of ten below d=38
    assert np.abs(v - origin).max() < np.linalg.norm(v.max(0) - v.min(0))


def test_large_object_centred_on_zero_keeps_origin_zero():
    v = np.random.default_rng(0).random((100, 3)) * 40000 - 20000  # a 40 km site in metres, around 0
    assert np.abs(v).max() > ABSOLUTE_LIMIT
    assert choose_origin(v).tolist() == [0, 0, 0]


def test_relative_rule_small_object_far_away():
    v = np.random.default_rng(0).random((100, 3)) * 0.01 + 5000  # 1 cm object 5 km out: under 1e4
    assert 5000 < ABSOLUTE_LIMIT and 5000 > RELATIVE_LIMIT * 0.02
    assert choose_origin(v).tolist() == [5000.0, 5000.0, 5000.0]


def test_las_scan_is_recentred_and_keeps_millimetres(tmp_path, kit):
    sample = kit.cloud(200, offset=(512345.0, 5034567.0, 200.0))
    path = kit.write_las_sample(tmp_path / "geo.las", sample, scale=0.001)
    scan = read_scan(path)
    # the unit cube's centre, offset + 0.5, rounded to whole units
    assert np.all(scan.origin == np.round(scan.origin))
    assert np.abs(scan.origin - [512345.5, 5034567.5, 200.5]).max() <= 0.5
    back = scan.mesh.vertices.astype(np.float32).astype(np.float64) + scan.origin
    np.testing.assert_allclose(back, sample.vertices, rtol=0, atol=1e-3)


@settings(max_examples=60, deadline=None)
@given(
    centre=st.tuples(*[st.floats(-1e7, 1e7, allow_nan=False)] * 3),
    size=st.floats(1e-2, 1e4),
)
def test_recentred_float32_error_is_bounded_by_the_diagonal(centre, size):
    """Property: float32 copies of the recentred coordinates are within RELATIVE_LIMIT * 2**-24 (6e-6)
    bounding-box diagonals of the float64 ones, wherever the object sits; origins are whole numbers."""
    rng = np.random.default_rng(1)
    v = (rng.random((50, 3)) - 0.5) * size + np.asarray(centre)
    diag = np.linalg.norm(np.ptp(v, axis=0))
    origin = choose_origin(v)
    local = v - origin
    error = np.abs(local.astype(np.float32).astype(np.float64) - local).max()
    assert error <= RELATIVE_LIMIT * 2.0**-24 * diag
    assert np.all(origin == np.round(origin))
