"""LAS/LAZ, E57 and text clouds (XYZ/PTS/TXT): colours, scaling, poses, columns and their errors."""

from __future__ import annotations

import numpy as np
import pytest

from publisher.errors import InputError
from publisher.ingest import read_scan


@pytest.mark.parametrize("suffix", [".las", ".laz"])
@pytest.mark.parametrize("colors16", [True, False])
def test_las_colours_16_bit_and_8_bit_in_16(tmp_path, kit, suffix, colors16):
    sample = kit.cloud(300)
    path = kit.write_las_sample(tmp_path / f"c{suffix}", sample, colors16=colors16)
    mesh = read_scan(path).mesh
    np.testing.assert_array_equal(mesh.colors, sample.colors)
    np.testing.assert_allclose(mesh.vertices, sample.vertices, atol=1e-4)
    np.testing.assert_array_equal(mesh.vertex_scalars["intensity"], np.arange(300))
    assert "classification" in mesh.vertex_scalars


def test_las_16_bit_colour_rounds_to_nearest(tmp_path, kit):
    import laspy

    sample = kit.cloud(4)
    path = kit.write_las_sample(tmp_path / "r.las", sample)
    las = laspy.read(path)
    las.red = np.array([65535, 32896, 128, 0], np.uint16)  # 255, 128 (32896/257), 0.5 -> 0, 0
    las.write(str(path))
    np.testing.assert_array_equal(read_scan(path).mesh.colors[:, 0], [255, 128, 0, 0])


@pytest.mark.parametrize("suffix", [".las", ".laz"])
def test_las_is_read_a_chunk_at_a_time_into_the_same_arrays(tmp_path, kit, suffix, monkeypatch):
    """Chunks of 7 points (the reader's chunk is 2M): the same vertices, colours and scalars as one
    read of the whole file; a file that ends before the header's count is a one-line error."""
    import laspy

    from publisher.ingest import las as las_reader

    sample = kit.cloud(300)
    path = kit.write_las_sample(tmp_path / f"c{suffix}", sample)
    whole = laspy.read(path)
    monkeypatch.setattr(las_reader, "CHUNK", 7)
    mesh = read_scan(path).mesh
    np.testing.assert_array_equal(mesh.vertices, np.asarray(whole.xyz))
    np.testing.assert_array_equal(mesh.colors, sample.colors)
    np.testing.assert_array_equal(mesh.vertex_scalars["intensity"], np.arange(300))
    np.testing.assert_array_equal(mesh.vertex_scalars["classification"], np.asarray(whole.classification))
    cut = tmp_path / f"cut{suffix}"
    cut.write_bytes(path.read_bytes()[:-600])
    with pytest.raises(InputError, match=rf"cut{suffix}: cannot be read as LAS/LAZ \("):
        read_scan(cut)


def test_corrupt_las(tmp_path):
    path = tmp_path / "bad.las"
    path.write_bytes(b"LASF" + b"\0" * 50)
    with pytest.raises(InputError, match=r"bad.las: cannot be read as LAS/LAZ \("):
        read_scan(path)


def test_e57_scans_are_posed_and_concatenated(tmp_path, kit):
    import pye57

    a, b = kit.cloud(20, seed=1), kit.cloud(30, seed=2)
    path = tmp_path / "two.e57"
    e57 = pye57.E57(str(path), mode="w")
    for s, t in ((a, [0, 0, 0]), (b, [100.0, 0, 0])):
        data = {f"cartesian{ax}": s.vertices[:, i] for i, ax in enumerate("XYZ")}
        data.update({c: s.colors[:, i] for i, c in enumerate(("colorRed", "colorGreen", "colorBlue"))})
        e57.write_scan_raw(data, rotation=np.array([1.0, 0, 0, 0]), translation=np.array(t))
    e57.close()
    mesh = read_scan(path).mesh
    assert mesh.n_vertices == 50
    np.testing.assert_allclose(mesh.vertices[20:], b.vertices + [100, 0, 0], atol=1e-4)
    np.testing.assert_array_equal(mesh.colors, np.concatenate([a.colors, b.colors]))


def test_corrupt_e57(tmp_path):
    path = tmp_path / "bad.e57"
    path.write_bytes(b"ASTM-E57" + b"\0" * 100)
    with pytest.raises(InputError, match=r"bad.e57: cannot be read as E57 \("):
        read_scan(path)


def test_xyz_with_a_cloudcompare_header_and_normals(tmp_path):
    path = tmp_path / "h.txt"
    path.write_text("//X,Y,Z,R,G,B,Nx,Ny,Nz,scalar_Dist\n" + "".join(
        f"{i},{i % 3},{i % 5},{i},0,255,0,0,1,{i / 10}\n" for i in range(10)))  # fmt: skip
    mesh = read_scan(path).mesh
    np.testing.assert_array_equal(mesh.colors[3], [3, 0, 255, 255])
    np.testing.assert_array_equal(mesh.normals, [[0, 0, 1]] * 10)
    np.testing.assert_allclose(mesh.vertex_scalars["scalar_Dist"], np.arange(10) / 10)


def test_xyz_with_a_plain_header_comments_and_float_colours(tmp_path):
    path = tmp_path / "f.xyz"
    path.write_text("x y z r g b\n# comment\n" + "".join(f"{i} {i * i} {i % 2}\t1.0 0.5 0.0\n" for i in range(6)))
    mesh = read_scan(path).mesh
    np.testing.assert_array_equal(mesh.colors[0], [255, 128, 0, 255])
    assert mesh.n_vertices == 6


def test_xyz_six_columns_with_negative_values_are_normals(tmp_path):
    path = tmp_path / "n.xyz"
    path.write_text("".join(f"{i} {i * i} {i % 2} 0 -1 0\n" for i in range(6)))
    mesh = read_scan(path).mesh
    assert mesh.colors is None
    np.testing.assert_array_equal(mesh.normals, [[0, -1, 0]] * 6)


def test_pts_with_two_blocks_and_intensity(tmp_path):
    path = tmp_path / "b.pts"
    rows = [f"{i} {i * i} {i % 3} {-i} 10 20 30" for i in range(8)]
    path.write_text("\n".join(["5", *rows[:5], "3", *rows[5:]]) + "\n")
    mesh = read_scan(path).mesh
    assert mesh.n_vertices == 8
    np.testing.assert_array_equal(mesh.vertex_scalars["intensity"], -np.arange(8))
    np.testing.assert_array_equal(mesh.colors[0], [10, 20, 30, 255])


@pytest.mark.parametrize(
    "name, text, message",
    [
        ("c.pts", "5\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n", "the count lines declare 5 points, the file has 4"),
        ("c.xyz", "0 0 0\n1 0 0\n0 1\n0 0 1\n", "line 3: 2 values, expected 3 like line 1"),
        ("c.xyz", "0 0\n1 0\n", "line 1: 2 values per line; at least x y z are needed"),
        ("c.xyz", "0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 oops\n", "line 5: 'oops' is not a number"),
        ("c.txt", "a b c\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n", "the header names no x, y and z columns (a b c)"),
    ],
)
def test_text_cloud_errors(tmp_path, name, text, message):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == f"{path}: {message}"
