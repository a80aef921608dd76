"""Levels of detail: face targets, labels kept, borders kept, remeshing recoloured, deviation grows."""

from __future__ import annotations

import numpy as np
import pytest

from publisher.config import LodLevel
from publisher.config import LodSettings as Lods
from publisher.inspect import topology
from publisher.model import Mesh
from publisher.stages.lods import make_lods, target_faces
from publisher.stages.qa import measure_lods


@pytest.fixture(scope="module")
def open_cylinder() -> Mesh:
    """A finely triangulated open cylinder (two border loops), coloured and labelled by height."""
    around, rows = 200, 100
    theta = np.linspace(0, 2 * np.pi, around, endpoint=False)
    y = np.linspace(-1.5, 1.5, rows + 1)
    tt, yy = np.meshgrid(theta, y)
    v = np.stack([np.cos(tt).ravel(), yy.ravel(), np.sin(tt).ravel()], axis=1)
    i, j = np.meshgrid(np.arange(rows), np.arange(around), indexing="ij")
    a = i * around + j
    b = i * around + (j + 1) % around
    c, d = a + around, b + around
    f = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    colours = np.zeros((len(v), 4), np.uint8)
    colours[:, 0] = np.clip((v[:, 1] + 1.5) / 3 * 255, 0, 255)
    colours[:, 3] = 255
    labels = (v[f].mean(axis=1)[:, 1] > 0).astype(np.int32)
    return Mesh(v, f, colors=colours, labels=labels)


@pytest.fixture(scope="module")
def lods(open_cylinder):
    levels = (LodLevel(ratio=0.5), LodLevel(ratio=0.1), LodLevel(faces=2000),
              LodLevel(ratio=0.1, method="remesh"))
    return measure_lods(make_lods(open_cylinder, Lods(levels=levels)))


def test_names_and_targets(lods, open_cylinder):
    assert [lod.name for lod in lods] == ["full", "d50", "d10", "r10", "df2000"]
    for lod in lods[1:]:
        target = lod.parameters["target_faces"]
        if lod.method == "quadric":
            assert abs(lod.mesh.n_faces - target) <= 0.02 * target + 4
    assert target_faces(LodLevel(ratio=0.25), 1000) == 250


def test_labels_survive_every_level(lods):
    for lod in lods:
        assert set(np.unique(lod.mesh.labels)) == {0, 1}, lod.name
        # a face's label agrees with the side of the plane y = 0 it lies on (up to border faces)
        y = lod.mesh.vertices[lod.mesh.faces].mean(axis=1)[:, 1]
        agree = (y > 0) == (lod.mesh.labels == 1)
        assert agree.mean() > 0.97, lod.name


def test_borders_are_preserved(lods, open_cylinder):
    full = topology(open_cylinder)
    assert full.holes == 2
    for lod in lods:
        if lod.method == "quadric":
            assert topology(lod.mesh).holes == 2, lod.name
            border_y = lod.mesh.vertices[:, 1]
            assert border_y.min() == pytest.approx(open_cylinder.vertices[:, 1].min(), abs=1e-6)


def test_colours_follow_the_geometry(lods):
    for lod in lods:
        v = lod.mesh.vertices
        expected = np.clip((v[:, 1] + 1.5) / 3 * 255, 0, 255)
        assert np.abs(lod.mesh.colors[:, 0] - expected).mean() < 6, lod.name


def test_deviation_grows_as_faces_shrink(lods):
    quadric = sorted((lod for lod in lods if lod.method != "remesh"), key=lambda lod: -lod.mesh.n_faces)
    means = [lod.deviation.mean for lod in quadric]
    assert means[0] == 0 and all(a <= b for a, b in zip(means, means[1:]))
    for lod in lods[1:]:
        d = lod.deviation
        assert 0 <= d.mean <= d.rms <= d.max and d.std >= 0 and d.samples > 1000
        assert d.mean_rel == pytest.approx(d.mean / d.diagonal)


def test_remesh_deviates_more_than_decimation(lods):
    by_name = {lod.name: lod for lod in lods}
    assert by_name["r10"].deviation.mean > by_name["d10"].deviation.mean
