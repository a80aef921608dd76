"""The points an octree depth can use: a spatially even subsample of a cloud for screened Poisson.

Poisson's octree has cells of ``POISSON_SCALE * extent / 2**depth`` at its finest level; more points than
one or two per such cell add time and memory (the solver holds every point) but no detail the surface
can show. The subsample keeps one point per cell of a grid of the leaf cells' size (:data:`CELLS_PER_LEAF`
per leaf edge; the first point of the file in each grid cell, so it is the same in every run); where
the cloud is sparser than that, every point is kept.

The noise the dropped points would have averaged out is taken out after Poisson: the refinement onto the
cloud fits every point (:mod:`.refine`), and the trim, colour and the coverage figure use the full cloud
through one spatial index. On the sample column at the density's depth, Poisson on 60 % of the points
gives the same faces and the same distance to the noise-free surface (benchmarks/RESULTS.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["POISSON_SCALE", "CELLS_PER_LEAF", "PoissonSample", "leaf_size", "even_subsample",
           "poisson_sample"]

POISSON_SCALE = 1.1
"""MeshLab's screened Poisson builds its cube this many times the bounding box's largest side (the
filter's ``scale`` default)."""

CELLS_PER_LEAF = 1
"""Subsample grid cells along a finest octree cell's edge (1: one point per leaf-sized cell)."""

CHUNK = 4_000_000
"""Points turned into grid keys at once (bounds the temporary float arrays)."""


@dataclass(frozen=True)
class PoissonSample:
    """Which points screened Poisson is given, and why.

    indices : (k,) int64 sorted indices into the cloud, or None for every point
    cell : edge of the subsample's grid cells (scan units)
    reason : one sentence for the report
    """

    indices: np.ndarray | None
    cell: float
    reason: str

    def count(self, total: int) -> int:
        return total if self.indices is None else len(self.indices)


def leaf_size(extent: float, depth: int) -> float:
    """Edge of screened Poisson's finest octree cells for a cloud whose largest side is ``extent``."""
    return POISSON_SCALE * extent / 2**depth


def even_subsample(points: np.ndarray, cell: float) -> np.ndarray:
    """(k,) int64 sorted indices: the first point (in ``points``' order) in each occupied cube of edge
    ``cell`` of a grid anchored at the points' lower corner.

    points : (n, 3) float64. Memory: about 24 bytes per point besides ``points`` (the keys and their sort).
    """
    lo = points.min(axis=0)
    counts = np.floor((points.max(axis=0) - lo) / cell).astype(np.int64) + 1
    if np.prod(counts.astype(float)) >= 2.0**63:
        raise ValueError(f"a grid of {counts.tolist()} cells has too many cells for 64-bit keys")
    keys = np.empty(len(points), np.int64)
    for start in range(0, len(points), CHUNK):
        part = np.floor((points[start:start + CHUNK] - lo) / cell).astype(np.int64)
        np.minimum(part, counts - 1, out=part)
        keys[start:start + CHUNK] = (part[:, 0] * counts[1] + part[:, 1]) * counts[2] + part[:, 2]
    order = np.argsort(keys, kind="stable")  # stable: the first point of each cell comes first
    sorted_keys = keys[order]
    del keys
    first = np.ones(len(order), bool)
    first[1:] = sorted_keys[1:] != sorted_keys[:-1]
    return np.sort(order[first])


def poisson_sample(points: np.ndarray, depth: int) -> PoissonSample:
    """The subsample of ``points`` (n, 3) float64 that screened Poisson at ``depth`` is given."""
    extent = float(np.ptp(points, axis=0).max())
    cell = leaf_size(extent, depth) / CELLS_PER_LEAF
    keep = even_subsample(points, cell)
    n = len(points)
    if len(keep) >= 0.95 * n:
        return PoissonSample(None, cell, f"every point: the cloud is no denser than depth {depth} can use "
                                         f"(one point per {cell:.3g} cell would keep {len(keep):,} of {n:,})")
    return PoissonSample(keep, cell, f"{len(keep):,} of {n:,} points, one per {cell:.3g} cell (depth "
                                     f"{depth}'s finest cells): the points that depth can use")
