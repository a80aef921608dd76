"""Every level keeps the borders between segments: no crack opens, border vertices coincide exactly."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from publisher.config import LodLevel, project_from_dict
from publisher.config import LodSettings as Lods
from publisher.model import Mesh
from publisher.segmentation.assign import segment_model
from publisher.segmentation.borders import border_vertices, weld
from publisher.stages.lods import make_lods
from tests.segmentation.test_assign import BANDS


def _boundary_positions(mesh: Mesh) -> set[tuple[float, float, float]]:
    e = np.sort(np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]], mesh.faces[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(e, axis=0, return_counts=True)
    return set(map(tuple, mesh.vertices[np.unique(unique[counts == 1])]))


def _pieces(mesh: Mesh) -> list[Mesh]:
    """The level cut into one mesh per segment, each with its own copy of its vertices (as the U3D
    nodes and glTF primitives are)."""
    out = []
    for label in np.unique(mesh.labels):
        faces = mesh.faces[mesh.labels == label]
        used = np.unique(faces)
        remap = np.full(mesh.n_vertices, -1)
        remap[used] = np.arange(len(used))
        out.append(Mesh(mesh.vertices[used], remap[faces], labels=np.full(len(faces), label, np.int32)))
    return out


@pytest.fixture(scope="module", params=["exact", "follow"])
def levels(request, column_surface):
    project = project_from_dict({"object": {"title": "t", "identifier": "t", "licence": "CC0-1.0"},
                                 "inputs": [{"path": "x.ply"}], "segments": BANDS,
                                 "segmentation": {"borders": request.param}}, source=Path("p.toml"))
    full, _ = segment_model(column_surface, project, np.zeros(3))
    settings = Lods(levels=(LodLevel(ratio=0.5), LodLevel(ratio=0.1), LodLevel(ratio=0.02)))
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        lods = make_lods(full, settings, exact_borders=request.param == "exact")
    # the levels the build says are too coarse for exact borders ("the borders follow the faces")
    following = {lod.name for lod in lods if any(f"level {lod.name}:" in str(w.message) and "follow the faces"
                                                  in str(w.message) for w in said)}
    return request.param, lods, following


def test_no_level_has_a_boundary_the_original_lacked(levels):
    _, lods, _ = levels
    original = _boundary_positions(lods[0].mesh)
    for lod in lods:
        pieces = _pieces(lod.mesh)
        union = weld(Mesh(np.concatenate([p.vertices for p in pieces]),
                          np.concatenate([p.faces + o for p, o in
                                          zip(pieces, np.cumsum([0] + [p.n_vertices for p in pieces[:-1]]))])))
        assert _boundary_positions(union) <= original, lod.name


def test_border_vertices_of_adjacent_segments_coincide(levels):
    mode, lods, following = levels
    assert following <= {"d2"}  # only the coarsest level may let its borders follow the faces
    full_border = set(map(tuple, lods[0].mesh.vertices[border_vertices(lods[0].mesh)]))
    for lod in lods:
        pieces = {int(p.labels[0]): p for p in _pieces(lod.mesh)}
        boundaries = {k: _boundary_positions(p) for k, p in pieces.items()}
        for a, b in ((0, 1), (1, 2)):
            shared = boundaries[a] & boundaries[b]
            assert len(shared) >= (8 if mode == "exact" else 1), (lod.name, a, b)
        border = set(map(tuple, lod.mesh.vertices[border_vertices(lod.mesh)]))
        if mode == "exact" and lod.name not in following:
            # the full mesh's own border vertices, at their exact positions, so the cuts stay on
            # their planes at every level
            assert border <= full_border, lod.name
            z = lod.mesh.vertices[border_vertices(lod.mesh), 2]
            assert np.all(np.isclose(z, 0.30, atol=1e-12) | np.isclose(z, 2.62, atol=1e-12)), lod.name


def test_segment_face_counts_add_up(levels):
    _, lods, _ = levels
    for lod in lods:
        counts = np.bincount(lod.mesh.labels, minlength=3)
        assert counts.sum() == lod.mesh.n_faces and (counts > 0).all(), lod.name


def test_levels_reach_their_targets(levels):
    mode, lods, _ = levels
    full = lods[0].mesh.n_faces
    for lod in lods[1:]:
        target = lod.parameters["target_faces"]
        # exact borders may cost a few faces more on the lowest levels
        slack = 0.02 if mode == "follow" or target > 0.05 * full else 0.15
        assert lod.mesh.n_faces <= target * (1 + slack) + 10, (lod.name, lod.mesh.n_faces, target)
