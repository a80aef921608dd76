"""The points screened Poisson is given: one per grid cell, the first of the file, sized for the depth."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from publisher.config import ReconstructionSettings as Reconstruction
from publisher.model import Mesh
from publisher.stages.reconstruct import reconstruct
from publisher.stages.subsample import CELLS_PER_LEAF, even_subsample, leaf_size, poisson_sample


def _cells(points: np.ndarray, cell: float) -> np.ndarray:
    return np.floor((points - points.min(axis=0)) / cell).astype(np.int64)


def test_one_point_per_occupied_cell_the_first_in_the_file():
    rng = np.random.default_rng(3)
    points = rng.random((20_000, 3))
    keep = even_subsample(points, 0.1)
    cells = _cells(points, 0.1)
    kept = {tuple(c) for c in cells[keep]}
    assert len(kept) == len(keep)                      # no two kept points share a cell
    assert kept == {tuple(c) for c in cells}           # every occupied cell keeps one
    first = {}
    for i, c in enumerate(map(tuple, cells)):
        first.setdefault(c, i)
    assert sorted(first.values()) == keep.tolist()     # the first point of each cell, indices sorted


def test_the_first_point_of_a_cell_is_kept_whatever_its_place_in_the_cell():
    points = np.array([[0.1, 0.1, 0.1], [1.0, 1, 1], [0.0, 0, 0], [0.5, 0.0, 0.0]])
    assert even_subsample(points, 0.5).tolist() == [0, 1, 3]   # point 2 is in point 0's cell


def _plane(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    xy = rng.random((n, 2))
    return np.column_stack([xy, 0.001 * rng.standard_normal(n)])


def test_a_dense_cloud_is_thinned_to_the_depth_and_a_sparse_one_kept():
    points = _plane(400_000)
    sample = poisson_sample(points, 6)
    columns = (1 / sample.cell) ** 2  # grid columns over the unit square; the noise spans one or two layers
    assert sample.indices is not None and columns <= sample.count(len(points)) <= 2.5 * columns
    assert "depth 6" in sample.reason and f"{sample.count(len(points)):,}" in sample.reason
    assert sample.cell == pytest.approx(leaf_size(1.0, 6) / CELLS_PER_LEAF, rel=1e-2)
    # evenly spread: each kept point's nearest kept neighbour is about a cell away, none far
    kept = points[sample.indices]
    d, _ = cKDTree(kept[:, :2]).query(kept[:, :2], k=2)
    assert np.percentile(d[:, 1], 99) < 1.5 * sample.cell
    assert poisson_sample(points, 12).indices is None  # finer leaves than the points: every point
    assert "every point" in poisson_sample(points, 12).reason


def test_reconstruction_from_the_subsample_uses_the_full_cloud_after_poisson(small_column_cloud):
    """At a depth far coarser than the cloud, Poisson gets the subsample; the report says so, and the
    colour still comes from the nearest of all points."""
    cloud = small_column_cloud
    surface, report = reconstruct(cloud, Reconstruction(depth=6, threads=1))
    assert report.points == cloud.n_vertices and 0 < report.poisson_points < cloud.n_vertices
    assert f"{report.poisson_points:,} of {cloud.n_vertices:,}" in report.poisson_sample
    _, nearest = cKDTree(cloud.vertices).query(surface.vertices)
    assert np.array_equal(surface.colors, cloud.colors[nearest])


def test_the_subsampled_surface_is_the_whole_clouds_within_the_noise(small_column_cloud, monkeypatch):
    """Poisson on the subsample and on every point, each refined onto the whole cloud, give surfaces
    closer to each other than the cloud's noise (1.5 mm; the criterion of tiled against whole)."""
    import publisher.stages.reconstruct as reconstruct_module
    from publisher.stages.subsample import PoissonSample

    cloud = small_column_cloud
    settings = Reconstruction(depth=7, threads=1)
    sub, sub_report = reconstruct(cloud, settings)
    assert sub_report.poisson_points < 0.9 * cloud.n_vertices
    monkeypatch.setattr(reconstruct_module, "poisson_sample", lambda points, depth: PoissonSample(None, 0.0, "all"))
    whole, whole_report = reconstruct(cloud, settings)
    assert whole_report.poisson_points == cloud.n_vertices
    from publisher.stages.qa import deviation

    apart = deviation(sub, whole)  # MeshLab's point-to-surface distance, on area-uniform samples
    assert apart.mean < 0.0015


def test_a_mesh_of_kept_normals_passes_its_normals_to_the_subsample():
    points = _plane(200_000, seed=1)
    normals = np.tile(np.array([[0, 0, 1]], np.float32), (len(points), 1))
    surface, report = reconstruct(Mesh(points, normals=normals), Reconstruction(depth=5, threads=1,
                                                                                normals="keep"))
    assert report.normals == "kept" and report.poisson_points < len(points)
    assert surface.n_faces > 0
