"""Layout and quantisation helpers keep the surface and make what they promise."""

from __future__ import annotations

import numpy as np
import pytest
from u3d_scenes import grid_mesh

import u3d
from u3d import layout
from u3d.pieces import morton_face_order, split_compact


def test_snap_positions_to_a_power_of_two_grid_is_exact_in_f32():
    step = layout.power_of_two_step(0.003)
    assert step == 2.0 ** -9
    mesh = layout.snap_positions(grid_mesh(5), step)
    k = mesh.positions.astype(np.float64) / step
    assert np.array_equal(k, np.round(k))
    assert np.abs(mesh.positions - grid_mesh(5).positions).max() <= step / 2


def test_first_use_order_draws_the_same_triangles():
    mesh = grid_mesh(6)
    rng = np.random.default_rng(0)
    perm = rng.permutation(mesh.n_positions)
    inv = np.argsort(perm)
    shuffled = u3d.Mesh(mesh.positions[perm], inv[mesh.faces], mesh.normals[perm], mesh.colors[perm])
    ordered = layout.first_use_order(shuffled)
    assert np.array_equal(ordered.positions[ordered.faces], mesh.positions[mesh.faces])
    assert np.array_equal(ordered.colors[ordered.faces], mesh.colors[mesh.faces])
    first = ordered.faces.ravel()
    assert np.array_equal(np.unique(first, return_index=True)[1], np.sort(np.unique(first, return_index=True)[1]))
    assert ordered.faces[0].tolist() == [0, 1, 2]


def test_runs_of_faces_keep_every_face():
    mesh = layout.first_use_order(grid_mesh(20))
    pieces = split_compact(mesh, limit=60, reorder=False)
    assert all(p.n_positions <= 60 for p in pieces) and len(pieces) > 1
    triangles = np.concatenate([p.positions[p.faces] for p in pieces])
    assert np.array_equal(triangles, mesh.positions[mesh.faces])


@pytest.mark.parametrize("reorder", [True, False])
@pytest.mark.parametrize("bad", [3, -1])
def test_split_compact_refuses_face_indices_past_the_positions(reorder, bad):
    mesh = u3d.Mesh(np.zeros((3, 3), np.float32), np.array([[0, 1, 2], [0, 2, bad]]))
    with pytest.raises(IndexError, match="mesh.faces"):
        split_compact(mesh, limit=60, reorder=reorder)


def _z_order_by_bits(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The Z-order of the face centroids, bit by bit in Python integers (the slow twin)."""
    p = positions.astype(np.float64)
    cen = (p[faces[:, 0]] + p[faces[:, 1]] + p[faces[:, 2]]) / 3.0
    lo, hi = cen.min(axis=0), cen.max(axis=0)
    q = np.floor((cen - lo) * ((2**21 - 1) / np.maximum(hi - lo, 1e-300))).astype(np.int64)
    codes = [sum(((int(x) >> b) & 1) << (3 * b + a) for a, x in enumerate(row) for b in range(21)) for row in q]
    return np.array(sorted(range(len(codes)), key=lambda f: (codes[f], f)))


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_morton_face_order_is_the_z_order_of_the_centroids(dtype):
    rng = np.random.default_rng(3)
    positions = (rng.normal(size=(300, 3)) * [1.0, 20.0, 0.01]).astype(dtype)
    faces = rng.integers(0, 300, size=(500, 3))
    faces[7] = faces[3]  # equal centroids keep their face order
    assert np.array_equal(morton_face_order(positions, faces), _z_order_by_bits(positions, faces))
    flat = positions.copy()
    flat[:, 2] = 0  # a zero extent on one axis
    assert np.array_equal(morton_face_order(flat, faces), _z_order_by_bits(flat, faces))


@pytest.mark.parametrize("bad", [3, -1])
def test_morton_face_order_refuses_face_indices_past_the_positions(bad):
    with pytest.raises(IndexError, match="mesh.faces"):
        morton_face_order(np.zeros((3, 3), np.float32), np.array([[0, 1, 2], [0, 2, bad]]))
