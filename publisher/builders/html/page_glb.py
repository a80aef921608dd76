"""What the page's two GLBs (:mod:`.meshopt_glb` and :mod:`.draco_glb`) share, so the viewer and the reader
twin (:mod:`.glb_read`) treat both codecs alike: one root node (the level's name) whose scale and
translation map the shared :class:`.geometry.Grid` coordinates to scan units, a child node and mesh per
segment (named by the segment id, ``extras`` segment/code), and one explicit matte material (metallic 0,
roughness 0.9, double-sided: base colour white times the vertex colours or the texture).
"""

from __future__ import annotations

from dataclasses import dataclass

from ...gltf_container import ASSET, texture_entries
from .geometry import Grid, Part

__all__ = ["GlbTexture", "page_document"]


@dataclass(frozen=True)
class GlbTexture:
    """An encoded image for the base colour: ``data`` bytes of ``mime`` ("image/jpeg" or "image/png")."""

    data: bytes
    mime: str


def page_document(parts: list[Part], primitives: list[dict], grid: Grid, *, name: str, extensions: list[str],
                  image: tuple[int, str] | None = None, texture_info: dict | None = None) -> dict:
    """The glTF document of a page GLB but for its ``accessors``, ``bufferViews`` and ``buffers`` (the
    codec's, added by the caller after it, in that order): ``primitives[i]`` is ``parts[i]``'s (material 0),
    ``extensions`` are used and required, ``image`` the (bufferView, mime type) of the texture with
    ``texture_info`` its ``baseColorTexture`` object."""
    if not parts:
        raise ValueError("a GLB needs at least one part")
    pbr: dict = {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0, "roughnessFactor": 0.9}
    gltf: dict = {"asset": dict(ASSET)}
    if image is not None:
        gltf.update(texture_entries(*image))
        pbr["baseColorTexture"] = texture_info
    gltf["materials"] = [{"name": "surface", "pbrMetallicRoughness": pbr, "doubleSided": True}]
    meshes, nodes = [], [{"name": name, "children": list(range(1, len(parts) + 1)),
                          "translation": [float(c) for c in grid.origin], "scale": [grid.step] * 3}]
    for part, primitive in zip(parts, primitives):
        meshes.append({"name": part.segment.id, "primitives": [primitive]})
        nodes.append({"name": part.segment.id, "mesh": len(meshes) - 1,
                      "extras": {"segment": part.segment.id, "code": part.segment.code}})
    gltf.update({"extensionsUsed": extensions, "extensionsRequired": extensions,
                 "scene": 0, "scenes": [{"nodes": [0]}], "nodes": nodes, "meshes": meshes})
    return gltf
