"""Tiled reconstruction: the stitched surface is the whole one within the noise, closed at the seams,
the same whatever the workers, the order tasks finish or the engine (a process pool or Dask)."""

from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.spatial import cKDTree

from publisher.config import ReconstructionSettings as Reconstruction
from publisher.config import project_from_dict
from publisher.errors import ConfigError
from publisher.stages import tiles as T
from publisher.stages.qa import deviation
from publisher.stages.reconstruct import point_spacing, reconstruct
from publisher.synthetic import fluted_column

DEPTH = 8
SIZE = 0.8     # 2 x 2 x 4 tiles over the 3 m column: vertical planes through its axis, horizontal cuts
NOISE = 0.0015  # the generator's noise (metres)


@pytest.fixture(scope="module")
def cloud():
    return fluted_column(50_000)


@pytest.fixture(scope="module")
def whole(cloud):
    return reconstruct(cloud, Reconstruction(depth=DEPTH, threads=1, tiles="off"))


@pytest.fixture(scope="module")
def whole_every_point(cloud):
    """The whole cloud's surface with every point given to Poisson, as each tile gives its own: the same
    trim, so the same borders of the scan (the subsample closes a few of the crevice's small holes)."""
    import publisher.stages.reconstruct as module
    from publisher.stages.subsample import PoissonSample

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(module, "poisson_sample", lambda points, depth: PoissonSample(None, 0.0, "every point"))
        return reconstruct(cloud, Reconstruction(depth=DEPTH, threads=1, tiles="off"))


@pytest.fixture(scope="module")
def tiled(cloud):
    return reconstruct(cloud, Reconstruction(depth=DEPTH, threads=2, tiles=SIZE))


@pytest.fixture(scope="module")
def grid(cloud):
    return T.tile_grid(cloud.vertices, SIZE)


@pytest.fixture(scope="module")
def cell(cloud):
    return T.POISSON_SCALE * float(np.ptp(cloud.vertices, axis=0).max()) / 2 ** DEPTH


@pytest.fixture(scope="module")
def tasks(cloud, grid):
    spacing = point_spacing(cloud.vertices, cKDTree(cloud.vertices))
    rule = (spacing, 4.0, 0.01 * cloud.diagonal())
    return list(T.tile_tasks(cloud, grid, Reconstruction(depth=DEPTH, threads=1), DEPTH, rule, False, 1))


@pytest.fixture(scope="module")
def on_two(tasks):
    return T.run_tasks(tasks, 2)


def _same(a, b):
    return np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)


def test_the_tiled_surface_is_the_whole_one_within_the_noise(tiled, whole):
    (surface, report), (full, _) = tiled, whole
    there, back = deviation(surface, full), deviation(full, surface)
    assert there.mean < NOISE and back.mean < NOISE, (there, back)
    assert report.tiles == 16 and report.tile_size == SIZE
    assert report.far_area_fraction < 0.01


def _boundary(mesh):
    edges = np.sort(np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]], mesh.faces[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    return unique[counts == 1]


def _near_planes(mesh, edges, grid, distance):
    near = np.zeros(len(edges), bool)
    for axis, value in grid.interior_planes():
        near |= np.all(np.abs(mesh.vertices[edges, axis] - value) <= distance, axis=1)
    return edges[near]


def test_no_crack_at_the_tile_borders(tiled, whole_every_point, grid, cell):
    """Every boundary edge of the stitched surface at a tile plane is a border of the scan: the whole
    surface has a border within a few cells of it."""
    surface, full = tiled[0], whole_every_point[0]
    at_seams = _near_planes(surface, _boundary(surface), grid, cell)
    scan_border = cKDTree(full.vertices[np.unique(_boundary(full))])
    distance, _ = scan_border.query(surface.vertices[at_seams].mean(axis=1))
    assert (distance < 4 * cell).all(), np.sort(distance)[-5:] / cell
    assert T.seam_boundary_edges(surface, grid, cell) == len(at_seams)


def test_clipped_tiles_alone_would_crack(on_two, grid, cell):
    """The check above can fail: the tiles put together without their strips leave the planes open."""
    from publisher.model import Mesh

    tiles = sorted((t for t in on_two if len(t.faces)), key=lambda t: t.index)
    offsets = np.cumsum([0] + [len(t.vertices) for t in tiles])
    loose = Mesh(np.concatenate([t.vertices for t in tiles]),
                 np.concatenate([t.faces + o for t, o in zip(tiles, offsets)]))
    stitched = T.stitch(on_two, grid, T.SEAM_TOLERANCE * cell)
    assert len(_near_planes(loose, _boundary(loose), grid, cell)) > 10 * T.seam_boundary_edges(stitched, grid, cell)


def test_the_same_surface_with_one_or_two_workers_and_in_any_order(tasks, on_two, grid, cell):
    tolerance = T.SEAM_TOLERANCE * cell
    two = T.stitch(on_two, grid, tolerance)
    one = T.run_tasks(tasks, 1)
    assert _same(T.stitch(one, grid, tolerance), two)
    assert _same(T.stitch(list(reversed(one)), grid, tolerance), two)


def test_the_same_surface_on_a_dask_cluster(tasks, on_two, grid, cell):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as cluster:
        on_dask = T.run_tasks(tasks, 1, scheduler=cluster.scheduler_address)
    tolerance = T.SEAM_TOLERANCE * cell
    assert _same(T.stitch(on_dask, grid, tolerance), T.stitch(on_two, grid, tolerance))


def test_each_tile_has_the_whole_clouds_cell_size(tasks, cell):
    for task in tasks:
        extent = float(np.ptp(task.points, axis=0).max())
        assert task.scale * extent / 2 ** task.depth == pytest.approx(cell, rel=1e-12)
        assert T.POISSON_SCALE <= task.scale < 2 * T.POISSON_SCALE


def test_auto_tiles_hold_at_most_a_tiles_points_whatever_the_shape(cloud):
    """A column's points spread along its height: "auto" cuts it until the fullest tile holds at most
    the tile's points (counted), not by the area rule a facade would follow."""
    settings = Reconstruction()
    assert settings.tiles == "auto"
    n = cloud.n_vertices
    assert T.tile_size_for(cloud.vertices, settings, tile_points=n) is None
    for share in (2, 5):
        size = T.tile_size_for(cloud.vertices, settings, tile_points=n // share)
        grid = T.tile_grid(cloud.vertices, size)
        assert T._fullest_tile(cloud.vertices, grid) <= 1.05 * n // share
        assert T._fullest_tile(cloud.vertices, T.tile_grid(cloud.vertices, size / 0.8)) > 0.95 * n // share
    assert T.tile_size_for(cloud.vertices, Reconstruction(tiles="off"), tile_points=10) is None
    assert T.tile_size_for(cloud.vertices, Reconstruction(tiles=0.5)) == 0.5
    assert T.tile_size_for(cloud.vertices, Reconstruction(tiles=5)) is None   # one tile: the cloud whole


@pytest.mark.parametrize("value", ["big", 0, -2.5, True])
def test_a_bad_tiles_value_is_a_one_line_error_naming_the_field(tmp_path, value):
    with pytest.raises(ConfigError) as caught:
        project_from_dict({"object": {"title": "t", "identifier": "t", "licence": "CC0-1.0"},
                           "inputs": [{"path": "scan.ply"}], "reconstruct": {"tiles": value}},
                          source=tmp_path / "publisher.toml")
    message = str(caught.value)
    assert "\n" not in message
    assert re.match(re.escape(f"{tmp_path / 'publisher.toml'}: reconstruct.tiles: "), message), message
    assert '"auto" or "off"' in message


def test_build_passes_the_scheduler_down_to_the_tiles(tmp_path, small_column_ply, monkeypatch):
    """``publisher build --scheduler`` reaches the tiled reconstruction: an address where nothing
    answers is the one-line error of ``build-all``'s scheduler, exit code 2."""
    from tests.conftest import cli, write_project

    monkeypatch.setattr("publisher.batch.CONNECT_TIMEOUT", "1s")
    project = write_project(tmp_path / "p", small_column_ply, depth=7, extra="tiles = 1.0")
    result = cli("build", project, "-o", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:9")
    assert result.code == 2, result.err
    assert "--scheduler: cannot reach the Dask scheduler" in result.err and "Traceback" not in result.err
    assert not (tmp_path / "out").exists()


def test_each_tile_done_is_a_progress_step():
    """The plan's index counts the tiles; the build's reconstruct stage has that many steps, one as each
    tile is done (the terminal's bar, the JSON display's step events)."""
    from publisher.stages.reconstruct import index_cloud

    cloud = fluted_column(20_000)
    settings = Reconstruction(depth=7, threads=1, tiles=1.2)
    index = index_cloud(cloud, settings)
    steps = []
    _, report = reconstruct(cloud, settings, index, progress=lambda: steps.append(1))
    assert index.tile_size == 1.2 and index.tiles == report.tiles == len(steps) >= 3
    assert index_cloud(cloud, Reconstruction(depth=7)).tiles == 0   # 20,000 points: whole


def test_two_runs_reaching_for_one_stretch_share_it_without_a_third_face():
    """Two border chains of one tile near the same chain of its neighbour (a hole of the tile by the
    plane splits its border): every edge of the neighbour's chain joins one strip, so no edge of the
    stitched surface has three faces."""
    b = np.arange(21)[::-1]                          # the neighbour's chain runs the other way
    a1, a2 = 21 + np.arange(13), 34 + np.arange(13)  # x 0..12 and 8..20
    positions = np.concatenate([np.column_stack([np.arange(21.0), np.zeros(21), np.zeros(21)]),
                                np.column_stack([np.arange(13.0), np.full(13, 0.2), np.zeros(13)]),
                                np.column_stack([8 + np.arange(13.0), np.full(13, 0.4), np.zeros(13)])])
    strips = np.array(T._zip([(a1, False), (a2, False)], [(b, False)], positions, tolerance=0.5))
    edges = np.sort(np.concatenate([strips[:, [0, 1]], strips[:, [1, 2]], strips[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    on_b = np.all(unique < 21, axis=1)
    assert on_b.sum() == 20 and counts[on_b].max() == 1  # each of b's 20 edges in exactly one strip
    chain_a = np.all(unique >= 21, axis=1) & (np.abs(unique[:, 0] - unique[:, 1]) == 1)
    assert counts[chain_a].max() == 1  # and each edge of a1 and a2 too
