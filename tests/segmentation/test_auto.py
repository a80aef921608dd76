"""Automatic proposals: planes, regions, components; `publisher segment --auto` and building from it."""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest

from publisher.model import Mesh
from publisher.segmentation.auto import components, ransac_planes, region_growing
from tests.conftest import cli, shared_scan, write_project


def _box(n: int = 20) -> Mesh:
    """A closed unit cube, each side an n x n grid of triangles, plus a separate small cube."""
    import pymeshlab

    from publisher.meshlab import from_pymeshlab

    ms = pymeshlab.MeshSet()
    ms.create_cube()
    ms.meshing_surface_subdivision_midpoint(iterations=4)
    cube = from_pymeshlab(ms.current_mesh())
    small = cube.vertices * 0.1 + 3.0
    return Mesh(np.concatenate([cube.vertices, small]),
                np.concatenate([cube.faces, cube.faces + cube.n_vertices]))


def test_planes_find_the_six_sides_of_a_cube():
    proposal = ransac_planes(_box(), max_planes=8, min_share=0.05)
    planes = [p for p in proposal.parts if p.normal is not None]
    assert len(planes) == 6
    axes = sorted(int(np.argmax(np.abs(p.normal))) for p in planes)
    assert axes == [0, 0, 1, 1, 2, 2]
    assert all(abs(p.area_share - 1 / 6) < 0.02 for p in planes)
    assert proposal.labels.max() == len(proposal.parts) - 1


def test_regions_split_at_creases_and_components_at_gaps():
    regions = region_growing(_box(), max_angle=10, min_share=0.001)
    assert len(regions.parts) == 12                      # six sides of each cube
    parts = components(_box(), min_share=0.0001)
    assert len(parts.parts) == 2 and parts.parts[0].area_share > 0.98


@pytest.mark.slow
def test_segment_auto_and_build_from_the_proposal(tmp_path, small_column_ply):
    project = write_project(tmp_path / "p", small_column_ply, depth=7)
    result = cli("segment", project, "--auto", "--method", "regions", "-o", tmp_path / "prop", "--json")
    assert result.code == 0, result.err
    out = tmp_path / "prop"
    assert {p.name for p in out.iterdir()} == {"labelled.ply", "segments.toml", "preview.png", "proposal.json"}
    table = tomllib.loads((out / "segments.toml").read_text())
    summary = json.loads((out / "proposal.json").read_text())
    assert len(table["segments"]) == len(summary["parts"]) >= 2
    # the proposal builds as it is: its table and labelled PLY
    text = (out / "segments.toml").read_text() + '\n[object]\ntitle = "c"\nidentifier = "c"\nlicence = "CC0-1.0"\n' \
        "[texture]\nenabled = false\n[[lods.levels]]\nratio = 0.2\n"
    (out / "publisher.toml").write_text(text)
    built = cli("build", out / "publisher.toml", "-o", tmp_path / "built", "--json")
    assert built.code == 0, built.err
    assert json.loads(built.out)["levels"][0]["faces"] == sum(p["faces"] for p in summary["parts"])


@pytest.mark.slow
def test_church_planes_find_walls_and_floor(tmp_path):
    scan = shared_scan("church_pointcloud/pc.ply")
    project = write_project(tmp_path, scan, depth=9)
    # the nave's short walls are each about half a percent of this scan's surface: keep parts that small
    project.write_text(project.read_text().replace('units = "m"', 'units = "m"\nup_axis = "y"')
                       + "[segmentation.auto]\nmin_share = 0.005\n")
    result = cli("segment", project, "--auto", "-o", tmp_path / "prop", "--json")
    assert result.code == 0, result.err
    parts = json.loads(result.out)["proposal"]["parts"]
    normals = np.array([p["normal"] for p in parts if p["normal"] is not None])
    up = np.abs(normals[:, 1])                        # the church is y-up
    assert (up > 0.95).sum() >= 1                     # the floor / ground
    assert (up < 0.2).sum() >= 3                      # walls
    walls = normals[up < 0.2]
    # walls facing two different directions (the nave's long and short sides)
    assert np.abs(walls @ walls[0]).min() < 0.3
