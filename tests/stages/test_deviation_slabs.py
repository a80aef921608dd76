"""The deviation of a level measured slab by slab against a full mesh too large for MeshLab whole."""

from __future__ import annotations

import numpy as np
import pytest

from publisher.model import Mesh
from publisher.stages import qa
from publisher.stages.qa import DeviationTarget, _level_points
from publisher.stages.slabs import slabs_of

SAMPLES = 20_000


def _height(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return 0.05 * np.sin(7 * x) * np.cos(5 * y) + 0.02 * np.sin(23 * x + 3 * y)


def _grid(x0: float, x1: float, nx: int, y0: float, y1: float, ny: int) -> Mesh:
    """A wavy height field over [x0, x1] x [y0, y1], (nx - 1) (ny - 1) 2 faces."""
    x, y = np.meshgrid(np.linspace(x0, x1, nx), np.linspace(y0, y1, ny), indexing="ij")
    vertices = np.column_stack([x.ravel(), y.ravel(), _height(x, y).ravel()])
    i = np.arange(nx - 1)[:, None] * ny + np.arange(ny - 1)[None, :]
    quads = np.stack([i, i + ny, i + ny + 1, i + 1], axis=-1).reshape(-1, 4)
    return Mesh(vertices, np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]]))


def _blob(centre, radius: float = 0.05) -> Mesh:
    """A small closed octahedron at ``centre``."""
    d = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    faces = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]
    return Mesh(np.asarray(centre, float) + radius * d, np.array(faces))


def _joined(*meshes: Mesh) -> Mesh:
    offsets = np.cumsum([0] + [m.n_vertices for m in meshes[:-1]])
    return Mesh(np.concatenate([m.vertices for m in meshes]),
                np.concatenate([m.faces + o for m, o in zip(meshes, offsets)]))


@pytest.fixture(scope="module")
def full() -> Mesh:
    return _grid(0.0, 3.0, 241, 0.0, 1.0, 81)  # 38,400 faces, longest along x


@pytest.fixture
def loads(monkeypatch) -> list[int]:
    """The faces of every mesh the deviation loads into MeshLab as a target, in order."""
    seen: list[int] = []
    real = qa.meshset

    def recording(*meshes: Mesh):
        seen.extend(m.n_faces for m in meshes)
        return real(*meshes)

    monkeypatch.setattr(qa, "meshset", recording)
    return seen


def _assert_same(sliced, whole, level: Mesh) -> None:
    """Every sample counted; each sample's distance is the same in a slab as against the whole mesh, so
    the max is equal and the mean and RMS differ only by MeshLab's own sums (about 1e-8 of them)."""
    assert sliced.samples == whole.samples == len(_level_points(level, SAMPLES))
    assert sliced.max == whole.max and sliced.diagonal == whole.diagonal
    for name in ("mean", "rms", "std"):
        assert getattr(sliced, name) == pytest.approx(getattr(whole, name), rel=1e-7, abs=0), name


def test_slabs_measure_what_the_whole_mesh_measures(full, loads):
    level = _grid(0.0, 3.0, 37, 0.0, 1.0, 13)  # coarser: off the full surface between its vertices
    max_faces = full.n_faces // 5
    whole_target = DeviationTarget(full)
    whole = [whole_target.measure(level, SAMPLES), whole_target.measure(level, SAMPLES)]
    assert loads == [full.n_faces]  # whole: loaded once, kept across levels
    del loads[:]
    sliced = DeviationTarget(full, max_faces=max_faces).measure(level, SAMPLES)
    _assert_same(sliced, whole[0], level)
    assert whole[0] == whole[1] and sliced.mean > 0
    count = slabs_of(full, max_faces).count
    assert count >= 5 and len(loads) == count  # one load a slab: no sample was beyond the margin
    assert max(loads) < 2 * max_faces  # a slab and its margins, never the whole mesh


def test_a_far_blob_is_measured_with_a_wider_margin_not_lost(full, loads):
    level = _joined(_grid(0.0, 3.0, 37, 0.0, 1.0, 13),
                    _blob([1.5, 0.5, 0.6]),   # above a middle slab, far beyond the margin
                    _blob([6.0, 0.5, 0.0]))   # beyond the last slab along the axis
    whole = DeviationTarget(full).measure(level, SAMPLES)
    del loads[:]
    target = DeviationTarget(full, max_faces=full.n_faces // 5)
    sliced = target.measure(level, SAMPLES)
    _assert_same(sliced, whole, level)
    assert whole.max == pytest.approx(3.0, abs=0.06) and target.margin < 0.6 / 10
    count = slabs_of(full, full.n_faces // 5).count
    assert len(loads) > count  # the blobs' slabs were measured again
    assert full.n_faces in loads  # the blob 3 beyond the end reaches back over the whole mesh


def test_only_the_samples_beyond_the_margin_are_measured_again(full, monkeypatch):
    """Each sample's own distance is read back, so a wider margin is given only the samples the first
    one left out (the blob's), not the whole slab's."""
    level = _joined(_grid(0.0, 3.0, 37, 0.0, 1.0, 13), _blob([1.5, 0.5, 0.6]))
    calls = []
    real = qa._distances

    def recording(ms, points, maxdist):
        calls.append((len(points), maxdist))
        return real(ms, points, maxdist)

    monkeypatch.setattr(qa, "_distances", recording)
    target = DeviationTarget(full, max_faces=full.n_faces // 5)
    sliced = target.measure(level, SAMPLES)
    wider = [n for n, maxdist in calls if maxdist > target.margin]
    first = [n for n, maxdist in calls if maxdist == target.margin]
    assert wider and sum(first) == sliced.samples
    assert max(wider) < 0.05 * max(first)  # the blob's samples only
    _assert_same(sliced, DeviationTarget(full).measure(level, SAMPLES), level)


def test_a_level_inside_one_slab_loads_one_slab(full, loads):
    slabs = slabs_of(full, full.n_faces // 5)
    lo, hi = slabs.bounds(2)
    level = _grid(lo + 0.01, hi - 0.01, 9, 0.2, 0.8, 9)
    whole = DeviationTarget(full).measure(level, SAMPLES)
    del loads[:]
    sliced = DeviationTarget(full, max_faces=full.n_faces // 5).measure(level, SAMPLES)
    _assert_same(sliced, whole, level)
    assert len(loads) == 1 and loads[0] < full.n_faces // 2


def test_many_levels_load_each_slab_once(full, loads):
    """``measure_many`` (the deviation stage's): every slab loaded once for all the levels, each level's
    figures those of the whole mesh; a level with a far blob still measured again, not lost."""
    levels = [_grid(0.0, 3.0, 37, 0.0, 1.0, 13), _grid(0.0, 3.0, 13, 0.0, 1.0, 5),
              _joined(_grid(0.0, 3.0, 19, 0.0, 1.0, 7), _blob([1.5, 0.5, 0.6]))]
    whole_target = DeviationTarget(full)
    whole = [whole_target.measure(level) for level in levels]
    del loads[:]
    target = DeviationTarget(full, max_faces=full.n_faces // 5)
    many = target.measure_many(levels)
    together = len(loads)
    del loads[:]
    for level in levels:                # one by one: each level loads every slab (they all span the axis)
        target.measure(level)
    count = slabs_of(full, full.n_faces // 5).count
    assert together == len(loads) - 2 * count > count  # each slab once for the three, the wider ones as before
    for sliced, measured, level in zip(many, whole, levels):
        assert sliced.samples == measured.samples == len(_level_points(level, None))
        assert sliced.max == measured.max
        assert sliced.mean == pytest.approx(measured.mean, rel=1e-7, abs=0)
    assert DeviationTarget(full).measure_many(levels) == whole  # whole: as measure
