"""Slabs: a large mesh cut across its longest axis into pieces MeshLab can hold one at a time.

MeshLab holds over a hundred bytes per face of a loaded mesh and a few hundred while it decimates one
(benchmarks/meshlab_memory.py), so a survey-size surface of 20 million faces would need about 8 GB in
one filter call. The stages that run MeshLab on the full surface (decimation, the deviation measurement)
give it slabs of at most :data:`SLAB_FACES` faces instead: the planes across the longest axis of the
bounding box sit at quantiles of the faces' centroids, so the slabs hold the same number of faces
whatever the shape. ``shift`` moves every plane by a fraction of a slab, so that levels decimated one
from the other (the cascade) are cut in different places and no border is kept twice.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model import Mesh

__all__ = ["SLAB_FACES", "Slabs", "slabs_of", "piece"]

SLAB_FACES = 2_000_000
"""The most faces MeshLab is given at once by the stages that cut the full surface into slabs."""


@dataclass(frozen=True)
class Slabs:
    """The slabs of a mesh: ``planes`` (k,) float64 ascending positions along ``axis`` between
    neighbouring slabs (k + 1 slabs, the outer two open), ``face_slab`` (m,) int32 each face's slab
    (by its centroid)."""

    axis: int
    planes: np.ndarray
    face_slab: np.ndarray

    @property
    def count(self) -> int:
        return len(self.planes) + 1

    def of_points(self, points: np.ndarray) -> np.ndarray:
        """(n,) int32 the slab of each of ``points`` (n, 3)."""
        return np.searchsorted(self.planes, points[:, self.axis], side="right").astype(np.int32)

    def bounds(self, slab: int) -> tuple[float, float]:
        """(lo, hi) of ``slab`` along the axis (-inf / inf at the outer sides)."""
        lo = -math.inf if slab == 0 else float(self.planes[slab - 1])
        hi = math.inf if slab == len(self.planes) else float(self.planes[slab])
        return lo, hi


def slabs_of(mesh: Mesh, max_faces: int = SLAB_FACES, shift: float = 0.0) -> Slabs | None:
    """The slabs of ``mesh`` holding at most about ``max_faces`` faces each, or None when the whole
    mesh is no larger than that.

    shift : 0 puts the planes at the centroids' quantiles k / n (n slabs); 0 < shift < 1 at
        (k + shift) / n (n + 1 slabs, the outer two smaller)."""
    if mesh.n_faces <= max_faces:
        return None
    count = math.ceil(mesh.n_faces / max_faces)
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    axis = int(np.argmax(hi - lo))
    centre = mesh.vertices[mesh.faces, axis].mean(axis=1)
    quantiles = (np.arange(1, count) if shift == 0 else np.arange(count) + shift) / count
    planes = np.unique(np.quantile(centre, quantiles))
    return Slabs(axis, planes, np.searchsorted(planes, centre, side="right").astype(np.int32))


def piece(mesh: Mesh, chosen: np.ndarray) -> Mesh:
    """The faces ``chosen`` (m,) bool of ``mesh`` with their own copies of the vertices they use (in the
    same order), the vertices' colours, normals and scalars and the faces' labels."""
    faces = mesh.faces[chosen]
    used = np.zeros(mesh.n_vertices, bool)
    used[faces] = True
    index = np.cumsum(used, dtype=np.int32) - 1
    return Mesh(vertices=mesh.vertices[used], faces=index[faces],
                colors=None if mesh.colors is None else mesh.colors[used],
                normals=None if mesh.normals is None else mesh.normals[used], labels=mesh.labels[chosen],
                vertex_scalars={name: values[used] for name, values in mesh.vertex_scalars.items()})
