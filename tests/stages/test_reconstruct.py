"""Reconstruction on the generated column: trimmed Poisson surface, colour from the points."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from publisher.config import ReconstructionSettings as Reconstruction
from publisher.errors import InputError
from publisher.model import Mesh
from publisher.stages.reconstruct import far_area_fraction, reconstruct


@pytest.fixture(scope="module")
def surface(small_column_cloud):
    return reconstruct(small_column_cloud, Reconstruction(depth=8, threads=1))


def test_surface_stays_near_the_points(surface, small_column_cloud):
    mesh, report = surface
    tree = cKDTree(small_column_cloud.vertices)
    fraction = far_area_fraction(mesh, tree, 0.02 * small_column_cloud.diagonal())
    assert fraction < 0.01
    assert report.far_area_fraction == pytest.approx(fraction, abs=1e-3)
    assert report.trimmed_faces == mesh.n_faces < report.poisson_faces


def _outside_the_column(mesh):
    """Faces whose centroid lies more than the trim distance (3.4 cm here) below the ground or beyond
    the abacus' footprint (0.42 m)."""
    c = mesh.vertices[mesh.faces].mean(axis=1)
    return (c[:, 2] < -0.035) | (np.abs(c[:, :2]).max(axis=1) > 0.42 + 0.035)


def test_invented_surface_is_trimmed(surface):
    mesh, _ = surface
    assert not _outside_the_column(mesh).any()


def test_untrimmed_poisson_does_invent_surface(small_column_cloud):
    mesh, report = reconstruct(small_column_cloud, Reconstruction(depth=7, threads=1, trim=False))
    assert report.far_area_fraction > 0.05      # the paper's complaint, which the trim removes
    assert _outside_the_column(mesh).sum() > 100


def test_colour_matches_the_nearest_point(surface, small_column_cloud):
    mesh, _ = surface
    _, nearest = cKDTree(small_column_cloud.vertices).query(mesh.vertices)
    error = np.abs(mesh.colors[:, :3].astype(int) - small_column_cloud.colors[nearest, :3]).mean(axis=0)
    assert (error < 5).all(), error


def test_labels_start_at_zero(surface):
    assert (surface[0].labels == 0).all()


def test_too_few_points():
    cloud = Mesh(np.random.default_rng(0).random((50, 3)))
    with pytest.raises(InputError, match="50 points"):
        reconstruct(cloud, Reconstruction(threads=1))


def test_existing_normals_are_kept(small_column_cloud):
    from publisher.stages.reconstruct import estimate_normals

    normals = np.tile(np.float32([0, 0, 1]), (small_column_cloud.n_vertices, 1))
    cloud = small_column_cloud.with_(normals=normals)
    kept, how = estimate_normals(cloud, Reconstruction(normals="auto", threads=1))
    assert how == "kept" and kept.normals is cloud.normals
    computed, how = estimate_normals(cloud, Reconstruction(normals="compute", threads=1))
    assert how == "estimated" and not np.allclose(computed.normals, normals)
    # estimated normals of the column point outwards (away from the axis) on the shaft
    v = cloud.vertices
    shaft = (v[:, 2] > 0.5) & (v[:, 2] < 2.4)
    radial = v[shaft, :2] / np.linalg.norm(v[shaft, :2], axis=1, keepdims=True)
    outward = np.einsum("ij,ij->i", computed.normals[shaft, :2], radial)
    assert np.mean(outward > 0) > 0.95


def test_canonical_order_depends_on_the_geometry_alone(surface):
    from publisher.meshlab import canonical_order

    mesh = surface[0]
    rng = np.random.default_rng(3)
    perm = rng.permutation(mesh.n_vertices)
    inverse = np.argsort(perm)
    faces = inverse[mesh.faces][rng.permutation(mesh.n_faces)]
    faces = np.roll(faces, 1, axis=1)  # another first corner, the same orientation
    shuffled = Mesh(mesh.vertices[perm], faces, colors=mesh.colors[perm], normals=mesh.normals[perm])
    a, b = canonical_order(mesh), canonical_order(shuffled)
    assert not np.array_equal(shuffled.vertices, a.vertices)
    for name in ("vertices", "faces", "colors", "normals", "labels"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert (a.faces[:, 0] < a.faces[:, 1:].min(axis=1)).all()
    assert np.allclose(a.face_areas().sum(), mesh.face_areas().sum())


def test_poisson_is_the_same_for_any_threads(small_column_cloud):
    from publisher.stages.reconstruct import estimate_normals, poisson

    settings = Reconstruction(depth=7, threads=1)
    cloud, _ = estimate_normals(small_column_cloud, settings)
    one = poisson(cloud, settings)
    for threads in (2, 2):
        other = poisson(cloud, settings.model_copy(update={"threads": threads}))
        for name in ("vertices", "faces", "normals"):
            assert np.array_equal(getattr(one, name), getattr(other, name)), (threads, name)


def test_auto_depth_follows_the_density(small_column_cloud):
    from publisher.stages.reconstruct import depth_for_density, point_spacing

    mesh, report = reconstruct(small_column_cloud, Reconstruction(threads=1))
    extent = float(np.ptp(small_column_cloud.vertices, axis=0).max())
    assert report.depth == depth_for_density(extent, point_spacing(small_column_cloud.vertices))
    assert 1 <= mesh.n_faces / small_column_cloud.n_vertices <= 4


def test_trial_on_neighbourhoods_estimates_the_faces(surface, small_column_cloud):
    from publisher.stages.reconstruct import TRIAL_POINTS, trial_faces

    assert small_column_cloud.n_vertices > TRIAL_POINTS
    on_crops = trial_faces(small_column_cloud, Reconstruction(threads=1), depth=8, crops_from=0)
    assert on_crops != surface[0].n_faces                  # four neighbourhoods' faces per point, not a copy
    assert abs(on_crops / surface[0].n_faces - 1) < 0.25
    on_subsample = trial_faces(small_column_cloud, Reconstruction(threads=1), depth=8)   # under a million
    assert on_subsample not in (on_crops, surface[0].n_faces)
    assert abs(on_subsample / surface[0].n_faces - 1) < 0.25
    small = small_column_cloud.with_(vertices=small_column_cloud.vertices[::5], normals=None, colors=None)
    whole, _ = reconstruct(small, Reconstruction(threads=1, depth=7, min_points=4, refine_neighbours=0))
    assert trial_faces(small, Reconstruction(threads=1), depth=7) == whole.n_faces   # small: tried whole


def test_vertices_the_grid_makes_coincide_do_not_leave_the_order_to_chance():
    """Two vertices closer than the position grid, listed in either order (as Poisson's threads may list
    them), give the same surface: they are welded before the canonical order."""
    from publisher.stages.reconstruct import _surface

    vertices = np.array([[0, 0, 0], [1, 0, 0], [1e-9, 1, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], float)
    faces = np.array([[0, 1, 2], [0, 3, 1], [0, 4, 1], [1, 5, 3]], np.int32)  # 2 and 3 coincide on the grid
    swap = np.array([0, 1, 3, 2, 4, 5])
    one = _surface(vertices, faces)
    other = _surface(vertices[swap], np.argsort(swap)[faces].astype(np.int32))
    assert one.n_vertices == 5
    assert np.array_equal(one.vertices, other.vertices) and np.array_equal(one.faces, other.faces)
