"""Point cloud to coloured surface: normals and screened Poisson on the points the depth can use, then
refinement, trimming and colour from every point through one spatial index.

Screened Poisson closes every surface it reconstructs: where the scan has no points (the foot of a
column standing on the ground, the far side of a facade) it invents a smooth lid. :func:`trim` removes
the faces that lie farther than a few point spacings from every input point, then the small islands
that trimming leaves behind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymeshlab
from scipy.spatial import cKDTree

from ..child import run_in_child
from ..config import ReconstructionSettings as Reconstruction
from ..errors import InputError, StageError
from ..meshlab import canonical_order, from_pymeshlab, meshset, snap_positions, vertex_normals
from ..model import Mesh
from ..segmentation.borders import weld
from .refine import refine_onto_cloud
from .subsample import PoissonSample, even_subsample, leaf_size, poisson_sample
from .tiles import tile_grid, tile_order, tile_size_for, tiled_surface

__all__ = ["ReconstructionReport", "CloudIndex", "index_cloud", "reconstruct", "estimate_normals", "poisson", "trim",
           "nearest_colours", "ColourSource", "point_spacing", "local_spacing", "far_area_fraction",
           "ideal_depth", "depth_for_density", "trial_faces"]


DEPTH_OFFSET = 1.0
"""Octree levels between the depth whose cells match the point spacing and the depth whose trimmed
surface has about two faces per input point, as a closed surface through N well-spread samples has
(calibrated on generated and shared clouds: benchmarks/reconstruction.py --faces)."""

DEPTHS = (8, 14)
"""The depths :func:`depth_for_density` chooses from (the paper's comparison)."""


@dataclass(frozen=True)
class ReconstructionReport:
    """What reconstruction did, for the report.

    spacing : median nearest-neighbour distance of the input points
    trim_distance : median accepted distance from a vertex to its nearest point (it adapts to density)
    poisson_faces / trimmed_faces : face counts before and after trimming
    far_area_fraction : share of the final surface area farther than 2 % of the diagonal from every point
    refine_neighbours / refine_median_move : points per fit of the refinement onto the cloud (0: none) and
        the median length a vertex moved
    poisson_points / poisson_sample : the points screened Poisson was given (a spatially even subsample
        sized for the depth, :mod:`.subsample`) and why
    tiles / tile_size : tiles reconstructed apart and stitched, and their edge length (0: the cloud whole;
        :mod:`.tiles`); poisson_faces then counts each tile's faces in its core
    """

    points: int
    normals: str
    depth: int
    spacing: float
    trim_distance: float
    poisson_faces: int
    trimmed_faces: int
    far_area_fraction: float
    refine_neighbours: int = 0
    refine_median_move: float = 0.0
    poisson_points: int = 0
    poisson_sample: str = ""
    tiles: int = 0
    tile_size: float = 0.0


def point_spacing(points: np.ndarray, tree: cKDTree | None = None, sample: int = 20_000) -> float:
    """Median distance from a point to its nearest neighbour (on a deterministic sample).

    points : (n, 3) float64
    """
    tree = tree or cKDTree(points)
    step = max(1, len(points) // sample)
    d, _ = tree.query(points[::step], k=2)
    return float(np.median(d[:, 1]))


def ideal_depth(extent: float, spacing: float) -> float:
    """The fractional octree depth whose trimmed surface has about two faces per input point.

    extent : largest side of the bounding box; spacing : median nearest-neighbour distance. Poisson's
    cube is about the extent across and its cells halve with each level, so faces per point grow up to
    fourfold per level (less where the octree runs out of points: samples_per_node).
    """
    return math.log2(extent / spacing) - DEPTH_OFFSET


def depth_for_density(extent: float, spacing: float) -> int:
    """The depth in :data:`DEPTHS` nearest :func:`ideal_depth` (10 without a spacing)."""
    if spacing <= 0 or extent <= 0:
        return 10
    return int(min(DEPTHS[1], max(DEPTHS[0], round(ideal_depth(extent, spacing)))))


TRIAL_POINTS = 10_000
"""Points a trial of :func:`trial_faces` reconstructs (the subsample, or each neighbourhood)."""

TRIAL_CROPS = 4
"""Neighbourhoods :func:`trial_faces` reconstructs, around seeded random points of the cloud."""

TRIAL_CELLS = 40
"""The radius of each neighbourhood :func:`trial_faces` reconstructs, in the depth's finest cells (its
Poisson subsample then holds some 5,000 points whatever the cloud's density; the faces are counted within
half of it, away from the neighbourhood's own border)."""

CROPS_FROM = 1_000_000
"""Clouds of at least this many points are tried on neighbourhoods at their own cell size (four Poisson
calls of :data:`TRIAL_POINTS` points, seconds a build does not miss); smaller ones on one subsample at a
shallower depth (a second), where the depth's cells are far larger than the noise."""


def trial_faces(cloud: Mesh, settings: Reconstruction, depth: int, points: int = TRIAL_POINTS,
                crops: int = TRIAL_CROPS, tree: cKDTree | None = None, crops_from: int = CROPS_FROM) -> int:
    """Faces of the trimmed surface of ``cloud`` at ``depth``, from trial reconstructions.

    A cloud of at most ``points`` points is reconstructed whole. One of fewer than ``crops_from``: a
    seeded random subsample of about ``points`` points at a shallower depth (each level fewer is matched
    by a quarter of the points), its faces multiplied by four per level. A larger one: ``crops``
    neighbourhoods of :data:`TRIAL_CELLS` finest cells' radius (around seeded random points; ``tree``
    the cloud's k-d tree, built when not given) are reconstructed as a tile would be (the same Poisson
    subsample, cell size and trim rule), and the faces per point of their inner halves (by radius, away
    from the neighbourhoods' own borders) times the cloud's points is the estimate. At the cell size
    itself, whatever makes faces (the scan's noise, its density, its crevices) is in the trial: a
    subsample at a shallower depth does not see noise near the cell size (5.5M faces estimated for the
    19M of a 20M-point column).
    """
    trial = settings.model_copy(update={"depth": depth, "min_points": 4, "refine_neighbours": 0, "tiles": "off",
                                        "full_depth": min(settings.full_depth, depth)})
    if cloud.n_vertices <= points:
        surface, _ = reconstruct(cloud.with_(colors=None), trial)
        return surface.n_faces
    if cloud.n_vertices < crops_from:
        return _subsample_trial(cloud, trial, depth, points)
    return _crop_trial(cloud, settings, depth, crops, tree)


def _subsample_trial(cloud: Mesh, trial: Reconstruction, depth: int, points: int) -> int:
    """:func:`trial_faces` on one subsample at a shallower depth."""
    levels = 0
    while cloud.n_vertices / 4 ** (levels + 1) >= points and depth - levels > 5:
        levels += 1
    rng = np.random.default_rng(0)
    keep = np.sort(rng.choice(cloud.n_vertices, cloud.n_vertices // 4 ** levels, replace=False))
    fewer = Mesh(cloud.vertices[keep], normals=None if cloud.normals is None else cloud.normals[keep])
    shallower = trial.model_copy(update={"depth": depth - levels, "full_depth": min(trial.full_depth, depth - levels)})
    surface, _ = reconstruct(fewer, shallower)
    return surface.n_faces * 4 ** levels


def _crop_trial(cloud: Mesh, settings: Reconstruction, depth: int, crops: int, tree: cKDTree | None) -> int:
    """:func:`trial_faces` on neighbourhoods at the cloud's own cell size."""
    from .tiles import _tile_depth

    vertices = cloud.vertices
    tree = tree or cKDTree(vertices, copy_data=False)
    extent = float(np.ptp(vertices, axis=0).max())
    cell = leaf_size(extent, depth)
    spacing = point_spacing(vertices, tree)
    centroid = vertices.mean(axis=0)
    rule = (spacing, settings.trim_spacing_factor, settings.trim_max_fraction * cloud.diagonal())
    estimate = _needs_normals(cloud, settings)
    faces = counted = 0
    for centre in np.random.default_rng(0).choice(cloud.n_vertices, crops, replace=False):
        near = np.sort(np.asarray(tree.query_ball_point(vertices[centre], TRIAL_CELLS * cell), np.int64))
        if len(near) < 4 * settings.min_points:
            continue
        crop = vertices[near]
        distance = np.linalg.norm(crop - vertices[centre], axis=1)
        core = TRIAL_CELLS * cell / 2
        keep = even_subsample(crop, cell)
        chosen = near if len(keep) >= 0.95 * len(crop) else near[keep]
        given = vertices[chosen]
        normals = (_oriented_normals(given, settings.normal_neighbours, settings.normal_smoothing, centre=centroid)
                   if estimate else cloud.normals[chosen])
        crop_depth, scale = _tile_depth(cell, float(np.ptp(crop, axis=0).max()))
        try:
            surface = _surface(*_poisson_arrays(given, normals, crop_depth, min(settings.full_depth, crop_depth),
                                                settings.samples_per_node, settings.point_weight, settings.threads,
                                                scale))
            crop_tree = cKDTree(crop, copy_data=False)
            if settings.trim:
                surface = trim(surface, crop_tree, _Thresholds(crop, crop_tree, *rule), 0.0)
        except StageError:
            continue
        inner = np.linalg.norm(surface.vertices[surface.faces].mean(axis=1) - vertices[centre], axis=1) < core
        faces += np.count_nonzero(inner)
        counted += np.count_nonzero(distance < core)
    if not counted:
        raise StageError("no trial neighbourhood made a surface (are the normals consistent?)", where="reconstruct")
    return int(round(faces / counted * cloud.n_vertices))


def _needs_normals(cloud: Mesh, settings: Reconstruction) -> bool:
    """Whether the cloud's normals are estimated (True) or kept (False); InputError when "keep" has none."""
    if cloud.normals is not None and settings.normals in ("auto", "keep"):
        return False
    if settings.normals == "keep":
        raise InputError("the cloud has no normals to keep", where="reconstruct.normals")
    return True


def _oriented_normals(vertices: np.ndarray, neighbours: int, smoothing: int,
                      centre: np.ndarray | None = None) -> np.ndarray:
    """(n, 3) float32 unit normals of the points (n, 3) float64: MeshLab's PCA estimate, oriented
    consistently by its propagation, the whole field flipped if most normals point towards the centroid
    (objects are scanned from outside), or towards ``centre`` (3,) when given (a tile: the whole cloud's)."""
    ms = meshset(Mesh(vertices=vertices))
    ms.compute_normal_for_point_clouds(k=neighbours, smoothiter=smoothing)
    normals = ms.current_mesh().vertex_normal_matrix()
    centre = vertices.mean(axis=0) if centre is None else centre
    outward = np.einsum("ij,ij->i", normals, vertices - centre)
    if np.count_nonzero(outward < 0) > len(outward) / 2:
        normals = -normals
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return np.divide(normals, length, out=np.zeros_like(normals), where=length > 0).astype(np.float32)


def estimate_normals(cloud: Mesh, settings: Reconstruction) -> tuple[Mesh, str]:
    """Normals for a cloud: kept from the input or estimated (:func:`_oriented_normals`).
    Returns the cloud with normals and "kept" or "estimated"."""
    if not _needs_normals(cloud, settings):
        return cloud, "kept"
    return cloud.with_(normals=_oriented_normals(cloud.vertices, settings.normal_neighbours,
                                                 settings.normal_smoothing)), "estimated"


ISOLATED_POINTS = 200_000
"""Clouds of at least this many points have their normals and Poisson surface computed in a child
process (:mod:`publisher.child`), so an interrupt stops the build at once; smaller ones take too short
a time to be worth the child's start."""


def _poisson_arrays(vertices: np.ndarray, normals: np.ndarray, depth: int, full_depth: int,
                    samples_per_node: float, point_weight: float, threads: int,
                    scale: float = 1.1) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (v, 3) float64, faces (f, 3) int32) of MeshLab's screened Poisson surface of the
    oriented points; ``scale`` the cube's side over the points' largest extent (MeshLab's default)."""
    ms = meshset(Mesh(vertices=vertices, normals=normals))
    try:
        ms.generate_surface_reconstruction_screened_poisson(
            depth=depth, fulldepth=full_depth, samplespernode=samples_per_node, pointweight=point_weight,
            scale=scale, preclean=True, threads=threads)
    except pymeshlab.PyMeshLabException as exc:
        raise StageError(f"screened Poisson failed: {exc}", where="reconstruct") from None
    surface = from_pymeshlab(ms.current_mesh(), colors=False, labels=False)
    return surface.vertices, surface.faces


def _normals_and_surface(vertices: np.ndarray, normals: np.ndarray | None, neighbours: int, smoothing: int,
                         poisson_args: tuple) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(normals, surface vertices, surface faces): the normals estimated when None, then Poisson."""
    if normals is None:
        normals = _oriented_normals(vertices, neighbours, smoothing)
    return (normals, *_poisson_arrays(vertices, normals, *poisson_args))


def _poisson_args(settings: Reconstruction, depth: int) -> tuple:
    return depth, min(settings.full_depth, depth), settings.samples_per_node, settings.point_weight, settings.threads


def _surface(vertices: np.ndarray, faces: np.ndarray) -> Mesh:
    """The Poisson surface made the same for any thread count: MeshLab's solver puts its vertices in an
    order that follows the scheduling, and a few positions differ in their last bits with the thread
    count, so positions are snapped to a fine grid, vertices the grid makes coincide (marching cubes puts
    some within 2^-20 of the size of each other) welded, vertices and faces put in a canonical order and
    the normals recomputed from the faces (:mod:`publisher.meshlab`)."""
    surface = Mesh(vertices=vertices, faces=faces)
    if surface.n_faces == 0:
        raise StageError("screened Poisson produced no surface (are the normals consistent?)",
                         where="reconstruct")
    surface = canonical_order(weld(snap_positions(surface)))  # welded: a tie in the order would follow the threads
    return surface.with_(normals=vertex_normals(surface.vertices, surface.faces))


def poisson(cloud: Mesh, settings: Reconstruction, depth: int | None = None) -> Mesh:
    """Screened Poisson surface of an oriented cloud (MeshLab), without colour, the same for any threads
    (:func:`_surface`); in a child process for :data:`ISOLATED_POINTS` or more.
    depth : the octree depth, instead of ``settings.depth`` (required when that is "auto")
    """
    depth = settings.depth if depth is None else depth
    if depth == "auto":
        raise ValueError('poisson: give the depth when settings.depth is "auto"')
    args = (cloud.vertices, cloud.normals, *_poisson_args(settings, depth))
    if cloud.n_vertices >= ISOLATED_POINTS:
        return _surface(*run_in_child(_poisson_arrays, *args, what="screened Poisson"))
    return _surface(*_poisson_arrays(*args))


def oriented_surface(cloud: Mesh, settings: Reconstruction, depth: int) -> tuple[Mesh, str, Mesh]:
    """(cloud with normals, "kept" or "estimated", Poisson surface): :func:`estimate_normals` then
    :func:`poisson`, in one child process for :data:`ISOLATED_POINTS` or more points."""
    estimate = _needs_normals(cloud, settings)
    args = (cloud.vertices, None if estimate else cloud.normals, settings.normal_neighbours,
            settings.normal_smoothing, _poisson_args(settings, depth))
    if cloud.n_vertices >= ISOLATED_POINTS:
        normals, vertices, faces = run_in_child(_normals_and_surface, *args, what="reconstruction")
    else:
        normals, vertices, faces = _normals_and_surface(*args)
    return cloud.with_(normals=normals), "estimated" if estimate else "kept", _surface(vertices, faces)


def _largest_components(faces: np.ndarray, n_vertices: int, min_faces: int) -> np.ndarray:
    """(m,) bool: faces in edge-connected components with at least ``min_faces`` faces."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    m = len(faces)
    # faces sharing a vertex are joined: face -> vertex incidence, then components of the vertex graph
    rows = np.repeat(np.arange(m), 3)
    incidence = coo_matrix((np.ones(3 * m, np.int8), (rows, faces.ravel())), shape=(m, n_vertices)).tocsr()
    graph = incidence.T @ incidence
    _, vertex_comp = connected_components(graph, directed=False)
    face_comp = vertex_comp[faces[:, 0]]
    sizes = np.bincount(face_comp)
    return sizes[face_comp] >= min_faces


def local_spacing(points: np.ndarray, tree: cKDTree, k: int = 6) -> np.ndarray:
    """(n,) float64 mean distance from each of ``points`` (n, 3), points of ``tree``, to its ``k`` nearest
    other points (in chunks of :data:`QUERY_CHUNK`)."""
    out = np.empty(len(points))
    for start in range(0, len(points), QUERY_CHUNK):
        d, _ = tree.query(points[start:start + QUERY_CHUNK], k=k + 1, workers=-1)
        out[start:start + QUERY_CHUNK] = d[:, 1:].mean(axis=1)
    return out


QUERY_CHUNK = 1_000_000
"""Points queried in the k-d tree at once (bounds the (n, k) distance and index arrays)."""


class _Thresholds:
    """The trim's largest accepted distance near each cloud point, computed only for the points asked for
    (the nearest points of the surface's vertices, not the whole cloud).

    Near a point: ``factor`` (the setting ``trim_spacing_factor``) times its local spacing (the mean
    distance to its 6 nearest points, clipped to between the median ``spacing`` and three times it:
    sparse areas are not holed), and never more than ``cap`` (``trim_max_fraction`` of the diagonal).
    """

    def __init__(self, points: np.ndarray, tree: cKDTree, spacing: float, factor: float, cap: float) -> None:
        self.points, self.tree, self.spacing, self.factor, self.cap = points, tree, spacing, factor, cap
        self.bound = min(self.factor * 3 * spacing, self.cap)

    @property
    def rule(self) -> tuple[float, float, float]:
        """(spacing, factor, cap): what makes the thresholds of any points (a tile's, in its task)."""
        return self.spacing, self.factor, self.cap

    def at(self, indices: np.ndarray) -> np.ndarray:
        """(k,) float64 thresholds of the points ``indices`` (k,)."""
        local = np.clip(local_spacing(self.points[indices], self.tree), self.spacing, 3 * self.spacing)
        return np.minimum(self.factor * local, self.cap)

    def median(self, sample: int = 200_000) -> float:
        """The median threshold over an even sample of the cloud's points (the report's trim distance)."""
        return float(np.median(self.at(np.arange(0, len(self.points), max(1, len(self.points) // sample)))))


def trim(surface: Mesh, tree: cKDTree, threshold: np.ndarray | _Thresholds, min_component_fraction: float) -> Mesh:
    """Remove faces with a vertex farther from its nearest input point than that point's threshold.

    tree : k-d tree of the input points
    threshold : (n_points,) float64 largest accepted distance near each point (adapts to density), or
        the thresholds computed for the points asked for (:class:`_Thresholds`)
    Then connected pieces smaller than ``min_component_fraction`` of the faces are removed, unused
    vertices dropped and indices compacted.
    """
    bound = float(threshold.max()) if isinstance(threshold, np.ndarray) else threshold.bound
    far, nearest = tree.query(surface.vertices, k=1, distance_upper_bound=bound, workers=-1)
    near_vertex = np.isfinite(far)
    candidates = nearest[near_vertex]
    if isinstance(threshold, np.ndarray):
        limit = threshold[candidates]
    else:
        unique, where = np.unique(candidates, return_inverse=True)
        limit = threshold.at(unique)[where]
    near_vertex[near_vertex] = far[near_vertex] <= limit
    keep = near_vertex[surface.faces].all(axis=1)
    if not keep.any():
        raise StageError("trimming removed the whole surface", where="reconstruct.trim")
    faces = surface.faces[keep]
    if min_component_fraction > 0:
        faces = faces[_largest_components(faces, surface.n_vertices,
                                          max(1, int(min_component_fraction * len(faces))))]
    return _compact(surface, faces)


def nearest_colours(target: Mesh, cloud: Mesh, tree: cKDTree) -> Mesh:
    """``target`` with each vertex coloured as its nearest point of ``cloud`` (``tree`` its index), as
    MeshLab's attribute transfer does from a point cloud; unchanged when the cloud has no colour."""
    if cloud.colors is None:
        return target
    colours = np.empty((target.n_vertices, cloud.colors.shape[1]), np.uint8)
    for start in range(0, target.n_vertices, QUERY_CHUNK):
        _, nearest = tree.query(target.vertices[start:start + QUERY_CHUNK], k=1, workers=-1)
        colours[start:start + QUERY_CHUNK] = cloud.colors[nearest]
    return target.with_(colors=colours)


def _compact(surface: Mesh, faces: np.ndarray) -> Mesh:
    used = np.zeros(surface.n_vertices, bool)
    used[faces.ravel()] = True
    remap = np.cumsum(used) - 1
    normals = None if surface.normals is None else surface.normals[used]
    colours = None if surface.colors is None else surface.colors[used]
    return Mesh(vertices=surface.vertices[used], faces=remap[faces].astype(np.int32),
                normals=normals, colors=colours)


class ColourSource:
    """A coloured source indexed once, to colour many targets from it.

    Each :meth:`transfer` gives a target's vertices the colour of the nearest vertex of the source
    (:func:`nearest_colours`: a k-d tree on the source's own array, built at the first transfer; a
    build that never recolours never builds it).
    """

    def __init__(self, source: Mesh) -> None:
        self.has_colour = source.colors is not None
        self._source = source
        self._tree: cKDTree | None = None

    def transfer(self, target: Mesh) -> Mesh:
        """``target`` with vertex colours from the source; labels and everything else kept."""
        if not self.has_colour:
            return target
        if self._tree is None:
            self._tree = cKDTree(self._source.vertices, copy_data=False)
        return nearest_colours(target, self._source, self._tree)


def far_area_fraction(surface: Mesh, tree: cKDTree, distance: float, samples_per_face: int = 4,
                      seed: int = 0) -> float:
    """Share of surface area farther than ``distance`` from every point of ``tree``.

    Estimated on ``samples_per_face`` random barycentric samples per face, weighted by face area, in
    chunks of faces (drawn from one generator in order, so the samples are those of one draw).
    """
    rng = np.random.default_rng(seed)
    area = surface.face_areas()
    total = float(area.sum())
    if total <= 0:
        return 0.0
    far_area = 0.0
    step = max(1, QUERY_CHUNK // samples_per_face)
    for start in range(0, surface.n_faces, step):
        tri = surface.vertices[surface.faces[start:start + step]]
        u = rng.random((len(tri), samples_per_face, 2))
        flip = u.sum(axis=2) > 1
        u[flip] = 1 - u[flip]
        pts = (tri[:, None, 0] + u[..., :1] * (tri[:, None, 1] - tri[:, None, 0])
               + u[..., 1:] * (tri[:, None, 2] - tri[:, None, 0]))
        d, _ = tree.query(pts.reshape(-1, 3), k=1, distance_upper_bound=distance, workers=-1)
        far = ~np.isfinite(d).reshape(len(tri), samples_per_face)
        far_area += float((far.mean(axis=1) * area[start:start + step]).sum())
    return far_area / total


@dataclass(frozen=True)
class CloudIndex:
    """What a cloud's spatial index tells before Poisson: the index of every point (built once, used by
    every step after Poisson), the median point spacing, the depth (``settings.depth`` or the density's),
    the points Poisson is given and the tiles."""

    tree: cKDTree
    spacing: float
    depth: int
    sample: PoissonSample
    tile_size: float | None = None
    """The tiles' edge (:func:`.tiles.tile_size_for`), or None: the cloud whole."""
    tiles: int = 0
    """The tiles the reconstruction will run (0: the cloud whole)."""


def index_cloud(cloud: Mesh, settings: Reconstruction) -> CloudIndex:
    """The spatial index of ``cloud``'s points (on their own array: no copy), its spacing, the depth and
    the Poisson subsample (:func:`.subsample.poisson_sample`)."""
    if cloud.n_vertices < settings.min_points:
        raise InputError(f"a point cloud of {cloud.n_vertices} points is too small to reconstruct "
                         f"(at least {settings.min_points} needed)", where="vertices")
    points = cloud.vertices
    tree = cKDTree(points, copy_data=False)
    spacing = point_spacing(points, tree)
    depth = settings.depth
    if depth == "auto":
        depth = depth_for_density(float(np.ptp(points, axis=0).max()), spacing)
    size = tile_size_for(points, settings)
    tiles = 0 if size is None else len(tile_order(points, tile_grid(points, size), settings, depth))
    return CloudIndex(tree, spacing, depth, poisson_sample(points, depth), size, tiles)


def reconstruct(cloud: Mesh, settings: Reconstruction, index: CloudIndex | None = None,
                scheduler: str | None = None, progress=None) -> tuple[Mesh, ReconstructionReport]:
    """The whole stage: oriented normals and screened Poisson on the points the depth can use (or, when
    ``settings.tiles`` asks, normals, Poisson and the trim in tiles: :mod:`.tiles`), then, with the full
    cloud through one spatial index, the refinement onto the cloud, the trim, colour and the coverage
    figure.

    cloud : a point cloud (no faces), colours optional
    index : :func:`index_cloud` of it, when already made (the build's plan needs it first)
    scheduler : the address of a Dask distributed scheduler that reconstructs the tiles (default: a
        local process pool)
    progress : called as each tile is done (``index.tiles`` times)
    Returns the coloured surface (labels all 0) and what was done.
    """
    index = index or index_cloud(cloud, settings)
    tree, spacing, depth, sample = index.tree, index.spacing, index.depth, index.sample
    points = cloud.vertices
    diagonal = cloud.diagonal()
    thresholds = _Thresholds(points, tree, spacing, settings.trim_spacing_factor,
                             settings.trim_max_fraction * diagonal)
    tiling = None
    size = index.tile_size
    if size is None:
        given = cloud if sample.indices is None else Mesh(
            points[sample.indices], normals=None if cloud.normals is None else cloud.normals[sample.indices])
        given, normals_origin, surface = oriented_surface(given, settings, depth)
        del given
    else:  # subsampled, trimmed in each tile, stitched
        estimate = _needs_normals(cloud, settings)
        normals_origin = "estimated" if estimate else "kept"
        surface, tiling = tiled_surface(cloud, settings, depth, size, thresholds.rule if settings.trim else None,
                                        estimate, scheduler=scheduler, progress=progress)
    move = 0.0
    if settings.refine_neighbours:
        surface, move = refine_onto_cloud(surface, points, tree, spacing, settings.refine_neighbours)
    poisson_faces = surface.n_faces if tiling is None else tiling.poisson_faces
    if settings.trim and tiling is None:
        surface = trim(surface, tree, thresholds, settings.min_component_fraction)
    surface = nearest_colours(surface, cloud, tree)
    report = ReconstructionReport(
        points=cloud.n_vertices, normals=normals_origin, depth=depth, spacing=spacing,
        trim_distance=thresholds.median() if settings.trim else float("inf"), poisson_faces=poisson_faces,
        trimmed_faces=surface.n_faces,
        far_area_fraction=far_area_fraction(surface, tree, 0.02 * diagonal),
        refine_neighbours=settings.refine_neighbours, refine_median_move=move,
        poisson_points=tiling.poisson_points if tiling is not None else sample.count(cloud.n_vertices),
        poisson_sample=tiling.reason if tiling is not None else sample.reason,
        tiles=0 if tiling is None else tiling.tiles, tile_size=0.0 if tiling is None else tiling.size)
    return surface, report
