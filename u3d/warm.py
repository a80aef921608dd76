"""Compile every u3d kernel into the cache (``python -m u3d warm``, run by ``make setup``).

Each step encodes or decodes a tiny scene through the public functions, so every kernel is
compiled for exactly the argument types real meshes give it (the public functions convert
their inputs to fixed dtypes first); numba keeps the machine code in :func:`u3d.cache.cache_dir`.
On a warm cache every step only loads it.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator

import numpy as np

from .pieces import split_compact
from .progressive import Progressive
from .reader import decode
from .scene import Material, Mesh, Model, Scene, Shader
from .writer import encode

__all__ = ["steps", "warm"]


def _grid(k: int = 6) -> Mesh:
    """A (k + 1)^2-vertex height field with normals, 8-bit colours and per-corner UVs."""
    xs, ys = np.meshgrid(np.arange(k + 1.0), np.arange(k + 1.0))
    pos = np.c_[xs.ravel(), ys.ravel(), np.sin(xs.ravel()) * np.cos(ys.ravel())].astype(np.float32) * 0.1
    i = np.arange(k * (k + 1)).reshape(k, k + 1)[:, :k].ravel()
    faces = np.r_[np.c_[i, i + 1, i + k + 1], np.c_[i + 1, i + k + 2, i + k + 1]]
    normals = np.tile(np.array([0, 0, 1], np.float32), (len(pos), 1))
    colors = np.c_[(pos[:, :3] * 2000).astype(np.int64) % 256, np.full(len(pos), 255)].astype(np.uint8)
    uvs = (pos[:, :2] / pos[:, :2].max())[faces].astype(np.float32)
    return Mesh(pos, faces, normals, colors, uvs)


def _scene(mesh: Mesh) -> Scene:
    return Scene((Model("m", mesh, "s"),), (Shader("s", "mat", vertex_colors=mesh.colors is not None),),
                 (Material("mat"),))


def steps() -> Iterator[tuple[str, Callable[[], object]]]:
    """(what, function) for every kind of encode and decode the package does."""
    g = _grid()
    geometry = Mesh(g.positions, g.faces)
    step = Progressive(2.0**-10)
    variants = {
        "base mesh, normals and colours": (Mesh(g.positions, g.faces, g.normals, g.colors), None),
        "base mesh, UVs": (Mesh(g.positions, g.faces, uvs=g.uvs), None),
        "progressive": (geometry, step),
        "progressive, colours": (Mesh(g.positions, g.faces, colors=g.colors), step),
        "progressive, UVs": (Mesh(g.positions, g.faces, uvs=g.uvs), step),
        "progressive, colours and UVs": (Mesh(g.positions, g.faces, colors=g.colors, uvs=g.uvs), step),
    }
    for what, (mesh, progressive) in variants.items():
        yield f"encode {what}", lambda mesh=mesh, progressive=progressive: encode(_scene(mesh),
                                                                                  progressive=progressive)
        yield f"decode {what}", lambda mesh=mesh, progressive=progressive: decode(
            encode(_scene(mesh), progressive=progressive))
    yield "encode plain profile", lambda: encode(_scene(geometry), no_compression=True)
    yield "split into pieces", lambda: split_compact(geometry, 16)


def warm(report: Callable[[str], None] | None = None) -> float:
    """Run every step; report(line) gets one line per step with its seconds. Returns the total seconds."""
    total = 0.0
    for what, fn in steps():
        t = time.perf_counter()
        fn()
        dt = time.perf_counter() - t
        total += dt
        if report is not None:
            report(f"{dt:8.2f} s  {what}")
    return total
