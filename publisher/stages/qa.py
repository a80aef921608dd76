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

__all__ = ["deviation", "measure_lods", "DeviationTarget", "surface_samples"]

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


class DeviationTarget:
    """The full mesh loaded into MeshLab once, to measure many levels against it."""

    def __init__(self, full: Mesh) -> None:
        self.diagonal = full.diagonal()
        self._ms = meshset(full.with_(colors=None, uvs=None, texture=None))

    def measure(self, level: Mesh, samples: int | None = None) -> Deviation:
        """One-sided distance from ``level`` to the full mesh (see :func:`deviation`)."""
        samples = int(samples or np.clip(2 * level.n_faces, 100_000, 400_000))
        points = surface_samples(level, samples)
        if level.n_vertices <= 200_000:
            points = np.concatenate([level.vertices, points])
        ms = self._ms
        ms.add_mesh(to_pymeshlab(Mesh(points)))
        level_id = ms.current_mesh_id()
        try:
            # every vertex of the sample cloud, no random choice of MeshLab's own
            result = ms.get_hausdorff_distance(sampledmesh=level_id, targetmesh=0, samplevert=True,
                                               sampleface=False, samplenum=len(points),
                                               maxdist=pymeshlab.PercentageValue(100))
        finally:
            ms.set_current_mesh(level_id)
            ms.delete_current_mesh()
        mean, rms = float(result["mean"]), float(result["RMS"])
        std = float(np.sqrt(max(rms * rms - mean * mean, 0.0)))
        return Deviation(mean=mean, rms=rms, max=float(result["max"]), std=std, diagonal=self.diagonal,
                         samples=int(result["n_samples"]))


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
    for lod in lods[1:]:
        out.append(Lod(lod.name, lod.mesh, lod.method, lod.parameters, target.measure(lod.mesh)))
        if progress is not None:
            progress()
    return out
