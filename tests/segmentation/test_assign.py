"""Segments from rules, label tables and per-segment files; warnings and errors that name the rule."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from publisher.config import project_from_dict
from publisher.errors import ConfigError, PublisherWarning
from publisher.segmentation.assign import segment_model
from publisher.segmentation.cut import signed_distance
from publisher.synthetic import COLUMN_BANDS

BANDS = [
    {"id": "base", "name": "Base", "rule": {"kind": "band", "max": COLUMN_BANDS["base"][1]}},
    {"id": "shaft", "name": "Shaft", "rule": {"kind": "band", "min": COLUMN_BANDS["shaft"][0],
                                              "max": COLUMN_BANDS["shaft"][1]}},
    {"id": "capital", "name": "Capital", "rule": {"kind": "band", "min": COLUMN_BANDS["capital"][0]}},
]


def project(segments, **extra):
    data = {"object": {"title": "t", "identifier": "t", "licence": "CC0-1.0"}, "inputs": [{"path": "x.ply"}],
            "segments": segments, **extra}
    return project_from_dict(data, source=Path("publisher.toml"))


def test_height_bands_give_base_shaft_and_capital(column_surface):
    mesh, segments = segment_model(column_surface, project(BANDS), np.zeros(3))
    assert [s.id for s in segments] == ["base", "shaft", "capital"]
    centre_z = mesh.vertices[mesh.faces].mean(axis=1)[:, 2]
    bounds = {"base": (-np.inf, 0.30), "shaft": (0.30, 2.62), "capital": (2.62, np.inf)}
    for code, name in enumerate(["base", "shaft", "capital"]):
        lo, hi = bounds[name]
        z = centre_z[mesh.labels == code]
        assert len(z) > 100 and z.min() >= lo - 1e-9 and z.max() <= hi + 1e-9, name
    # the cuts lie on their planes: vertices shared by two segments are at z = 0.30 or z = 2.62
    from publisher.segmentation.borders import border_vertices

    border_z = mesh.vertices[border_vertices(mesh), 2]
    assert len(border_z) > 50
    assert np.all(np.isclose(border_z, 0.30, atol=1e-12) | np.isclose(border_z, 2.62, atol=1e-12))
    assert np.bincount(mesh.labels).sum() == mesh.n_faces
    assert mesh.face_areas().sum() == pytest.approx(column_surface.face_areas().sum(), rel=1e-9)


def test_without_cut_borders_are_ragged(column_surface):
    mesh, _ = segment_model(column_surface, project(BANDS, segmentation={"cut": False}), np.zeros(3))
    assert mesh.n_faces == column_surface.n_faces


def test_rule_selecting_nothing_warns(column_surface):
    specs = BANDS + [{"id": "statue", "name": "Statue", "rule": {"kind": "sphere", "centre": [9, 9, 9],
                                                                "radius": 0.1}}]
    with pytest.warns(PublisherWarning, match=r"segments\.3\.rule \(statue\) selects no face"):
        segment_model(column_surface, project(specs), np.zeros(3))


def test_overlapping_rules_warn_and_the_first_wins(column_surface):
    specs = [BANDS[0], {"id": "lower", "name": "Lower half", "rule": {"kind": "band", "max": 1.5}},
             {"id": "rest", "name": "Rest"}]
    with pytest.warns(PublisherWarning, match=r"segments\.1\.rule \(lower\) overlaps base"):
        mesh, _ = segment_model(column_surface, project(specs), np.zeros(3))
    z = mesh.vertices[mesh.faces].mean(axis=1)[:, 2]
    assert (mesh.labels[z < 0.29] == 0).all() and (mesh.labels[(z > 0.31) & (z < 1.49)] == 1).all()
    assert (mesh.labels[z > 1.51] == 2).all()


def test_faces_in_no_segment_are_an_error(column_surface):
    with pytest.raises(ConfigError, match=r"publisher.toml: segments: .* faces belong to no segment"):
        segment_model(column_surface, project(BANDS[:2]), np.zeros(3))


def test_rules_in_file_coordinates_for_georeferenced_scans(column_surface):
    origin = np.array([500_000.0, 4_000_000.0, 100.0])
    specs = [dict(BANDS[0], rule={"kind": "band", "max": 100.30}), {"id": "rest", "name": "Rest"}]
    mesh, _ = segment_model(column_surface, project(specs), origin)
    z = mesh.vertices[mesh.faces].mean(axis=1)[:, 2]
    assert (mesh.labels[z < 0.29] == 0).all() and (mesh.labels[z > 0.31] == 1).all()


def test_other_rule_kinds(column_surface):
    specs = [
        {"id": "top", "name": "Top", "rule": {"kind": "halfspace", "point": [0, 0, 2.9], "normal": [0, 0, 1]}},
        {"id": "core", "name": "Core", "rule": {"kind": "cylinder", "point": [0, 0, 0], "axis": [0, 0, 1],
                                                "radius": 0.3, "min": 0.5, "max": 2.0}},
        {"id": "corner", "name": "Corner", "rule": {"kind": "box", "min": [0.2, 0.2, -1], "max": [0.34, 1, 0.2]}},
        {"id": "ball", "name": "Ball", "rule": {"kind": "sphere", "centre": [0, 0, 2.7], "radius": 0.32}},
        {"id": "side", "name": "Side", "rule": {"kind": "plane", "point": [0.36, 0, 0], "normal": [1, 0, 0],
                                                "thickness": 0.02}},
        {"id": "rest", "name": "Rest"},
    ]
    mesh, _ = segment_model(column_surface, project(specs), np.zeros(3))
    counts = np.bincount(mesh.labels, minlength=6)
    assert (counts > 0).all(), counts
    c = mesh.vertices[mesh.faces].mean(axis=1)
    assert (c[mesh.labels == 0, 2] > 2.9 - 1e-9).all()
    assert (np.abs(c[mesh.labels == 4, 0] - 0.36) <= 0.01).all()
    assert signed_distance(mesh.vertices, (0, 0, 2.9), (0, 0, 1))[mesh.faces[mesh.labels == 0]].min() > -1e-9


def test_label_table(column_surface):
    z = column_surface.vertices[:, 2]
    raw = np.where(z < 1.0, 7, np.where(z < 2.0, 3, 9)).astype(np.int32)
    mesh = column_surface.with_(vertex_scalars={"scalar_label": raw})
    specs = [{"id": "low", "name": "Low", "labels": [7]}, {"id": "high", "name": "High", "labels": [3, 9]}]
    out, segments = segment_model(mesh, project(specs, segmentation={"attribute": "scalar_label"}), np.zeros(3))
    cz = out.vertices[out.faces].mean(axis=1)[:, 2]
    assert (out.labels[cz < 0.95] == 0).all() and (out.labels[cz > 1.05] == 1).all()
    with pytest.raises(ConfigError, match=r"label values 9 of 'scalar_label' are in no segment's labels"):
        segment_model(mesh, project(specs[:1] + [{"id": "h", "name": "H", "labels": [3]}],
                                    segmentation={"attribute": "scalar_label"}), np.zeros(3))
    with pytest.warns(PublisherWarning, match=r"segments\.1\.labels \(high\): no face has label 4"):
        segment_model(mesh, project([specs[0], {"id": "high", "name": "High", "labels": [3, 9, 4]}],
                                    segmentation={"attribute": "scalar_label"}), np.zeros(3))
    with pytest.raises(ConfigError, match="segmentation.attribute"):
        segment_model(mesh, project(specs, segmentation={"attribute": "nope"}), np.zeros(3))


@pytest.mark.parametrize("segments, where, match", [
    ([{"id": "a.b", "name": "A"}], "segments.0.id", "pattern"),
    ([{"id": "a", "name": "A"}, {"id": "a", "name": "B", "labels": [1]}], "segments", "unique"),
    ([{"id": "a", "name": "A", "labels": [1]}, {"id": "b", "name": "B", "labels": [1]}], "segments",
     "label 1 is given to both a and b"),
    ([{"id": "a", "name": "A", "rule": {"kind": "band", "min": 2, "max": 1}}], "segments.0.rule.band",
     "min must be below max"),
    ([{"id": "a", "name": "A", "links": [{"label": "x", "url": "javascript:alert(1)"}]}],
     "segments.0.links.0.url", "only http"),
    ([{"id": "Ünï", "name": "A"}], "segments.0.id", "pattern"),
])
def test_bad_segment_tables_name_the_field(segments, where, match):
    with pytest.raises(ConfigError) as info:
        project(segments)
    assert info.value.where.startswith(where.split(".band")[0]) and match in str(info.value)
