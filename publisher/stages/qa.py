"""Deviation of each level of detail from the full-resolution mesh (the paper's Table 1).

The level is sampled here (its vertices and area-uniform points on its faces, drawn from a generator
seeded for each level, so a figure does not depend on what was measured before it in the process);
MeshLab's Hausdorff filter measures each sample's distance to the closest point of the full mesh.
"""

from __future__ import annotations

import numpy as np
import pymeshlab

from ..meshlab import meshset, to_pymeshlab
from ..model import Deviation, Lod, Mesh
from .slabs import SLAB_FACES, piece, slabs_of

__all__ = ["deviation", "measure_lods", "DeviationTarget", "surface_samples", "MARGIN"]

SEED = 0
"""Seed of the area-uniform samples of every level (the same samples for the same level)."""


def surface_samples(mesh: Mesh, n: int, seed: int = SEED) -> np.ndarray:
    """(n, 3) float64 points drawn uniformly by area on ``mesh``'s faces, the same for the same mesh.

    A face is chosen with probability proportional to its area, then a point uniformly inside it.
    """
    rng = np.random.default_rng(seed)
    area = np.cumsum(mesh.face_areas())
    faces = np.searchsorted(area, rng.random(n) * area[-1], side="right").clip(0, mesh.n_faces - 1)
    tri = mesh.vertices[mesh.faces[faces]]
    r1, r2 = np.sqrt(rng.random((n, 1))), rng.random((n, 1))
    return (1 - r1) * tri[:, 0] + r1 * (1 - r2) * tri[:, 1] + r1 * r2 * tri[:, 2]


MARGIN = 0.01
"""How far past its slab, as a fraction of the full mesh's diagonal, the full surface is loaded to measure
a slab's samples when the full mesh is cut into slabs (default 1 %). Levels of detail lie within
millimetres of their full mesh, far inside it, so a slab is nearly always measured once; a slab with a
sample beyond the margin is measured again with twice the margin. A larger margin loads more faces with
each slab (the faces within a margin of both its sides), a smaller one measures more slabs twice."""


class DeviationTarget:
    """The full mesh held to measure many levels against it.

    A full mesh of at most ``max_faces`` faces is loaded into MeshLab once, whole. A larger one is cut
    across its longest axis into slabs (:func:`publisher.stages.slabs.slabs_of`) and each level's samples
    are measured slab by slab: a slab's samples against the full mesh's faces that reach within
    ``margin`` (a fraction of the diagonal, :data:`MARGIN`) of the slab, one slab in MeshLab at a time.
    A sample whose closest point on the full mesh is within the margin finds that same point among
    those faces; MeshLab leaves out a sample with none within ``maxdist`` (the margin), so a slab that
    lost one is measured again with twice the margin, and with every face once the margin covers the
    mesh. The figures are those of the whole mesh, up to the order of MeshLab's sums.
    """

    def __init__(self, full: Mesh, max_faces: int = SLAB_FACES, margin: float = MARGIN) -> None:
        self.diagonal = full.diagonal()
        self._slabs = slabs_of(full, max_faces)
        if self._slabs is None:
            self._ms = meshset(full.with_(colors=None, uvs=None, texture=None))
        else:
            self._full = full
            self._extent = _face_extent(full, self._slabs.axis)
            self.margin = margin * self.diagonal

    @property
    def in_slabs(self) -> bool:
        return self._slabs is not None

    def measure(self, level: Mesh, samples: int | None = None) -> Deviation:
        """One-sided distance from ``level`` to the full mesh (see :func:`deviation`)."""
        points = _level_points(level, samples)
        if self._slabs is not None:
            return self._measure_in_slabs(points)
        result = _hausdorff(self._ms, points, pymeshlab.PercentageValue(100))
        return _deviation(float(result["mean"]), float(result["RMS"]), float(result["max"]),
                          int(result["n_samples"]), self.diagonal)

    def measure_many(self, levels: list[Mesh]) -> list[Deviation]:
        """:meth:`measure` of each of ``levels``; in slabs, each slab is loaded once for all of them."""
        if self._slabs is None:
            return [self.measure(level) for level in levels]
        return [self._from_distances(d) for d in self._distances_in_slabs([_level_points(lv, None) for lv in levels])]

    def _measure_in_slabs(self, points: np.ndarray) -> Deviation:
        """The deviation of ``points`` (n, 3) float64, measured slab by slab."""
        return self._from_distances(self._distances_in_slabs([points])[0])

    def _distances_in_slabs(self, points: list[np.ndarray]) -> list[np.ndarray]:
        """Each sample's distance to the full mesh for each of the sample sets ``points`` ((n_i, 3)
        float64), slab by slab, each slab loaded once for all of them."""
        slab_of = [self._slabs.of_points(p) for p in points]
        distances = [np.empty(len(p)) for p in points]
        for slab in range(self._slabs.count):
            chosen = [k == slab for k in slab_of]
            if not any(c.any() for c in chosen):
                continue
            ms = meshset(self._region(slab, self.margin))
            for p, c, d in zip(points, chosen, distances):
                if c.any():
                    d[c] = self._slab_distances(slab, p[c], ms)
            del ms
        return distances

    def _from_distances(self, d: np.ndarray) -> Deviation:
        """The figures of the samples' distances ``d`` (n,) float64."""
        return _deviation(float(d.mean()), float(np.sqrt(np.mean(d * d))), float(d.max()), len(d), self.diagonal)

    def _region(self, slab: int, margin: float) -> Mesh:
        """The full mesh's faces that reach within ``margin`` of ``slab``."""
        lo, hi = self._slabs.bounds(slab)
        return piece(self._full, _faces_reaching(self._extent, lo - margin, hi + margin))

    def _slab_distances(self, slab: int, points: np.ndarray, ms: pymeshlab.MeshSet) -> np.ndarray:
        """(p,) float64 the distance of each of ``points`` (all in ``slab``) to the full mesh: against the
        slab's region (``ms``, loaded) first; the samples with no face within the margin again, on
        their own, against a region twice as wide, until every one has its distance."""
        margin = self.margin
        d = _distances(ms, points, margin)
        far = ~np.isfinite(d)
        while far.any():
            margin *= 2
            lo, hi = self._slabs.bounds(slab)
            keep = _faces_reaching(self._extent, lo - margin, hi + margin)
            whole = bool(keep.all())
            # with every face loaded, a reach no sample can exceed: the box of the mesh and the samples
            reach = max(margin, _box_diagonal(self._full.vertices, points[far])) if whole else margin
            d[far] = _distances(meshset(piece(self._full, keep)), points[far], reach)
            far = ~np.isfinite(d)
            if whole and far.any():
                raise RuntimeError(f"deviation: MeshLab found no distance for {np.count_nonzero(far)} samples of "
                                   f"slab {slab} against the whole full mesh")
        return d


def _level_points(level: Mesh, samples: int | None) -> np.ndarray:
    """(n, 3) float64 the sample points of ``level``: area-uniform samples (default twice its faces,
    between 100,000 and 400,000), preceded by its vertices when it has at most 200,000."""
    samples = int(samples or np.clip(2 * level.n_faces, 100_000, 400_000))
    points = surface_samples(level, samples)
    if level.n_vertices <= 200_000:
        points = np.concatenate([level.vertices, points])
    return points


def _hausdorff(ms: pymeshlab.MeshSet, points: np.ndarray, maxdist) -> dict:
    """MeshLab's Hausdorff result for every one of ``points`` (n, 3) against mesh 0 of ``ms``; samples
    with no point of the mesh within ``maxdist`` are left out of it (``n_samples`` counts the others)."""
    ms.add_mesh(to_pymeshlab(Mesh(points)))
    level_id = ms.current_mesh_id()
    try:
        # every vertex of the sample cloud, no random choice of MeshLab's own
        return ms.get_hausdorff_distance(sampledmesh=level_id, targetmesh=0, samplevert=True,
                                         sampleface=False, samplenum=len(points), maxdist=maxdist)
    finally:
        ms.set_current_mesh(level_id)
        ms.delete_current_mesh()


def _distances(ms: pymeshlab.MeshSet, points: np.ndarray, maxdist: float) -> np.ndarray:
    """(n,) float64 the distance of each of ``points`` (n, 3) to mesh 0 of ``ms`` (MeshLab's Hausdorff,
    each sample's own, read from the saved samples' quality), inf where no point of the mesh lies
    within ``maxdist`` (MeshLab gives those ``maxdist`` itself and leaves them out of its figures)."""
    ms.add_mesh(to_pymeshlab(Mesh(points)))
    level_id = ms.current_mesh_id()
    try:
        result = ms.get_hausdorff_distance(sampledmesh=level_id, targetmesh=0, samplevert=True, sampleface=False,
                                           samplenum=len(points), maxdist=pymeshlab.PureValue(maxdist),
                                           savesample=True)
        d = ms.mesh(level_id).vertex_scalar_array().astype(np.float64)
    finally:
        for mesh_id in (level_id, level_id + 1, level_id + 2):  # the samples and the two saved meshes
            if ms.mesh_id_exists(mesh_id):
                ms.set_current_mesh(mesh_id)
                ms.delete_current_mesh()
    far = d >= np.float32(maxdist)
    if np.count_nonzero(~far) != int(result["n_samples"]):
        raise RuntimeError(f"deviation: {np.count_nonzero(~far)} samples within {maxdist} but MeshLab counted "
                           f"{result['n_samples']}")
    d[far] = np.inf
    return d


def _deviation(mean: float, rms: float, max_: float, samples: int, diagonal: float) -> Deviation:
    std = float(np.sqrt(max(rms * rms - mean * mean, 0.0)))
    return Deviation(mean=mean, rms=rms, max=max_, std=std, diagonal=diagonal, samples=samples)


def _face_extent(mesh: Mesh, axis: int, chunk: int = 1 << 20) -> tuple[np.ndarray, np.ndarray]:
    """(m,) float32 twice: each face's lowest and highest vertex coordinate along ``axis``, rounded
    outward, so that a test against them keeps at least the faces the float64 test would."""
    x = mesh.vertices[:, axis]
    low, high = np.empty(mesh.n_faces, np.float32), np.empty(mesh.n_faces, np.float32)
    for start in range(0, mesh.n_faces, chunk):  # a chunk at a time: no (m, 3) float64 copy
        corners = x[mesh.faces[start:start + chunk]]
        low[start:start + chunk] = _rounded(corners.min(axis=1), down=True)
        high[start:start + chunk] = _rounded(corners.max(axis=1), down=False)
    return low, high


def _rounded(values: np.ndarray, down: bool) -> np.ndarray:
    """``values`` (k,) float64 as float32, rounded down (or up) to the next float32."""
    near = values.astype(np.float32)
    if down:
        return np.where(near > values, np.nextafter(near, np.float32(-np.inf)), near)
    return np.where(near < values, np.nextafter(near, np.float32(np.inf)), near)


def _faces_reaching(extent: tuple[np.ndarray, np.ndarray], lo: float, hi: float) -> np.ndarray:
    """(m,) bool the faces whose extent along the axis (see :func:`_face_extent`) meets [lo, hi]."""
    low, high = extent
    lo32 = _rounded(np.array([lo]), down=True)[0]
    hi32 = _rounded(np.array([hi]), down=False)[0]
    return (high >= lo32) & (low <= hi32)


def _box_diagonal(vertices: np.ndarray, points: np.ndarray) -> float:
    """The diagonal of the box around ``vertices`` (n, 3) and ``points`` (p, 3), a little enlarged: no
    distance between one and the other exceeds it, even in MeshLab's float32."""
    lo = np.minimum(vertices.min(axis=0), points.min(axis=0))
    hi = np.maximum(vertices.max(axis=0), points.max(axis=0))
    return float(np.linalg.norm(hi - lo)) * 1.01


def deviation(level: Mesh, full: Mesh, samples: int | None = None) -> Deviation:
    """One-sided distance from ``level`` to ``full``: mean, RMS, max and standard deviation.

    samples : number of area-uniform samples on the level's faces (default: twice its faces, between
        100,000 and 400,000: the mean is then stable to about 1 %); its vertices are sampled too when
        there are at most 200,000 of them
    """
    return DeviationTarget(full).measure(level, samples)


def measure_lods(lods: list[Lod], progress=None) -> list[Lod]:
    """The same levels with their deviation to the first ("full") level filled in."""
    full = lods[0].mesh
    target = DeviationTarget(full)
    out = [Lod(lods[0].name, full, lods[0].method, lods[0].parameters,
               Deviation(0.0, 0.0, 0.0, 0.0, full.diagonal(), 0))]
    if target.in_slabs:  # every level measured slab by slab, each slab loaded once
        deviations = target.measure_many([lod.mesh for lod in lods[1:]])
        for lod, measured in zip(lods[1:], deviations):
            out.append(Lod(lod.name, lod.mesh, lod.method, lod.parameters, measured))
            if progress is not None:
                progress()
        return out
    for lod in lods[1:]:
        out.append(Lod(lod.name, lod.mesh, lod.method, lod.parameters, target.measure(lod.mesh)))
        if progress is not None:
            progress()
    return out
