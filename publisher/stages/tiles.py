"""Reconstruction in overlapping spatial tiles: each tile an independent task, the tiles stitched crack-free.

A cloud too large to reconstruct at once is cut by an axis-aligned grid over its bounding box into
tiles (:func:`tile_grid`). Each tile's task (:func:`reconstruct_tile`) receives the points of its core
box grown by a margin of ``tile_overlap`` Poisson cells, keeps one point per finest cell for Poisson
(as the whole cloud's subsample, :mod:`.subsample`), estimates their normals, runs screened Poisson
with the cell size the whole cloud would have at the chosen depth (the depth and MeshLab's cube scale
are chosen per tile so that the cube's side over 2^depth is the same), trims the invented surface with
the whole cloud's rule against every point of the tile and clips the surface exactly to its core box.
Poisson's own distortion near the end of a tile's points lies in the margin, which the clip discards.
The tasks are made one at a time as workers become free, so the parent never holds every tile's copy.

Stitching (:func:`stitch`): the clip leaves each tile's border on a tile plane as polylines lying
exactly in that plane; two neighbouring tiles' polylines are two reconstructions of the same curve, a
fraction of a cell apart. Each run of one tile's chain whose vertices are nearest to one chain of the
neighbour is paired with that chain's stretch between the vertices nearest the run's ends, and the thin
strip between them is filled by a ladder of triangles (at each step the shorter of the two candidate
rungs, oriented as both tiles' faces; where MeshLab's normal propagation oriented a piece of one tile
the other way, the strip is closed all the same). An edge of a chain joins one strip only, so no edge
of the stitched surface has three faces. Where four tiles meet along a grid line, each tile's
border ends in a vertex on that line; those vertices (within the pairing tolerance) are welded into one,
which closes the last gap. The refinement onto the cloud (:mod:`.refine`) then moves the vertices on
either side of a seam onto the same local fits. Borders of the scan itself stay borders.

Tasks take and return plain arrays (frozen dataclasses), so they run in a local process pool or on a
Dask distributed cluster (``scheduler``, connected by :func:`publisher.batch.dask_client`); tiles are
sorted by their grid index before stitching, so the surface does not depend on the order tasks finish,
on the number of workers or on Poisson's threads.
"""

from __future__ import annotations

import math
import multiprocessing
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, as_completed, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..config import ReconstructionSettings as Reconstruction
from ..errors import StageError
from ..meshlab import canonical_order, snap_positions, vertex_normals
from ..model import Mesh
from ..segmentation.borders import weld
from .subsample import CELLS_PER_LEAF, POISSON_SCALE, even_subsample

__all__ = ["TILE_POINTS", "POISSON_SCALE", "tile_size_for", "fullest_tile_points", "Grid", "tile_grid", "TileTask",
           "TileSurface", "tile_order", "tile_tasks", "reconstruct_tile", "clip_to_box", "run_tasks", "stitch",
           "Tiling", "tiled_surface", "seam_boundary_edges"]

TILE_POINTS = 5_000_000
"""With ``tiles = "auto"``, clouds of more points than this are tiled, into tiles of about this many
points each (two workers' tiles then fit where one whole cloud of twice this size would not: Poisson's
memory grows with the octree the points span)."""

SEAM_TOLERANCE = 3.0
"""Poisson cells within which two tiles' border chains are taken for the same curve (and their ends on
a grid line welded)."""


def tile_size_for(points: np.ndarray, settings: Reconstruction, tile_points: int | None = None) -> float | None:
    """The tile edge length for the cloud ``points`` (n, 3) float64, or None to reconstruct it whole.

    "off": None; a number: that size; "auto": None up to ``tile_points`` (default :data:`TILE_POINTS`)
    points, else the largest size (a step of 0.8 at a time from the largest side) whose fullest tile
    holds at most that many points, counted on an even sample of the cloud: a facade's points spread
    over two axes, a column's along one. None as well when one tile would hold the whole cloud."""
    tiles = settings.tiles
    tile_points = TILE_POINTS if tile_points is None else tile_points
    extent = float(np.ptp(points, axis=0).max()) if len(points) else 0.0
    if tiles == "off" or extent <= 0:
        return None
    if tiles != "auto":
        size = float(tiles)
        return size if size < extent else None
    if len(points) <= tile_points:
        return None
    box = points.min(axis=0), points.max(axis=0)
    size = extent
    while True:
        size *= 0.8
        if fullest_tile_points(points, size, box=box) <= tile_points:
            return size


def fullest_tile_points(points: np.ndarray, size: float, sample: int = 200_000,
                        box: tuple[np.ndarray, np.ndarray] | None = None) -> int:
    """About how many of ``points`` (n, 3) the fullest tile's core holds in tiles of ``size`` (counted
    on an even sample of about ``sample`` points; ``box`` the points' (min, max) when known)."""
    step = max(1, len(points) // sample)
    lo, hi = box if box is not None else (points.min(axis=0), points.max(axis=0))
    return _fullest_tile(points[::step], _grid_of_box(lo, hi, size)) * step


def _fullest_tile(points: np.ndarray, grid: Grid) -> int:
    """The most of ``points`` (n, 3) in one tile's core of ``grid``."""
    cells = [np.clip(np.searchsorted(b[1:-1], points[:, a], side="right"), 0, len(b) - 2)
             for a, b in enumerate(grid.bounds)]
    counts = grid.counts
    _, per_tile = np.unique((cells[0] * counts[1] + cells[1]) * counts[2] + cells[2], return_counts=True)
    return int(per_tile.max())


@dataclass(frozen=True)
class Grid:
    """The tiles' grid: ``bounds[a]`` the (counts[a] + 1,) float64 plane positions along axis a, from
    the bounding box's minimum to its maximum; tile (i, j, k) has the core box between planes i and
    i + 1 along x, and so on, open to infinity at the outer sides."""

    bounds: tuple[np.ndarray, np.ndarray, np.ndarray]

    @property
    def counts(self) -> tuple[int, int, int]:
        return tuple(len(b) - 1 for b in self.bounds)

    def core(self, index: tuple[int, int, int]) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi), each (3,) float64, of tile ``index``'s core box (-inf / inf at the outer sides)."""
        lo = np.array([-np.inf if i == 0 else b[i] for b, i in zip(self.bounds, index)])
        hi = np.array([np.inf if i == len(b) - 2 else b[i + 1] for b, i in zip(self.bounds, index)])
        return lo, hi

    def interior_planes(self) -> list[tuple[int, float]]:
        """(axis, position) of every plane between two tiles."""
        return [(axis, float(v)) for axis, b in enumerate(self.bounds) for v in b[1:-1]]


def tile_grid(vertices: np.ndarray, size: float) -> Grid:
    """The grid of tiles no larger than ``size`` along any axis, evenly dividing the bounding box of
    ``vertices`` (n, 3) float64."""
    return _grid_of_box(vertices.min(axis=0), vertices.max(axis=0), size)


def _grid_of_box(lo: np.ndarray, hi: np.ndarray, size: float) -> Grid:
    counts = np.maximum(1, np.ceil((hi - lo) / size).astype(int))
    return Grid(tuple(np.linspace(lo[a], hi[a], counts[a] + 1) for a in range(3)))


@dataclass(frozen=True)
class TileTask:
    """One tile's independent reconstruction (plain values: it pickles).

    points : (n, 3) float64 the points of the core box grown by the margin; normals : (n, 3) float32 or
    None (estimated, oriented away from ``centre``, the whole cloud's centroid); trim : (spacing,
    factor, cap) of the whole cloud's trim rule (the thresholds are computed in the task from the tile's
    points), or None (no trim); sample_cell : Poisson is given one point per cube of this edge (the
    whole cloud's finest cells, :func:`.subsample.even_subsample`; 0: every point), the trim every
    point; core_lo / core_hi : (3,) float64 the core box; depth / scale : screened Poisson's octree
    depth and cube scale for this tile; the rest as in :class:`~publisher.config.ReconstructionSettings`.
    """

    index: tuple[int, int, int]
    points: np.ndarray
    normals: np.ndarray | None
    trim: tuple[float, float, float] | None
    sample_cell: float
    core_lo: np.ndarray
    core_hi: np.ndarray
    centre: np.ndarray
    depth: int
    scale: float
    full_depth: int
    samples_per_node: float
    point_weight: float
    normal_neighbours: int
    normal_smoothing: int
    threads: int


@dataclass(frozen=True)
class TileSurface:
    """A tile's trimmed surface clipped to its core: vertices (v, 3) float64, faces (f, 3) int32;
    ``poisson_faces`` the faces of its untrimmed Poisson surface whose centroid is in the core;
    ``poisson_points`` the points its Poisson was given."""

    index: tuple[int, int, int]
    vertices: np.ndarray
    faces: np.ndarray
    poisson_faces: int
    poisson_points: int = 0


def _tile_depth(cell: float, extent: float) -> tuple[int, float]:
    """(depth, scale) whose cube side over 2^depth is ``cell`` for points ``extent`` across: the
    shallowest depth with a scale of at least :data:`POISSON_SCALE`."""
    depth = max(1, math.ceil(math.log2(POISSON_SCALE * extent / cell)))
    return depth, cell * 2 ** depth / extent


def _full_depth(settings: Reconstruction, depth: int, tile_depth: int) -> int:
    """The tile's complete octree depth whose cells are the whole cloud's complete cells (at least 2)."""
    whole = min(settings.full_depth, depth)
    return max(2, min(tile_depth, whole - (depth - tile_depth)))


def _inside(points: np.ndarray, grid: Grid, index: tuple[int, int, int], margin: float) -> np.ndarray:
    """(n,) bool the ``points`` (n, 3) in tile ``index``'s core grown by ``margin``."""
    lo, hi = grid.core(index)
    return np.all((points >= lo - margin) & (points <= hi + margin), axis=1)


def tile_order(points: np.ndarray, grid: Grid, settings: Reconstruction, depth: int) -> list[tuple[int, int, int]]:
    """The tiles of ``grid`` that hold at least ``settings.min_points`` of ``points`` (n, 3) with their
    overlap (the tasks a tiled reconstruction at ``depth`` runs), the fullest first, then in grid order."""
    margin = settings.tile_overlap * POISSON_SCALE * float(np.ptp(points, axis=0).max()) / 2 ** depth
    counts = {index: int(np.count_nonzero(_inside(points, grid, index, margin))) for index in np.ndindex(*grid.counts)}
    return sorted((tuple(int(i) for i in index) for index, n in counts.items() if n >= settings.min_points),
                  key=lambda index: (-counts[index], index))


def tile_tasks(cloud: Mesh, grid: Grid, settings: Reconstruction, depth: int,
               trim: tuple[float, float, float] | None, keep_normals: bool, threads: int) -> Iterator[TileTask]:
    """The tasks of the tiles that hold at least ``settings.min_points`` points, the largest first (then
    in grid order), each made only when it is asked for: a task holds a copy of its points, and only
    the tasks being worked on need to be in memory.

    depth : the whole cloud's depth, which sets the cell size (and the Poisson subsample's cubes);
    trim : the whole cloud's trim rule (:attr:`.reconstruct._Thresholds.rule`), or None;
    keep_normals : pass the cloud's normals on."""
    points = cloud.vertices
    extent = float(np.ptp(points, axis=0).max())
    cell = POISSON_SCALE * extent / 2 ** depth
    centre = points.mean(axis=0)
    for index in tile_order(points, grid, settings, depth):
        chosen = _inside(points, grid, index, settings.tile_overlap * cell)
        mine = points[chosen]
        lo, hi = grid.core(index)
        tile_depth, scale = _tile_depth(cell, float(np.ptp(mine, axis=0).max()))
        yield TileTask(
            index=tuple(int(i) for i in index), points=mine,
            normals=cloud.normals[chosen] if keep_normals else None, trim=trim,
            sample_cell=cell / CELLS_PER_LEAF, core_lo=lo, core_hi=hi, centre=centre,
            depth=tile_depth, scale=scale, full_depth=_full_depth(settings, depth, tile_depth),
            samples_per_node=settings.samples_per_node, point_weight=settings.point_weight,
            normal_neighbours=settings.normal_neighbours, normal_smoothing=settings.normal_smoothing,
            threads=threads)


def _clip(vertices: np.ndarray, faces: np.ndarray, axis: int, value: float,
          keep_above: bool) -> tuple[np.ndarray, np.ndarray]:
    """The part of the surface on one side of the plane ``x[axis] = value``; faces across it are cut,
    the new vertices (one per cut edge, shared by both its faces) lying exactly on the plane."""
    s = vertices[:, axis] - value
    if not keep_above:
        s = -s
    inside = s > 0
    corner_in = inside[faces]
    count = corner_in.sum(axis=1)
    whole = faces[count == 3]
    if not (count % 3).any():
        return vertices, whole
    # rotate each cut face so that its odd corner (the one inside of 1, the one outside of 2) comes first
    cut = faces[(count == 1) | (count == 2)]
    cut_in = inside[cut]
    odd = np.where(cut_in.sum(axis=1) == 1, np.argmax(cut_in, axis=1), np.argmin(cut_in, axis=1))
    cut = np.take_along_axis(cut, (odd[:, None] + np.arange(3)) % 3, axis=1)
    # the two cut edges of each face: (first, second) and (third, first); one new vertex per edge
    edges = np.sort(np.concatenate([cut[:, [0, 1]], cut[:, [2, 0]]]), axis=1)
    unique, inverse = np.unique(edges, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    u, v = unique[:, 0], unique[:, 1]
    t = (s[u] / (s[u] - s[v]))[:, None]
    points = vertices[u] + t * (vertices[v] - vertices[u])
    points[:, axis] = value
    new = len(vertices) + inverse
    p01, p20 = new[:len(cut)], new[len(cut):]
    one_in = inside[cut[:, 0]]
    a, b, c = cut[:, 0], cut[:, 1], cut[:, 2]
    single = np.stack([a, p01, p20], axis=1)[one_in]                # the inside corner and its two cuts
    quad = ~one_in                                                   # the outside corner cut off
    pair = np.concatenate([np.stack([p01, b, c], axis=1)[quad], np.stack([p01, c, p20], axis=1)[quad]])
    return np.concatenate([vertices, points]), np.concatenate([whole, single, pair]).astype(np.int32)


def clip_to_box(vertices: np.ndarray, faces: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray,
                                                                                                 np.ndarray]:
    """(vertices (v, 3) float64, faces (f, 3) int32) of the surface cut to the box [lo, hi] (infinite
    sides are not cut); unused vertices dropped."""
    for axis in range(3):
        if np.isfinite(lo[axis]):
            vertices, faces = _clip(vertices, faces, axis, float(lo[axis]), keep_above=True)
        if np.isfinite(hi[axis]):
            vertices, faces = _clip(vertices, faces, axis, float(hi[axis]), keep_above=False)
    used = np.zeros(len(vertices), bool)
    used[faces.ravel()] = True
    remap = np.cumsum(used) - 1
    return vertices[used], remap[faces].astype(np.int32)


def _empty(index) -> TileSurface:
    return TileSurface(index, np.zeros((0, 3)), np.zeros((0, 3), np.int32), 0)


def _poisson_share(task: TileTask) -> np.ndarray | None:
    """(k,) int64 indices of the task's points its Poisson is given, or None for every point (as
    :func:`.subsample.poisson_sample` decides for a whole cloud)."""
    if not task.sample_cell:
        return None
    keep = even_subsample(task.points, task.sample_cell)
    return None if len(keep) >= 0.95 * len(task.points) else keep


def reconstruct_tile(task: TileTask) -> TileSurface:
    """One tile: the Poisson subsample, its normals (unless given), screened Poisson, the trim against
    every point of the tile, the clip to the core box. A tile whose points make no surface, or whose
    surface the trim removes whole, gives an empty one."""
    from .reconstruct import _oriented_normals, _poisson_arrays, _surface, _Thresholds, trim

    share = _poisson_share(task)
    given = task.points if share is None else task.points[share]
    normals = task.normals if share is None or task.normals is None else task.normals[share]
    if normals is None:
        normals = _oriented_normals(given, task.normal_neighbours, task.normal_smoothing, centre=task.centre)
    vertices, faces = _poisson_arrays(given, normals, task.depth, task.full_depth, task.samples_per_node,
                                      task.point_weight, task.threads, task.scale)
    count = len(given)
    del given, normals
    try:
        surface = _surface(vertices, faces)
    except StageError:
        return _empty(task.index)
    centroid = surface.vertices[surface.faces].mean(axis=1)
    poisson_faces = int(np.count_nonzero(np.all((centroid >= task.core_lo) & (centroid < task.core_hi), axis=1)))
    if task.trim is not None:
        tree = cKDTree(task.points, copy_data=False)
        try:
            surface = trim(surface, tree, _Thresholds(task.points, tree, *task.trim), 0.0)
        except StageError:
            return _empty(task.index)
    vertices, faces = clip_to_box(surface.vertices, surface.faces, task.core_lo, task.core_hi)
    return TileSurface(task.index, vertices, faces, poisson_faces, count)


def _kill_workers(pool: ProcessPoolExecutor) -> None:
    """Interrupted: end the pool's processes now (a running Poisson does not return for minutes)."""
    if hasattr(pool, "kill_workers"):  # Python 3.14
        pool.kill_workers()
        return
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        process.kill()


def _on_pool(tasks: Iterable[TileTask], workers: int, progress: Callable[[], None]) -> list[TileSurface]:
    """The tasks in a pool of ``workers`` fresh interpreters (spawned: no inherited OpenMP state), at
    most ``workers`` of them made and submitted at a time."""
    workers = max(1, workers)
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))
    results: list[TileSurface] = []
    try:
        pending: set = set()
        for task in tasks:
            if len(pending) >= workers:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                results += _counted((future.result() for future in done), progress)
            pending.add(pool.submit(reconstruct_tile, task))
            del task
        return results + _counted((future.result() for future in as_completed(pending)), progress)
    except BrokenProcessPool:
        raise StageError("a tile's process ended without a result (out of memory?)",
                         where="reconstruct.tiles") from None
    except BaseException:
        _kill_workers(pool)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _on_dask(tasks: Iterable[TileTask], scheduler: str, progress: Callable[[], None]) -> list[TileSurface]:
    """The tasks on a Dask distributed cluster: each tile's data scattered to a worker, one task each,
    as many at a time as the cluster has threads."""
    from ..batch import dask_client

    client = dask_client(scheduler)
    futures, results = [], []
    try:
        window = max(1, sum(client.nthreads().values()))
        pending: set = set()
        stamp = time.time_ns()
        for task in tasks:
            while len(pending) >= window:  # the client is not the default one: look, in short polls
                done = {future for future in pending if future.done()}
                results += _counted(client.gather(list(done)), progress)
                pending -= done
                if len(pending) >= window:
                    time.sleep(DASK_POLL_SECONDS)
            [data] = client.scatter([task], hash=False)
            key = "publisher-tile-{}-{}-{}-{}".format(*task.index, stamp)
            future = client.submit(reconstruct_tile, data, key=key, pure=False)
            futures.append(future)
            pending.add(future)
            del task, data
        return results + _counted(client.gather(list(pending)), progress)
    except BaseException:
        client.cancel(futures)
        raise
    finally:
        client.close()


DASK_POLL_SECONDS = 0.2
"""How often the Dask loop looks for a finished tile while the cluster's threads are all busy."""


def _counted(results: Iterable[TileSurface], progress: Callable[[], None]) -> list[TileSurface]:
    """``results`` as a list, a progress step as each one arrives."""
    out = []
    for result in results:
        out.append(result)
        progress()
    return out


def run_tasks(tasks: Iterable[TileTask], workers: int, scheduler: str | None = None,
              progress: Callable[[], None] | None = None) -> list[TileSurface]:
    """Every task's result (in the order they finish): on the Dask cluster at ``scheduler``, else in a
    local pool of ``workers`` processes; the tasks are made as workers become free; ``progress`` is
    called as each one finishes."""
    progress = progress or (lambda: None)
    if scheduler:
        return _on_dask(tasks, scheduler, progress)
    return _on_pool(tasks, workers, progress)


def _boundary_edges(faces: np.ndarray) -> np.ndarray:
    """(k, 2) the directed edges (as the faces run) used by exactly one face."""
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]).astype(np.int64)
    undirected = np.sort(directed, axis=1)
    _, inverse, counts = np.unique(undirected, axis=0, return_inverse=True, return_counts=True)
    return directed[counts[inverse.ravel()] == 1]


def _chains(edges: np.ndarray) -> list[tuple[np.ndarray, bool]]:
    """(vertex indices in the edges' direction, closed) of the chains the directed edges (k, 2) make.
    A walk along a border: sequential by nature, and only as long as the border."""
    following = dict(zip(edges[:, 0].tolist(), edges[:, 1].tolist()))
    arriving = set(edges[:, 1].tolist())
    seen: set[int] = set()
    chains = []
    starts = sorted(u for u in following if u not in arriving)
    for start in starts + sorted(following):
        if start in seen:
            continue
        chain = [start]
        seen.add(start)
        nxt = following.get(start)
        while nxt is not None and nxt not in seen:
            chain.append(nxt)
            seen.add(nxt)
            nxt = following.get(nxt)
        chains.append((np.array(chain), nxt == start and len(chain) > 2))
    return chains


def _ladder(a: np.ndarray, b: np.ndarray, positions: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangles filling the strip between chain ``a`` and chain ``b`` (running the same way), from
    rung (a[0], b[0]) to rung (a[-1], b[-1]): each step takes the shorter new rung. Oriented so that
    an edge a[i] -> a[i+1] of ``a``'s faces is used backwards, as is b[j + 1] -> b[j] of ``b``'s."""
    pa, pb = positions[a], positions[b]
    i = j = 0
    out = []
    while i < len(a) - 1 or j < len(b) - 1:
        if j == len(b) - 1 or (i < len(a) - 1 and np.sum((pa[i + 1] - pb[j]) ** 2) <= np.sum((pa[i] - pb[j + 1]) ** 2)):
            out.append((a[i + 1], a[i], b[j]))
            i += 1
        else:
            out.append((b[j], b[j + 1], a[i]))
            j += 1
    return out


def _runs(labels: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of each run of equal, non-negative ``labels`` (k,) of at least two."""
    change = np.flatnonzero(np.diff(labels)) + 1
    bounds = np.concatenate([[0], change, [len(labels)]])
    return [(int(a), int(b) - 1) for a, b in zip(bounds[:-1], bounds[1:]) if labels[a] >= 0 and b - a >= 2]


def _reach(chain: np.ndarray, at: int, step: int, point: np.ndarray, positions: np.ndarray,
           tolerance: float) -> int:
    """The farthest index from ``at`` in direction ``step`` up to which ``chain``'s vertices all lie
    within ``tolerance`` of ``point``."""
    while 0 <= at + step < len(chain) and np.sum((positions[chain[at + step]] - point) ** 2) <= tolerance ** 2:
        at += step
    return at


def _zip(a_chains, b_chains, positions: np.ndarray, tolerance: float) -> list[tuple[int, int, int]]:
    """The strips between the chains of one tile and its neighbour's on their common plane.

    Each vertex of an ``a`` chain is labelled by the ``b`` chain of its nearest ``b`` vertex (none
    beyond ``tolerance``); each run of one label is laddered to the stretch of that chain between the
    vertices nearest the run's ends (the neighbour's border runs the other way). An edge of a ``b``
    chain joins one strip only (where two runs reach for the same stretch, the later one takes what is
    left of it), so no edge of the stitched surface has more than two faces. Where the tiles' borders
    leave the plane at different places (a border of the scan crossing it), the runs end and the
    borders stay open."""
    if not a_chains or not b_chains:
        return []
    b_vertices = np.concatenate([chain for chain, _ in b_chains])
    b_id = np.repeat(np.arange(len(b_chains)), [len(chain) for chain, _ in b_chains])
    b_at = np.concatenate([np.arange(len(chain)) for chain, _ in b_chains])
    taken = [np.zeros(len(chain), bool) for chain, _ in b_chains]  # edge k: chain[k] -> chain[k + 1]
    tree = cKDTree(positions[b_vertices])
    out = []
    for a, a_closed in a_chains:
        d, k = tree.query(positions[a])
        labels = np.where(d <= tolerance, b_id[k], -1)
        at = b_at[k]
        if (a_closed and (labels == labels[0]).all() and labels[0] >= 0 and b_chains[labels[0]][1]
                and not taken[labels[0]].any()):
            b = b_chains[labels[0]][0][::-1]
            b = np.roll(b, -int(np.argmin(np.sum((positions[b] - positions[a[0]]) ** 2, axis=1))))
            taken[labels[0]][:] = True
            out += _ladder(np.append(a, a[0]), np.append(b, b[0]), positions)
            continue
        if a_closed:  # start the loop where its label changes, then treat it as open
            change = np.flatnonzero(labels != np.roll(labels, 1))
            shift = int(change[0]) if len(change) else 0
            a, labels, at = np.roll(a, -shift), np.roll(labels, -shift), np.roll(at, -shift)
        for first, last in _runs(labels):
            b, b_closed = b_chains[labels[first]]
            i, j = at[first], at[last]      # b runs backwards: i is at or after j
            if i >= j and not b_closed:    # where a's border leaves the plane, the rest of b's if near
                if first == 0 and not a_closed:
                    i = _reach(b, i, +1, positions[a[0]], positions, tolerance)
                if last == len(a) - 1 and not a_closed:
                    j = _reach(b, j, -1, positions[a[-1]], positions, tolerance)
            if i >= j:
                stretch = np.arange(j, i + 1)[::-1]
            elif b_closed:
                stretch = np.concatenate([np.arange(j, len(b)), np.arange(i + 1)])[::-1]
            else:  # b runs the same way: its normals were oriented the other way there; closed all the same
                stretch = np.arange(i, j + 1)
            stretch = _untaken(stretch, taken[labels[first]])
            out += _ladder(a[first:last + 1], b[stretch], positions)
    return out


def _untaken(stretch: np.ndarray, taken: np.ndarray) -> np.ndarray:
    """The longest part of ``stretch`` (k,) consecutive positions along a chain of ``len(taken)``
    vertices whose edges no strip has yet taken (``taken`` (n,) bool by edge, updated); one vertex, its
    middle, when every edge is taken: a run of the other chain is then fanned to it."""
    if len(stretch) < 2:
        return stretch
    p, q = stretch[:-1], stretch[1:]
    edge = np.where(q == p + 1, p, np.where(p == q + 1, q, len(taken) - 1))  # the last: a closed chain's wrap
    free = ~taken[edge]
    if not free.any():
        return stretch[len(stretch) // 2:len(stretch) // 2 + 1]
    runs = _runs(np.where(free, 1, -1))  # runs of two or more free edges
    if runs:
        start, end = max(runs, key=lambda r: r[1] - r[0])
    else:
        start = end = int(np.flatnonzero(free)[0])
    taken[edge[start:end + 1]] = True
    return stretch[start:end + 2]


def _weld_grid_lines(vertices: np.ndarray, on_line: np.ndarray, tolerance: float) -> np.ndarray:
    """``vertices`` with the vertices ``on_line`` (indices of border ends on a grid line, where four
    tiles meet) that lie within ``tolerance`` of each other moved to their mean position."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    if len(on_line) < 2:
        return vertices
    pairs = cKDTree(vertices[on_line]).query_pairs(tolerance, output_type="ndarray")
    if not len(pairs):
        return vertices
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(on_line),) * 2)
    _, group = connected_components(graph, directed=False)
    sums = np.zeros((group.max() + 1, 3))
    np.add.at(sums, group, vertices[on_line])
    vertices = vertices.copy()
    vertices[on_line] = (sums / np.bincount(group)[:, None])[group]
    return vertices


def stitch(tiles: list[TileSurface], grid: Grid, tolerance: float) -> Mesh:
    """One surface from the tiles' clipped surfaces (in any order): strips zipped across every plane
    between two tiles, border ends on grid lines welded, coincident vertices merged, degenerate and
    repeated faces dropped, in the canonical order (:func:`publisher.meshlab.canonical_order`)."""
    tiles = sorted((t for t in tiles if len(t.faces)), key=lambda t: t.index)
    if not tiles:
        raise StageError("no tile produced a surface", where="reconstruct.tiles")
    offsets = np.cumsum([0] + [len(t.vertices) for t in tiles])
    vertices = np.concatenate([t.vertices for t in tiles])
    faces = [t.faces + offset for t, offset in zip(tiles, offsets)]
    border = {t.index: _boundary_edges(f) for t, f in zip(tiles, faces)}
    strips, ends = [], []
    for tile, offset in zip(tiles, offsets):
        lo, hi = grid.core(tile.index)
        edges = border[tile.index]
        on_planes = np.zeros(len(tile.vertices), np.int8)
        for axis in range(3):
            for value in (lo[axis], hi[axis]):
                if np.isfinite(value):
                    on_planes[tile.vertices[:, axis] == value] += 1
        ends.append(offset + np.flatnonzero(on_planes >= 2))
        for axis in range(3):
            neighbour = tuple(i + (a == axis) for a, i in enumerate(tile.index))
            if neighbour not in border:
                continue
            value = hi[axis]
            mine = edges[np.all(vertices[edges, axis] == value, axis=1)]
            theirs = border[neighbour][np.all(vertices[border[neighbour], axis] == value, axis=1)]
            strips += _zip(_chains(mine), _chains(theirs), vertices, tolerance)
    faces = np.concatenate(faces + ([np.array(strips, np.int32)] if strips else []))
    vertices = _weld_grid_lines(vertices, np.unique(np.concatenate(ends)), tolerance)
    mesh = weld(Mesh(vertices=vertices, faces=faces))
    _, first = np.unique(np.sort(mesh.faces, axis=1), axis=0, return_index=True)
    mesh = Mesh(vertices=mesh.vertices, faces=mesh.faces[np.sort(first)])
    mesh = canonical_order(snap_positions(mesh))
    return mesh.with_(normals=vertex_normals(mesh.vertices, mesh.faces))


@dataclass(frozen=True)
class Tiling:
    """What the tiled reconstruction did: ``tiles`` reconstructed (non-empty tasks), ``size`` the
    requested edge length, ``poisson_faces`` the untrimmed faces of all cores, ``poisson_points`` the
    points the tiles' Poisson calls were given together (the overlaps in each), ``reason`` in words."""

    tiles: int
    size: float
    poisson_faces: int
    poisson_points: int
    reason: str


def tiled_surface(cloud: Mesh, settings: Reconstruction, depth: int, size: float,
                  trim: tuple[float, float, float] | None,
                  estimate_normals: bool, *, scheduler: str | None = None,
                  workers: int | None = None, progress: Callable[[], None] | None = None) -> tuple[Mesh, Tiling]:
    """The stitched, trimmed (``trim``, the rule, not None) surface of ``cloud`` in tiles of ``size``.

    Each tile's Poisson is given one point per finest cell of ``depth`` (as the whole cloud's would be);
    normals are estimated in each tile when ``estimate_normals``, else the cloud's are used. The tasks
    run on the Dask cluster at ``scheduler`` when given (one thread each: a worker runs as many
    tiles at once as it has threads), else in ``workers`` processes (default: ``settings.threads``), each
    Poisson with its share of the threads; ``progress`` is called as each tile is done. Small pieces are
    removed after stitching, as in the whole reconstruction (``min_component_fraction`` of all the faces)."""
    from .reconstruct import _compact, _largest_components

    grid = tile_grid(cloud.vertices, size)
    workers = workers or settings.threads
    threads = 1 if scheduler else max(1, settings.threads // workers)
    tasks = tile_tasks(cloud, grid, settings, depth, trim, not estimate_normals, threads)
    results = run_tasks(tasks, workers, scheduler, progress)
    cell = POISSON_SCALE * float(np.ptp(cloud.vertices, axis=0).max()) / 2 ** depth
    surface = stitch(results, grid, SEAM_TOLERANCE * cell)
    if trim is not None and settings.min_component_fraction > 0:
        keep = _largest_components(surface.faces, surface.n_vertices,
                                   max(1, int(settings.min_component_fraction * surface.n_faces)))
        surface = _compact(surface, surface.faces[keep])
        surface = surface.with_(normals=vertex_normals(surface.vertices, surface.faces))
    given = sum(r.poisson_points for r in results)
    reason = (f"{given:,} points given to Poisson in {len(results)} tiles (the overlaps in each), one per "
              f"{cell / CELLS_PER_LEAF:.3g} cell (depth {depth}'s finest cells) where the cloud is denser")
    return surface, Tiling(len(results), size, sum(r.poisson_faces for r in results), given, reason)


def seam_boundary_edges(mesh: Mesh, grid: Grid, distance: float) -> int:
    """Boundary edges of ``mesh`` with both ends within ``distance`` of one plane between tiles."""
    edges = np.sort(np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]], mesh.faces[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    boundary = unique[counts == 1]
    near = np.zeros(len(boundary), bool)
    for axis, value in grid.interior_planes():
        near |= np.all(np.abs(mesh.vertices[boundary, axis] - value) <= distance, axis=1)
    return int(np.count_nonzero(near))
