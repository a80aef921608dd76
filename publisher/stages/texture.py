"""Texture stage: a UV atlas per level of detail and colour baked from the full-resolution source.

:func:`unwrap` (xatlas, in :mod:`.atlas`) gives a level wedge UVs without touching its vertices, faces
or labels; :func:`bake` (MeshLab, in :mod:`.bake`) fills a texture from the source's vertex colours,
points or own texture; :func:`texture_mesh` does both. :func:`sample_texture` reads the texture back
at the vertices, for tests and the QA report ("baked texture matches the source colour").

How large a level's texture is: :func:`colour_samples` counts the colour the source holds (a value per
vertex, or the texels its charts cover), :func:`texture_size` turns that and the level's face count
into a power-of-two edge (``benchmarks/texture.py`` measures colour error and bytes against both), and
:func:`keeps_vertex_colour` says when a level's own vertices already carry the colour.
"""

from __future__ import annotations

import math

import numpy as np

from ..model import Mesh
from .atlas import unwrap
from .bake import bake, coverage, dilate, rasterise, sample_image, sample_texture, source_attribute

__all__ = ["unwrap", "bake", "sample_texture", "texture_mesh", "colour_error", "colour_samples",
           "texture_size", "keeps_vertex_colour", "coverage", "dilate", "rasterise", "sample_image",
           "source_attribute"]


def colour_samples(source: Mesh) -> int:
    """How many colour values ``source`` holds over its surface: the texels its UV charts cover when it
    is textured (see :func:`source_attribute`), else its vertices (one colour each)."""
    if source_attribute(source) == "Texture Color":
        width, height = source.texture.size
        return int(np.count_nonzero(coverage(source.uvs, width, height)))
    return int(source.n_vertices)


def texture_size(faces: int, samples: int, *, texels_per_sample: float, texels_per_face: tuple[float, float],
                 smallest: int, largest: int) -> int:
    """Edge in pixels of the square texture baked for a level of ``faces`` faces from a source of
    ``samples`` colour values (:func:`colour_samples`).

    The image is to hold ``texels_per_sample`` texels per source colour value (more only repeats the
    source's own colour), kept within ``texels_per_face`` = (low, high) texels per face of the level
    (low: every triangle and its chart gutter gets room; high: a level of few faces is not dwarfed by
    its image). The edge is the power of two nearest to the square root of that count (in log scale),
    then clamped to [``smallest``, ``largest``].
    """
    low, high = texels_per_face
    texels = min(max(texels_per_sample * samples, low * faces), high * faces)
    edge = 2 ** round(math.log2(max(texels, 1.0)) / 2)
    return int(min(max(edge, smallest), largest))


def keeps_vertex_colour(vertices: int, samples: int, share: float) -> bool:
    """True when a level of ``vertices`` vertices holds at least ``share`` of the source's ``samples``
    colour values itself: its per-vertex colour then shows nearly what a texture would, in fewer bytes."""
    return vertices >= share * samples


def texture_mesh(mesh: Mesh, source: Mesh, *, size: int = 2048, padding: int = 4,
                 max_chart_area_fraction: float = 0.01, max_chart_faces: int | None = 1000,
                 max_distance: float = 0.02, stats: dict | None = None, index=None) -> Mesh:
    """``mesh`` with wedge UVs and a ``size`` x ``size`` texture baked from ``source``.

    mesh : a level of detail (its vertices, faces, colours and labels are kept; per-vertex colour stays
        available as the alternative to the texture)
    source : the full-resolution colour (vertex-coloured mesh, coloured point cloud or textured mesh)
    size, padding : texture size and chart padding in texels
    max_chart_area_fraction, max_chart_faces : chart size bounds (see :func:`unwrap`)
    max_distance : colour search radius as a fraction of the source diagonal (see :func:`bake`)
    stats : if given, filled with the atlas statistics
    index : a point cloud ``source``'s k-d tree (``scipy.spatial.cKDTree``), shared by many levels
    """
    unwrapped = unwrap(mesh, resolution=size, padding=padding,
                       max_chart_area_fraction=max_chart_area_fraction, max_chart_faces=max_chart_faces,
                       stats=stats)
    texture = bake(unwrapped, source, size=size, padding=padding, max_distance=max_distance, index=index)
    return unwrapped.with_(texture=texture)


def colour_error(mesh: Mesh, reference: np.ndarray) -> float:
    """Mean absolute difference (0-255 scale) of the RGB texture colour at the vertices to ``reference``.

    reference : (n, 3|4) uint8 colours per vertex of ``mesh`` (only RGB is compared)
    """
    sampled = sample_texture(mesh)[:, :3].astype(np.float64)
    used = np.zeros(mesh.n_vertices, bool)
    used[mesh.faces.reshape(-1)] = True
    return float(np.abs(sampled[used] - np.asarray(reference)[used, :3]).mean())
