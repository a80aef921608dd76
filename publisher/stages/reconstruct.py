"""Point cloud to coloured surface: normals, screened Poisson, trimming, colour transfer.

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
from ..meshlab import canonical_order, from_pymeshlab, meshset, snap_positions, to_pymeshlab, vertex_normals
from ..model import Mesh
from ..segmentation.borders import weld
from .refine import refine_onto_cloud
from .tiles import tile_size_for, tiled_surface

__all__ = ["ReconstructionReport", "reconstruct", "estimate_normals", "poisson", "trim",
           "transfer_colours", "ColourSource", "point_spacing", "local_spacing", "far_area_fraction",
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


def trial_faces(cloud: Mesh, settings: Reconstruction, depth: int, points: int = 10_000) -> int:
    """Faces of the trimmed surface of ``cloud`` at ``depth``, from a trial reconstruction of a subsample.

    Each octree level fewer is matched by a quarter of the points (the cells per point stay the same),
    so the trial reconstructs about ``points`` points (a seeded random choice) at a shallower depth and
    its faces are multiplied by four per level.
    """
    levels = 0
    while cloud.n_vertices / 4 ** (levels + 1) >= points and depth - levels > 5:
        levels += 1
    if levels:
        rng = np.random.default_rng(0)
        keep = np.sort(rng.choice(cloud.n_vertices, cloud.n_vertices // 4 ** levels, replace=False))
        normals = None if cloud.normals is None else cloud.normals[keep]
        cloud = Mesh(cloud.vertices[keep], normals=normals)
    trial = settings.model_copy(update={"depth": depth - levels, "min_points": 4, "refine_neighbours": 0,
                                        "tiles": "off",
                                        "full_depth": min(settings.full_depth, depth - levels)})
    surface, _ = reconstruct(cloud.with_(colors=None), trial)
    return surface.n_faces * 4 ** levels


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
    """(n,) float64 mean distance from each point to its ``k`` nearest neighbours."""
    d, _ = tree.query(points, k=k + 1, workers=-1)
    return d[:, 1:].mean(axis=1)


def trim(surface: Mesh, tree: cKDTree, threshold: np.ndarray, min_component_fraction: float) -> Mesh:
    """Remove faces with a vertex farther from its nearest input point than that point's threshold.

    tree : k-d tree of the input points
    threshold : (n_points,) float64 largest accepted distance near each point (adapts to density)
    Then connected pieces smaller than ``min_component_fraction`` of the faces are removed, unused
    vertices dropped and indices compacted.
    """
    far, nearest = tree.query(surface.vertices, k=1, distance_upper_bound=float(threshold.max()), workers=-1)
    near_vertex = np.isfinite(far)
    near_vertex[near_vertex] = far[near_vertex] <= threshold[nearest[near_vertex]]
    keep = near_vertex[surface.faces].all(axis=1)
    if not keep.any():
        raise StageError("trimming removed the whole surface", where="reconstruct.trim")
    faces = surface.faces[keep]
    if min_component_fraction > 0:
        faces = faces[_largest_components(faces, surface.n_vertices,
                                          max(1, int(min_component_fraction * len(faces))))]
    return _compact(surface, faces)


def _compact(surface: Mesh, faces: np.ndarray) -> Mesh:
    used = np.zeros(surface.n_vertices, bool)
    used[faces.ravel()] = True
    remap = np.cumsum(used) - 1
    normals = None if surface.normals is None else surface.normals[used]
    colours = None if surface.colors is None else surface.colors[used]
    return Mesh(vertices=surface.vertices[used], faces=remap[faces].astype(np.int32),
                normals=normals, colors=colours)


class ColourSource:
    """A coloured source loaded into MeshLab once, to colour many targets from it.

    Each :meth:`transfer` gives a target's vertices the colour of the nearest point of the source
    (MeshLab's attribute transfer; the upper bound is the whole diagonal, so every vertex gets one).
    """

    def __init__(self, source: Mesh) -> None:
        self.has_colour = source.colors is not None
        self._ms = meshset(source.with_(uvs=None, texture=None)) if self.has_colour else None

    def transfer(self, target: Mesh) -> Mesh:
        """``target`` with vertex colours from the source; labels and everything else kept."""
        if not self.has_colour:
            return target
        ms = self._ms
        ms.add_mesh(to_pymeshlab(target.with_(colors=None, uvs=None, texture=None)))
        target_id = ms.current_mesh_id()
        try:
            ms.transfer_attributes_per_vertex(sourcemesh=0, targetmesh=target_id, colortransfer=True,
                                              upperbound=pymeshlab.PercentageValue(100))
            coloured = ms.mesh(target_id).vertex_color_matrix()
        finally:
            ms.set_current_mesh(target_id)
            ms.delete_current_mesh()
        return target.with_(colors=np.clip(np.rint(coloured * 255.0), 0, 255).astype(np.uint8))


def transfer_colours(target: Mesh, source: Mesh) -> Mesh:
    """Vertex colours for ``target`` from the nearest point of ``source`` (see :class:`ColourSource`)."""
    return ColourSource(source).transfer(target)


def far_area_fraction(surface: Mesh, tree: cKDTree, distance: float, samples_per_face: int = 4,
                      seed: int = 0) -> float:
    """Share of surface area farther than ``distance`` from every point of ``tree``.

    Estimated on ``samples_per_face`` random barycentric samples per face, weighted by face area.
    """
    rng = np.random.default_rng(seed)
    tri = surface.vertices[surface.faces]
    area = surface.face_areas()
    u = rng.random((len(tri), samples_per_face, 2))
    flip = u.sum(axis=2) > 1
    u[flip] = 1 - u[flip]
    pts = (tri[:, None, 0] + u[..., :1] * (tri[:, None, 1] - tri[:, None, 0])
           + u[..., 1:] * (tri[:, None, 2] - tri[:, None, 0]))
    d, _ = tree.query(pts.reshape(-1, 3), k=1, distance_upper_bound=distance, workers=-1)
    far = ~np.isfinite(d).reshape(len(tri), samples_per_face)
    total = area.sum()
    return float((far.mean(axis=1) * area).sum() / total) if total > 0 else 0.0


def reconstruct(cloud: Mesh, settings: Reconstruction,
                scheduler: str | None = None) -> tuple[Mesh, ReconstructionReport]:
    """The whole stage: oriented normals, screened Poisson, refinement onto the cloud, trim, colour transfer
    (normals, Poisson and the trim in tiles when ``settings.tiles`` asks: :mod:`.tiles`).

    cloud : a point cloud (no faces), colours optional
    scheduler : the address of a Dask distributed scheduler that reconstructs the tiles (default: a
        local process pool)
    Returns the coloured surface (labels all 0) and what was done.
    """
    if cloud.n_vertices < settings.min_points:
        raise InputError(f"a point cloud of {cloud.n_vertices} points is too small to reconstruct "
                         f"(at least {settings.min_points} needed)", where="vertices")
    tree = cKDTree(cloud.vertices)
    spacing = point_spacing(cloud.vertices, tree)
    extent = float(np.ptp(cloud.vertices, axis=0).max())
    depth = settings.depth
    if depth == "auto":
        depth = depth_for_density(extent, spacing)
    diagonal = cloud.diagonal()
    # the accepted distance follows the local density (sparse areas are not holed), between the
    # median spacing and three times it, and never more than trim_max_fraction of the diagonal
    local = np.clip(local_spacing(cloud.vertices, tree), spacing, 3 * spacing)
    threshold = np.minimum(settings.trim_spacing_factor * local, settings.trim_max_fraction * diagonal)
    distance = float(np.median(threshold))
    tiling = None
    size = tile_size_for(cloud.n_vertices, extent, settings)
    if size is None:
        cloud, normals_origin, surface = oriented_surface(cloud, settings, depth)
    else:  # trimmed in each tile, stitched
        estimate = _needs_normals(cloud, settings)
        normals_origin = "estimated" if estimate else "kept"
        surface, tiling = tiled_surface(cloud, settings, depth, size, threshold if settings.trim else None, estimate,
                                        scheduler=scheduler)
    move = 0.0
    if settings.refine_neighbours:
        surface, move = refine_onto_cloud(surface, cloud.vertices, tree, spacing, settings.refine_neighbours)
    poisson_faces = surface.n_faces if tiling is None else tiling.poisson_faces
    if settings.trim and tiling is None:
        surface = trim(surface, tree, threshold, settings.min_component_fraction)
    surface = transfer_colours(surface, cloud)
    report = ReconstructionReport(
        points=cloud.n_vertices, normals=normals_origin, depth=depth, spacing=spacing,
        trim_distance=distance if settings.trim else float("inf"), poisson_faces=poisson_faces,
        trimmed_faces=surface.n_faces,
        far_area_fraction=far_area_fraction(surface, tree, 0.02 * diagonal),
        refine_neighbours=settings.refine_neighbours, refine_median_move=move,
        tiles=0 if tiling is None else tiling.tiles, tile_size=0.0 if tiling is None else tiling.size)
    return surface, report
