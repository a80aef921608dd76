"""Optional layout and quantisation of a mesh before encoding, for a smaller compressed file.

Each returns a new :class:`u3d.Mesh` that draws the same surface; none is applied by ``encode``.
The base mesh stores positions, normals and colours as plain F32 (clause 9.6.1.2), so what
Flate can squeeze out of them depends on how many distinct bit patterns they hold.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .pieces import first_use
from .scene import Mesh

__all__ = ["power_of_two_step", "snap_positions", "snap_normals", "first_use_order"]


def power_of_two_step(step: float) -> float:
    """The largest power of two not above step: a grid at least as fine, exact in binary."""
    return float(2.0 ** np.floor(np.log2(step)))


def snap_positions(mesh: Mesh, step: float) -> Mesh:
    """Round positions to multiples of ``step`` (use :func:`power_of_two_step` of the scan's real
    precision: multiples of a power of two are exact in F32 and end in zero bits).
    """
    p = np.asarray(mesh.positions, dtype=np.float64)
    return dataclasses.replace(mesh, positions=(np.round(p / step) * step).astype(np.float32))


def snap_normals(mesh: Mesh, bits: int = 10) -> Mesh:
    """Round each normal component to ``bits`` fractional bits and renormalise to that grid."""
    if mesh.normals is None:
        return mesh
    n = np.asarray(mesh.normals, dtype=np.float64)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
    scale = float(1 << bits)
    return dataclasses.replace(mesh, normals=(np.round(n * scale) / scale).astype(np.float32))


def first_use_order(mesh: Mesh) -> Mesh:
    """Renumber vertices in the order the faces first use them (unused ones go last), so that
    neighbouring faces name nearby indices and the vertex arrays follow the surface."""
    faces = np.asarray(mesh.faces, dtype=np.int64)
    n = int(np.shape(mesh.positions)[0])
    used, local = first_use(faces, n)
    unused = np.setdiff1d(np.arange(n), used, assume_unique=True)
    order = np.concatenate([used, unused])  # new -> old
    pick = lambda a: None if a is None else np.asarray(a)[order]  # noqa: E731
    return Mesh(pick(mesh.positions), local, pick(mesh.normals), pick(mesh.colors), mesh.uvs)
