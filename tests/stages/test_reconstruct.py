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
