"""One input file per segment (what CloudCompare's Segment tool exports), fused into one labelled model."""

from __future__ import annotations

import json

import numpy as np
import pytest

from publisher.ingest import read_scan, write_ply
from publisher.inspect import topology
from publisher.model import Mesh
from tests.conftest import cli

HEAD = """units = "m"
[object]
title = "t"
identifier = "t"
licence = "CC0-1.0"
[reconstruct]
depth = 7
threads = 1
[texture]
enabled = false
[html]
enabled = false
[[lods.levels]]
ratio = 0.3
"""


def _segment_table(names):
    return "".join(f'[[segments]]\nid = "{n}"\nname = "{n.title()}"\ninput = "{n}.ply"\n' for n in names)


def _pieces(mesh: Mesh, labels: np.ndarray) -> list[Mesh]:
    out = []
    for label in np.unique(labels):
        faces = mesh.faces[labels == label]
        used = np.unique(faces)
        remap = np.full(mesh.n_vertices, -1)
        remap[used] = np.arange(len(used))
        out.append(Mesh(mesh.vertices[used], remap[faces], colors=mesh.colors[used]))
    return out


@pytest.mark.slow
def test_mesh_per_segment_is_welded_and_labelled(tmp_path, column_surface):
    z = column_surface.vertices[column_surface.faces].mean(axis=1)[:, 2]
    labels = np.digitize(z, [0.3, 2.62])
    names = ["base", "shaft", "capital"]
    for name, piece in zip(names, _pieces(column_surface, labels)):
        (tmp_path / f"{name}.ply").write_bytes(write_ply(piece))
    (tmp_path / "publisher.toml").write_text(HEAD + _segment_table(names))
    result = cli("build", tmp_path / "publisher.toml", "-o", tmp_path / "out", "--json")
    assert result.code == 0, result.err
    full = read_scan(tmp_path / "out" / "lods" / "full.ply").mesh
    assert np.bincount(full.labels).tolist() == np.bincount(labels).tolist()
    # the three files share their border vertices again: as connected as the original surface
    assert topology(full).components == topology(column_surface).components
    assert topology(full).boundary_edges == topology(column_surface).boundary_edges


@pytest.mark.slow
def test_cloud_per_segment_labels_the_reconstruction(tmp_path, small_column_cloud):
    z = small_column_cloud.vertices[:, 2]
    part = np.digitize(z, [0.3, 2.62])
    names = ["base", "shaft", "capital"]
    for k, name in enumerate(names):
        keep = part == k
        piece = Mesh(small_column_cloud.vertices[keep], colors=small_column_cloud.colors[keep])
        (tmp_path / f"{name}.ply").write_bytes(write_ply(piece))
    (tmp_path / "publisher.toml").write_text(HEAD + _segment_table(names))
    result = cli("build", tmp_path / "publisher.toml", "-o", tmp_path / "out", "--json")
    assert result.code == 0, result.err
    full = read_scan(tmp_path / "out" / "lods" / "full.ply").mesh
    cz = full.vertices[full.faces].mean(axis=1)[:, 2]
    assert (full.labels[cz < 0.25] == 0).mean() > 0.99
    assert (full.labels[(cz > 0.4) & (cz < 2.5)] == 1).mean() > 0.99
    assert (full.labels[cz > 2.7] == 2).mean() > 0.99
    assert [row["name"] for row in json.loads(result.out)["levels"]] == ["full", "d30"]


def test_a_segment_file_missing_names_it(tmp_path):
    (tmp_path / "publisher.toml").write_text(HEAD + _segment_table(["base", "shaft"]))
    (tmp_path / "base.ply").write_bytes(write_ply(Mesh(np.random.default_rng(0).random((200, 3)))))
    result = cli("build", tmp_path / "publisher.toml", "-o", tmp_path / "out")
    assert result.code == 2 and "shaft.ply" in result.err and not (tmp_path / "out").exists()
