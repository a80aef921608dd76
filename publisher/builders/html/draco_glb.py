"""The page's Draco GLB: one node per segment (node name = Segment.id), one ``KHR_draco_mesh_compression``
primitive each (DracoPy, Google's encoder, edgebreaker at ``level``), in the layout of :mod:`.page_glb` (as
:mod:`.meshopt_glb`'s). Positions are the shared :class:`.geometry.Grid` coordinates, handed to Draco as
integers with quantisation origin 0 and range ``2**bits - 1``: Draco's quantiser then keeps every
coordinate exactly, and segments still meet without cracks. Colours are uint8, UVs Draco's ``uv_bits``-bit
quantised floats (so no ``KHR_texture_transform``), normals Draco's octahedral ``normal_bits`` bits when
the parts carry them (html.normals = "stored"), else left out, as with ``normal_bits=0``: the viewer then
computes them over the whole level, its parts' vertices welded by grid point, so UV seams and segment
borders shade as with stored normals (leaving them out saves 10-15 % of Draco's geometry: nefertiti 164 ->
141 KB, bali mask 340 -> 304 KB gzip + base64).

Accessors of Draco primitives have no bufferView (glTF 2.0 + KHR_draco_mesh_compression): their counts
are what the decoder produces, so each encoded segment is decoded once here to read them (edgebreaker
may split a non-manifold vertex in two; faces are never dropped).
"""

from __future__ import annotations

import DracoPy
import numpy as np

from ...gltf_container import DRACO, FLOAT, TRIANGLES, UNSIGNED_BYTE, UNSIGNED_INT, UNSIGNED_SHORT, pack_glb, pad
from .geometry import Grid, Part
from .page_glb import GlbTexture, page_document

__all__ = ["DRACO", "encode_draco_glb"]

# DracoPy's attribute types (draco::GeometryAttribute::Type) -> glTF attribute names
_NAMES = {0: "POSITION", 1: "NORMAL", 2: "COLOR_0", 3: "TEXCOORD_0"}


def _encode_part(part: Part, grid: Grid, level: int, uv_bits: int, normal_bits: int) -> bytes:
    kwargs: dict = {}
    if part.colors is not None:
        kwargs["colors"] = np.ascontiguousarray(part.colors, np.uint8)
    if part.uvs is not None:
        kwargs.update(tex_coord=np.clip(part.uvs, 0.0, 1.0).astype(np.float64), tex_coord_quantization_bits=uv_bits)
    if normal_bits and part.normals is not None:
        kwargs.update(normals=part.normals.astype(np.float64), normal_quantization_bits=normal_bits)
    top = (1 << grid.bits) - 1
    return DracoPy.encode(part.positions.astype(np.float64), part.indices.astype(np.uint32),
                          quantization_bits=grid.bits, compression_level=level, quantization_range=float(top),
                          quantization_origin=[0.0, 0.0, 0.0], **kwargs)


def _primitive(blob: bytes, view: int, accessors: list[dict], material: int) -> dict:
    decoded = DracoPy.decode(blob)
    n = len(decoded.points)
    attributes, ids = {}, {}
    for attr in sorted(decoded.attributes, key=lambda a: a["attribute_type"]):
        name = _NAMES[attr["attribute_type"]]
        width = int(attr["num_components"])
        acc: dict = {"componentType": FLOAT, "count": n, "type": f"VEC{width}"}
        if name == "POSITION":
            acc.update(min=decoded.points.min(axis=0).tolist(), max=decoded.points.max(axis=0).tolist())
        elif name == "COLOR_0":
            acc.update(componentType=UNSIGNED_BYTE, normalized=True)
        accessors.append(acc)
        attributes[name] = len(accessors) - 1
        ids[name] = int(attr["unique_id"])
    accessors.append({"componentType": UNSIGNED_SHORT if n <= 65535 else UNSIGNED_INT,
                      "count": int(decoded.faces.size), "type": "SCALAR"})
    return {"attributes": attributes, "indices": len(accessors) - 1, "material": material, "mode": TRIANGLES,
            "extensions": {DRACO: {"bufferView": view, "attributes": ids}}}


def encode_draco_glb(parts: list[Part], grid: Grid, *, texture: GlbTexture | None = None, name: str = "model",
                     level: int = 10, uv_bits: int = 12, normal_bits: int = 8) -> bytes:
    """A GLB holding ``parts`` as Draco primitives under one root node (``name``) mapping grid
    coordinates to scan units; the material is :mod:`.page_glb`'s. Deterministic bytes."""
    binary = bytearray()
    views: list[dict] = []
    accessors: list[dict] = []

    def view_of(data: bytes) -> int:
        views.append({"buffer": 0, "byteOffset": len(binary), "byteLength": len(data)})
        binary.extend(pad(data))
        return len(views) - 1

    image = None if texture is None else (view_of(texture.data), texture.mime)
    primitives = []
    for part in parts:
        blob = _encode_part(part, grid, level, uv_bits, normal_bits)
        primitives.append(_primitive(blob, view_of(blob), accessors, 0))
    gltf = page_document(parts, primitives, grid, name=name, extensions=[DRACO], image=image,
                         texture_info={"index": 0})
    gltf.update({"accessors": accessors, "bufferViews": views, "buffers": [{"byteLength": len(binary)}]})
    return pack_glb(gltf, bytes(binary))
