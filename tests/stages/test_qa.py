"""Deviation of a level from the full mesh: its own samples, whatever was measured before it."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from publisher.model import Mesh
from publisher.stages.qa import DeviationTarget, surface_samples


def _sphere(subdivisions: int) -> Mesh:
    s = trimesh.creation.icosphere(subdivisions)
    return Mesh(s.vertices, s.faces)


def test_a_level_measures_the_same_first_or_after_others():
    full, coarse, finer = _sphere(5), _sphere(2), _sphere(3)
    first = DeviationTarget(full).measure(coarse, samples=20_000)
    target = DeviationTarget(full)
    target.measure(finer, samples=20_000)
    target.measure(finer, samples=30_000)
    assert target.measure(coarse, samples=20_000) == first
    assert first.samples == 20_000 + coarse.n_vertices and first.mean > 0


def test_samples_lie_on_the_surface_uniformly_by_area():
    mesh = Mesh(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 3], [1, 0, 3], [0, 3, 3]], float),
                np.array([[0, 1, 2], [3, 4, 5]]))  # areas 0.5 and 1.5, on z = 0 and z = 3
    points = surface_samples(mesh, 40_000)
    assert np.array_equal(points, surface_samples(mesh, 40_000))
    top_face = np.isclose(points[:, 2], 3.0)
    assert (top_face | np.isclose(points[:, 2], 0.0)).all()
    assert np.mean(top_face) == pytest.approx(0.75, abs=0.01)
    top = points[top_face]
    assert (top[:, 0] >= 0).all() and (top[:, 1] >= 0).all() and (top[:, 0] + top[:, 1] / 3 <= 1 + 1e-12).all()
