"""A surface with more boundary vertices than a coarse level has faces (a reconstruction trimmed in the
scan's noise is full of small holes): the level lets its boundary move and stays on the surface, the
segment borders and the cuts between slabs stay exact; a level that can afford the boundary keeps it."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.spatial import cKDTree

from publisher.config import LodSettings as Lods
from publisher.errors import PublisherWarning
from publisher.inspect import topology
from publisher.model import Mesh
from publisher.stages.lods import boundary_kept, decimate, open_boundary
from publisher.stages.qa import deviation
from tests.surface_helpers import wavy_column


@pytest.fixture(scope="module")
def holed() -> Mesh:
    return wavy_column(300)


def _decimated(mesh: Mesh, faces: int, **kwargs) -> tuple[Mesh, list[str]]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        level = decimate(mesh, faces, Lods(), **kwargs)
    return level, [str(w.message) for w in caught if issubclass(w.category, PublisherWarning)]


def test_the_boundary_counts_every_hole(holed):
    assert np.count_nonzero(open_boundary(wavy_column(0))) == 480  # the two rims
    edges = np.sort(np.concatenate([holed.faces[:, [0, 1]], holed.faces[:, [1, 2]], holed.faces[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    expected = np.zeros(holed.n_vertices, bool)
    expected[unique[counts == 1]] = True
    assert np.array_equal(open_boundary(holed), expected) and expected.sum() > 4000


@pytest.mark.parametrize("max_faces", [None, 20_000])
def test_a_coarse_level_of_a_surface_full_of_holes_stays_on_it(holed, max_faces):
    """With its 4,000 boundary vertices kept, a level of 960 faces was a fan of slivers from one vertex
    across the column (about 4,400 faces, mean 0.16, max 0.48: the radius)."""
    assert not boundary_kept(holed, 960, preserve=True)[0]
    level, _ = _decimated(holed, 960, exact_borders=False, max_faces=max_faces)
    assert abs(level.n_faces - 960) <= 0.03 * 960
    measured = deviation(level, holed)
    assert measured.mean < 0.02 and measured.max < 0.25, measured


def test_a_level_that_can_afford_the_boundary_keeps_it(holed):
    assert boundary_kept(holed, holed.n_faces // 2, preserve=True)[0]
    level, _ = _decimated(holed, holed.n_faces // 2, exact_borders=False)
    kept, _ = cKDTree(level.vertices).query(holed.vertices[open_boundary(holed)])
    assert np.all(kept == 0)
    assert topology(level).holes == topology(holed).holes


@pytest.mark.parametrize("ratio", [0.1, 0.25])
def test_in_slabs_a_moving_boundary_is_as_close_as_whole_and_uncracked(holed, ratio):
    faces = int(ratio * holed.n_faces)
    whole, _ = _decimated(holed, faces, exact_borders=False)
    slabs, _ = _decimated(holed, faces, exact_borders=False, max_faces=20_000)
    assert abs(slabs.n_faces - faces) <= 0.03 * faces
    a, b = deviation(whole, holed), deviation(slabs, holed)
    assert b.mean <= 1.5 * a.mean and b.max <= 2.0 * a.max, (a, b)
    # no crack: every boundary edge of the level lies along a hole or a rim of the input
    edges = open_boundary(slabs)
    distance, _ = cKDTree(holed.vertices[open_boundary(holed)]).query(slabs.vertices[edges])
    assert distance.max() < 0.1


def test_segment_borders_stay_exact_while_the_boundary_moves(holed):
    assert not boundary_kept(holed, holed.n_faces // 10, preserve=True)[0]
    level, said = _decimated(holed, holed.n_faces // 10, exact_borders=True, border_vertices=240)
    assert not any("segment borders" in s for s in said)
    # the two segments still meet along one shared polyline on y = 1 (no gap between them)
    shared = np.intersect1d(level.faces[level.labels == 0], level.faces[level.labels == 1])
    assert len(shared) > 100
    y = level.vertices[level.faces].mean(axis=1)[:, 1]
    assert ((y > 1.0) == (level.labels == 1)).mean() > 0.98
