"""Levels of detail: quadric edge collapse to ratios or face counts, or remeshing, from the full mesh.

Segment labels ride through decimation as face quality (a face keeps its label when its neighbours
collapse); remeshed surfaces take the label of the nearest original face. Colours are re-transferred
from the full-resolution mesh where the geometry changed (always after remeshing; after decimation when
``recolour`` is set).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pymeshlab
from scipy.spatial import cKDTree

from ..child import run_in_child
from ..config import LodLevel
from ..config import LodSettings as Lods
from ..errors import PublisherWarning, StageError
from ..meshlab import from_pymeshlab, meshset, new_meshset, to_pymeshlab
from ..model import Lod, Mesh
from ..segmentation.borders import border_vertices as find_border_vertices
from ..segmentation.borders import simplify_borders, split_at_borders, weld
from .reconstruct import ColourSource
from .slabs import SLAB_FACES, Slabs, piece, slabs_of

__all__ = ["make_lods", "decimate", "remesh", "target_faces", "boundary_kept", "open_boundary"]


EXACT_BORDER_SHARE = 0.10
"""A level keeps vertices exactly (the segment borders, and the surface's open boundary with
``preserve_boundary``) while they number at most this share of its faces: past it, the locked vertices
would leave the decimation only long slivers (or, when they outnumber the faces, a fan of triangles
from one vertex across the surface)."""


BORDER_EXPONENT = 0.75
"""A level keeps about (its share of the full mesh's faces) ** this of the full mesh's border vertices:
0.5 would keep the border's edge length in step with the faces'; 0.75 spends fewer faces on borders,
which the deviation benchmark favours."""


def target_faces(level: LodLevel, full_faces: int) -> int:
    """The face count a level asks for, given the full mesh's."""
    if level.faces is not None:
        return int(level.faces)
    return max(4, int(round(level.ratio * full_faces)))


def decimate(mesh: Mesh, faces: int, settings: Lods, exact_borders: bool = True,
             border_vertices: int | None = None, name: str = "", slab_shift: float = 0.0,
             max_faces: int | None = None, boundary: tuple[bool, int] | None = None) -> Mesh:
    """Quadric edge collapse of ``mesh`` to about ``faces`` faces; labels kept, colours not refreshed.

    exact_borders : with several segments, cut the mesh apart along their borders and keep every
        border vertex (MeshLab never touches boundary vertices with ``preserveboundary``), then weld:
        every level has the full mesh's borders, vertex for vertex. Otherwise the whole mesh is
        decimated at once and the borders follow the faces.
    border_vertices : with exact borders, thin the borders to about this many vertices first
    name : the level's name, for messages
    slab_shift, max_faces : a mesh of more than ``max_faces`` (default :data:`.slabs.SLAB_FACES`) faces
        is decimated in slabs (:func:`decimate_in_slabs`) whose planes are moved by ``slab_shift`` of a slab
    boundary : :func:`boundary_kept` of ``mesh`` for ``faces``, when the caller has it: the surface's own
        boundary is kept with ``settings.preserve_boundary`` while its vertices number at most
        :data:`EXACT_BORDER_SHARE` of ``faces``
    """
    multi = mesh.n_faces > 0 and not np.all(mesh.labels == mesh.labels[0])
    split = multi and exact_borders
    if split and border_vertices is not None:
        mesh = simplify_borders(mesh, border_vertices)
    budget = EXACT_BORDER_SHARE * faces
    if boundary is None:
        boundary = boundary_kept(mesh, faces, settings.preserve_boundary)
    keep_boundary, boundary_count = boundary
    borders = find_border_vertices(mesh) if split else np.zeros(0, np.int64)
    if split and len(borders) + (boundary_count if keep_boundary else 0) > budget:
        # borders too long for this face budget: locked border vertices would leave the decimation
        # only long slivers; decimate the whole mesh at once (still no crack: one connected surface)
        warnings.warn(f"level {name or faces}: {faces:,} faces are too few to keep the segment borders "
                      "exactly; at this level the borders follow the faces", PublisherWarning, stacklevel=3)
        split, borders = False, borders[:0]
    locked = np.zeros(mesh.n_vertices, np.float64)
    locked[borders] = 1.0  # the segment borders, carried through the split and into the slabs
    marked = mesh.with_(uvs=None, texture=None, vertex_scalars={LOCKED: locked})
    source = split_at_borders(marked) if split else marked
    # MeshLab keeps every boundary it is given or none: with the surface's own boundary kept (or none),
    # the segment borders and the slab cuts are kept with it; a free boundary leaves them to the
    # selection (see _collapse). Its vertices moved to MeshLab's optimal positions leave the surface
    # where the edge is ragged (the trim's holes in the noise); collapsed onto one of the two vertices
    # of their edge, they stay on it
    free_boundary = not keep_boundary and boundary_count > 0
    options = dict(targetfacenum=int(faces), qualitythr=settings.quality_threshold,
                   preserveboundary=not free_boundary,
                   boundaryweight=settings.boundary_weight, preservenormal=settings.preserve_normals,
                   optimalplacement=not free_boundary, planarquadric=settings.planar_quadric, autoclean=True)
    slabs = slabs_of(source, SLAB_FACES if max_faces is None else max_faces, slab_shift)
    if slabs is not None:
        source = source.with_(vertex_scalars={LOCKED: _with_cuts(source, slabs)})
        fewest = _fewest_faces(source, slabs, rings=free_boundary)
        if faces < fewest < STEP_SHARE * source.n_faces:
            # the cuts would take too many of each slab's faces: first to as few as they allow, then
            # from there in slabs cut elsewhere (or whole, once it fits)
            between = decimate_in_slabs(source, slabs, dict(options, targetfacenum=fewest))
            return decimate(between, faces, settings, exact_borders, None, name, (slab_shift + 0.5) % 1, max_faces)
        return decimate_in_slabs(source, slabs, options)
    out = _collapse_isolated(source, options)
    return weld(out) if split else out


def boundary_kept(mesh: Mesh, faces: int, preserve: bool) -> tuple[bool, int]:
    """(whether a level of ``faces`` faces keeps ``mesh``'s open boundary in place, how many vertices the
    boundary has): kept when ``preserve`` asks and they number at most :data:`EXACT_BORDER_SHARE` of the
    faces. A surface reconstructed to the scan's noise has holes wherever the trim took invented surface
    away; kept, their vertices can outnumber a coarse level's faces."""
    count = int(np.count_nonzero(open_boundary(mesh))) if mesh.n_faces else 0
    return preserve and count <= EXACT_BORDER_SHARE * faces, count


STEP_SHARE = 0.9
"""A level the slabs' kept vertices would crowd is made in two steps when the first step (to as few
faces as the slabs allow) takes away at least a tenth of the faces; else in one."""


LOCKED = "locked"
"""The vertex scalar (1.0 or 0.0) that marks the vertices a decimation must leave exactly in place: the
segment borders, and the cuts between slabs."""


def open_boundary(mesh: Mesh) -> np.ndarray:
    """(n,) bool the vertices on an edge of only one face: the surface's holes and outer edges (a segment
    cut apart by :func:`split_at_borders` has its borders among them)."""
    n, m = mesh.n_vertices, mesh.n_faces
    keys = np.empty(3 * m, np.int64)
    for corner in range(3):  # one (m,) pair of columns at a time: no (3m, 2) copy
        a = mesh.faces[:, corner].astype(np.int64)
        b = mesh.faces[:, (corner + 1) % 3].astype(np.int64)
        keys[corner * m:(corner + 1) * m] = np.minimum(a, b) * n + np.maximum(a, b)
    keys.sort()
    single = np.ones(len(keys), bool)
    repeated = keys[1:] == keys[:-1]
    single[1:] &= ~repeated
    single[:-1] &= ~repeated
    edges = keys[single]
    boundary = np.zeros(n, bool)
    boundary[edges // n] = True
    boundary[edges % n] = True
    return boundary


def decimate_in_slabs(mesh: Mesh, slabs: Slabs, options: dict) -> Mesh:
    """``mesh`` decimated one slab at a time (MeshLab holds one slab: :mod:`.slabs`), each slab to its
    share of the target faces with its cut vertices kept, then welded: the slabs' common borders keep the
    input's vertices exactly, so the level has no crack (the next level, cut elsewhere, thins them).

    The cuts are kept as MeshLab keeps every boundary (``preserveboundary``), or, where the options let
    the surface's own boundary move, as the vertices ``mesh`` marks :data:`LOCKED` (with the cuts among
    them: :func:`_with_cuts`)."""
    pieces = []
    for slab in range(slabs.count):
        chosen = slabs.face_slab == slab
        if not chosen.any():
            continue
        part = piece(mesh, chosen)
        share = max(4, round(options["targetfacenum"] * part.n_faces / mesh.n_faces))
        pieces.append(_collapse_isolated(part, dict(options, targetfacenum=share)))
    return weld(concatenate(pieces))


def _with_cuts(mesh: Mesh, slabs: Slabs) -> np.ndarray:
    """(n,) float64 ``mesh``'s :data:`LOCKED` marks with every vertex on a cut between two slabs added
    (a vertex whose faces lie in more than one slab)."""
    corner_slab = np.repeat(slabs.face_slab, 3)
    lowest = np.full(mesh.n_vertices, slabs.count, np.int32)
    highest = np.full(mesh.n_vertices, -1, np.int32)
    np.minimum.at(lowest, mesh.faces.ravel(), corner_slab)
    np.maximum.at(highest, mesh.faces.ravel(), corner_slab)
    return np.maximum(mesh.vertex_scalars[LOCKED], (highest > lowest).astype(np.float64))


def _fewest_faces(mesh: Mesh, slabs: Slabs, rings: bool) -> int:
    """The fewest faces a level decimated in ``slabs`` may have with each slab's kept vertices at most
    :data:`EXACT_BORDER_SHARE` of its share of the faces: the :data:`LOCKED` ones, and with ``rings``
    (locked through MeshLab's selection) the other vertices of their faces too."""
    locked = mesh.vertex_scalars[LOCKED] > 0.5
    fewest = 0
    for slab in range(slabs.count):
        faces = mesh.faces[slabs.face_slab == slab]
        if not len(faces):
            continue
        hit = locked[faces]
        kept = np.zeros(mesh.n_vertices, bool)
        kept[faces[hit.any(axis=1)] if rings else faces[hit]] = True
        fewest = max(fewest, math.ceil(np.count_nonzero(kept) / EXACT_BORDER_SHARE * mesh.n_faces / len(faces)))
    return fewest


def _collapse_isolated(mesh: Mesh, options: dict) -> Mesh:
    """:func:`_collapse`, in a child process for a mesh of at least :data:`ISOLATED_FACES` faces."""
    if mesh.n_faces >= ISOLATED_FACES:
        return run_in_child(_collapse, mesh, options, what="decimation")
    return _collapse(mesh, options)


def concatenate(meshes: list[Mesh]) -> Mesh:
    """One mesh of ``meshes`` (their vertices and faces one after the other; colours and normals kept
    when every mesh has them)."""
    offsets = np.cumsum([0] + [m.n_vertices for m in meshes[:-1]])

    def joined(field):
        values = [getattr(m, field) for m in meshes]
        return None if any(v is None for v in values) else np.concatenate(values)
    return Mesh(vertices=np.concatenate([m.vertices for m in meshes]),
                faces=np.concatenate([m.faces + o for m, o in zip(meshes, offsets)]).astype(np.int32),
                colors=joined("colors"), normals=joined("normals"),
                labels=np.concatenate([m.labels for m in meshes]))


ISOLATED_FACES = 1_000_000
"""Meshes of at least this many faces are decimated in a child process (:mod:`publisher.child`), so an
interrupt stops the build at once; smaller ones take too short a time to be worth the child's start."""


def _collapse(mesh: Mesh, options: dict) -> Mesh:
    """MeshLab's quadric edge collapse of ``mesh`` with its filter ``options``.

    Where ``options`` let the boundary move, the vertices marked in ``mesh``'s :data:`LOCKED` scalar stay
    in place: MeshLab collapses only the selected faces and never moves a vertex of an unselected one,
    so the faces around a locked vertex are left unselected (which locks their other vertices too)."""
    marks = mesh.vertex_scalars.get(LOCKED)
    lock = not options["preserveboundary"] and marks is not None and bool(np.any(marks))
    ms = new_meshset()
    ms.add_mesh(to_pymeshlab(mesh, vertex_quality=marks if lock else None))
    if lock:
        ms.compute_selection_by_condition_per_face(condselect="(q0 + q1 + q2) < 0.5")
        # MeshLab's target then counts the selected faces only
        unselected = int(np.count_nonzero(marks[mesh.faces].max(axis=1) > 0.5))
        options = dict(options, targetfacenum=max(4, options["targetfacenum"] - unselected))
    try:
        ms.meshing_decimation_quadric_edge_collapse(**options, selected=lock)
    except pymeshlab.PyMeshLabException as exc:
        raise StageError(f"quadric edge collapse failed: {exc}", where="lods") from None
    return from_pymeshlab(ms.current_mesh())


def _label_from_nearest_face(target: Mesh, source: Mesh) -> np.ndarray:
    """(m,) int32 label of the source face whose centroid is nearest each target face's centroid."""
    if not source.n_faces or np.all(source.labels == source.labels[0]):
        return np.full(target.n_faces, source.labels[0] if source.n_faces else 0, np.int32)
    tree = cKDTree(source.vertices[source.faces].mean(axis=1))
    _, nearest = tree.query(target.vertices[target.faces].mean(axis=1), workers=-1)
    return source.labels[nearest]


def remesh(mesh: Mesh, faces: int, algorithm: str) -> Mesh:
    """Resample the surface to roughly ``faces`` faces; labels from the nearest original face.

    The cell size follows from the area: a regular triangulation of cell size h has about
    2 * area / h**2 faces. Colours are not transferred here.
    """
    area = float(mesh.face_areas().sum())
    cell = np.sqrt(2.0 * area / max(faces, 1))
    ms = meshset(mesh.with_(uvs=None, texture=None, colors=None))
    diagonal = mesh.diagonal()
    try:
        if algorithm == "uniform":
            ms.generate_resampled_uniform_mesh(cellsize=pymeshlab.PureValue(cell), mergeclosevert=True,
                                               offset=pymeshlab.PercentageValue(50))
        else:
            ms.generate_marching_cubes_apss(resolution=int(np.clip(diagonal / cell, 16, 1024)))
    except pymeshlab.PyMeshLabException as exc:
        raise StageError(f"remeshing failed: {exc}", where="lods") from None
    out = from_pymeshlab(ms.current_mesh(), colors=False, labels=False)
    if not out.n_faces:
        raise StageError("remeshing produced an empty surface", where="lods")
    return out.with_(labels=_label_from_nearest_face(out, mesh))


def make_lods(full: Mesh, settings: Lods, progress=None, exact_borders: bool = True) -> list[Lod]:
    """The full mesh as level "full", then every configured level, largest first.

    With ``cascade`` each quadric level starts from the previous quadric level (the targets are still
    counted on the full mesh), which costs a fraction of decimating the full mesh every time.
    """
    lods = [Lod(name="full", mesh=full, method="original", parameters={"faces": full.n_faces})]
    previous, previous_name = full, "full"
    full_border = len(find_border_vertices(full)) if full.n_faces else 0
    colour = ColourSource(full)
    quadric = 0
    for level in sorted(settings.levels, key=lambda lv: -target_faces(lv, full.n_faces)):
        faces = target_faces(level, full.n_faces)
        params = {"target_faces": faces, "ratio": level.ratio}
        if level.method == "quadric":
            start = previous if settings.cascade else full
            params["decimated_from"] = previous_name if settings.cascade else "full"
            keep = int(np.ceil(full_border * (faces / max(full.n_faces, 1)) ** BORDER_EXPONENT))
            boundary = boundary_kept(start, faces, settings.preserve_boundary)
            mesh = decimate(start, faces, settings, exact_borders, keep, level.label,
                            slab_shift=0.5 * (quadric % 2), boundary=boundary)  # slabs cut in turn elsewhere
            quadric += 1
            previous, previous_name = mesh, level.label
            if settings.recolour:
                mesh = colour.transfer(mesh)
            params.update(quality_threshold=settings.quality_threshold,
                          preserve_boundary=boundary[0])  # what this level did (see boundary_kept)
        else:
            mesh = colour.transfer(remesh(full, faces, settings.remesh_algorithm))
            params.update(algorithm=settings.remesh_algorithm)
        lods.append(Lod(name=level.label, mesh=mesh, method=level.method, parameters=params))
        if progress is not None:
            progress()
    return lods
