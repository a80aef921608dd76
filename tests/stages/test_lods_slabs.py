"""Decimation in slabs: a mesh larger than MeshLab is given at once is decimated one slab at a time,
with no crack where the slabs meet, its labels kept, and about as close to the input as decimated whole."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from publisher.config import LodLevel
from publisher.config import LodSettings as Lods
from publisher.inspect import topology
from publisher.model import Mesh
from publisher.stages import lods as lods_stage
from publisher.stages.lods import decimate, make_lods
from publisher.stages.qa import deviation
from publisher.stages.slabs import slabs_of
from tests.surface_helpers import wavy_column


@pytest.fixture(scope="module")
def column() -> Mesh:
    return wavy_column()


def test_the_slabs_hold_their_share_of_the_faces(column):
    slabs = slabs_of(column, 20_000)
    assert slabs.axis == 1 and slabs.count == 5
    counts = np.bincount(slabs.face_slab)
    assert counts.max() <= 20_000 and counts.min() > 15_000
    shifted = slabs_of(column, 20_000, shift=0.5)
    assert shifted.count == 6 and not np.isin(shifted.planes, slabs.planes).any()
    assert slabs_of(column, column.n_faces) is None


@pytest.mark.parametrize("exact_borders", [False, True])
def test_a_level_made_in_slabs_has_no_crack_and_keeps_its_labels(column, exact_borders):
    target = column.n_faces // 4
    level = decimate(column, target, Lods(), exact_borders=exact_borders, max_faces=20_000)
    assert abs(level.n_faces - target) <= 0.03 * target
    shape = topology(level)
    assert shape.holes == 2 and shape.components == 1 and shape.non_manifold_edges == 0
    y = level.vertices[level.faces].mean(axis=1)[:, 1]
    assert ((y > 1.0) == (level.labels == 1)).mean() > 0.98


def test_in_slabs_as_close_to_the_input_as_whole(column):
    target = column.n_faces // 10
    whole = decimate(column, target, Lods(), exact_borders=False)
    slabs = decimate(column, target, Lods(), exact_borders=False, max_faces=20_000)
    a, b = deviation(whole, column), deviation(slabs, column)
    assert b.mean <= 1.3 * a.mean and b.max <= 2.0 * a.max


def test_the_next_level_thins_the_kept_slab_borders(column, monkeypatch):
    """A level keeps every input vertex where its slabs meet (that is what makes it crack-free); the
    next level of the cascade, cut elsewhere, decimates them like any other vertex."""
    monkeypatch.setattr(lods_stage, "SLAB_FACES", 20_000)
    levels = make_lods(column, Lods(levels=(LodLevel(ratio=0.5), LodLevel(ratio=0.3))), exact_borders=False)
    for lod in levels[1:]:
        assert topology(lod.mesh).holes == 2 and topology(lod.mesh).components == 1, lod.name
    planes = slabs_of(column, 20_000).planes
    rings = column.vertices[np.any(np.abs(column.vertices[:, 1, None] - planes[None]) < 0.02, axis=1)]

    def kept(mesh: Mesh) -> int:
        distance, _ = cKDTree(rings).query(mesh.vertices)
        return int(np.count_nonzero(distance == 0))

    assert kept(levels[1].mesh) >= 240 * len(planes)      # one input ring along each plane
    assert kept(levels[2].mesh) < 0.25 * kept(levels[1].mesh)
