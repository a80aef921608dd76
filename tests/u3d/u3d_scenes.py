"""Scene builders for the u3d tests (data the tests make themselves)."""

from __future__ import annotations

import io

import numpy as np

import u3d


def grid_mesh(k: int, *, normals=True, colors=True, uvs=False, seed=0) -> u3d.Mesh:
    """A (k+1)^2-vertex, 2k^2-face height field with optional attributes."""
    xs, ys = np.meshgrid(np.arange(k + 1), np.arange(k + 1))
    pos = np.c_[xs.ravel(), ys.ravel(), np.sin(xs.ravel() / 3.0)].astype(np.float32)
    i = np.arange(k * (k + 1)).reshape(k, k + 1)[:, :k].ravel()
    faces = np.r_[np.c_[i, i + 1, i + k + 1], np.c_[i + 1, i + k + 2, i + k + 1]]
    rng = np.random.default_rng(seed)
    nrm = None
    if normals:
        nrm = rng.normal(size=pos.shape).astype(np.float32)
        nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    col = rng.integers(0, 256, (len(pos), 4), dtype=np.uint8) if colors else None
    uv = rng.random((len(faces), 3, 2), dtype=np.float32) if uvs else None
    return u3d.Mesh(pos, faces, nrm, col, uv)


def png_bytes(size=(8, 4), mode="RGBA") -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.new(mode, size, (10, 20, 30, 40)[: len(mode)]).save(buf, "PNG")
    return buf.getvalue()


def jpeg_bytes(size=(16, 8), mode="RGB") -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.new(mode, size, 128 if mode == "L" else (200, 100, 50)).save(buf, "JPEG")
    return buf.getvalue()


def segmented_scene() -> u3d.Scene:
    """A group with two coloured segments and one textured segment."""
    return u3d.Scene(
        nodes=(
            u3d.Group("statue", metadata={"title": "Statue", "description": "Ünïcode – text"}),
            u3d.Model("head", grid_mesh(3), "vc", parent="statue", metadata={"name": "Kopf"}),
            u3d.Model("torso", grid_mesh(4, normals=False, seed=1), "vc", parent="statue"),
            u3d.Model("plinth", grid_mesh(2, colors=False, uvs=True), "tex", parent="statue",
                      transform=np.diag([2.0, 2.0, 2.0, 1.0]), visibility=1),
        ),
        shaders=(u3d.Shader("vc", "stone", vertex_colors=True), u3d.Shader("tex", "stone", texture="skin")),
        materials=(u3d.Material("stone", diffuse=(1.0, 0.5, 0.25)),),
        textures=(u3d.Texture("skin", png_bytes()),),
    )
