"""The page's meshopt GLB: one node per segment (node name = Segment.id), meshopt-compressed, quantised
attributes, in the layout of :mod:`.page_glb`.

Extensions used (all required): ``KHR_meshopt_compression`` (bufferViews compressed with meshoptimizer's
codecs; a fallback buffer without data gives the decoded sizes), ``KHR_mesh_quantization`` (positions
as uint16 grid coordinates under a root node whose scale/translation restore scan units; normals, when
the parts carry them, as normalised int8 through the octahedral filter (else the viewer computes them);
UVs as uint16 integers of a few bits; colours as normalised uint8 RGB(A) through the COLOR filter, which
stores them as YCoCg of ``COLOR_BITS`` bits: each channel comes back within one level of the scan's)
and, when textured, ``KHR_texture_transform`` (scales the integer UVs back to 0..1). The container
is :mod:`publisher.gltf_container`'s.
"""

from __future__ import annotations

import meshopt
import numpy as np

from ...gltf_container import (
    ARRAY_BUFFER,
    BYTE,
    ELEMENT_ARRAY_BUFFER,
    TRIANGLES,
    UNSIGNED_BYTE,
    UNSIGNED_INT,
    UNSIGNED_SHORT,
    pack_glb,
    pad,
)
from .geometry import Grid, Part
from .page_glb import GlbTexture, page_document

__all__ = ["MESHOPT", "COLOR_BITS", "encode_meshopt_glb"]

MESHOPT = "KHR_meshopt_compression"
QUANTIZATION = "KHR_mesh_quantization"
TEXTURE_TRANSFORM = "KHR_texture_transform"

COLOR_BITS = 8
"""Bits of the COLOR filter's YCoCg channels (8: at most one level off per RGB channel)."""


class _Writer:
    """Collects compressed bufferViews in buffer 0 and their decoded sizes in the fallback buffer 1."""

    def __init__(self, vertex_version: int) -> None:
        self.binary = bytearray()
        self.fallback = 0
        self.views: list[dict] = []
        self.accessors: list[dict] = []
        self.vertex_version = vertex_version

    def _raw(self, data: bytes) -> int:
        offset = len(self.binary)
        self.binary += pad(data)
        return offset

    def plain_view(self, data: bytes) -> int:
        self.views.append({"buffer": 0, "byteOffset": self._raw(data), "byteLength": len(data)})
        return len(self.views) - 1

    def compressed_view(self, rows: np.ndarray, mode: str, target: int, filter: str = "NONE") -> int:
        """A bufferView of ``rows`` ((count, stride) bytes, or (count,) indices) compressed by ``mode``."""
        rows = np.ascontiguousarray(rows)
        count = len(rows)
        stride = rows.nbytes // count
        if mode == "ATTRIBUTES":
            packed = meshopt.encode_vertex_buffer_level(rows, 2, self.vertex_version)
        else:
            packed = meshopt.encode_gltf_buffer(rows, mode)
        ext = {"buffer": 0, "byteOffset": self._raw(packed), "byteLength": len(packed), "byteStride": stride,
               "count": count, "mode": mode}
        if filter != "NONE":
            ext["filter"] = filter
        view = {"buffer": 1, "byteOffset": self.fallback, "byteLength": rows.nbytes, "target": target,
                "extensions": {MESHOPT: ext}}
        if mode == "ATTRIBUTES":
            view["byteStride"] = stride
        self.fallback += (rows.nbytes + 3) // 4 * 4
        self.views.append(view)
        return len(self.views) - 1

    def accessor(self, view: int, component: int, count: int, kind: str, normalized: bool = False,
                 **extra) -> int:
        acc = {"bufferView": view, "componentType": component, "count": count, "type": kind, **extra}
        if normalized:
            acc["normalized"] = True
        self.accessors.append(acc)
        return len(self.accessors) - 1


def _padded(values: np.ndarray, width: int, fill=0) -> np.ndarray:
    out = np.full((len(values), width), fill, dtype=values.dtype)
    out[:, : values.shape[1]] = values
    return out


def _primitive(writer: _Writer, part: Part, material: int, uv_bits: int) -> dict:
    n = len(part.positions)
    pos = writer.compressed_view(_padded(part.positions, 4).view(np.uint8), "ATTRIBUTES", ARRAY_BUFFER)
    attributes = {"POSITION": writer.accessor(
        pos, UNSIGNED_SHORT, n, "VEC3", min=part.positions.min(axis=0).tolist(),
        max=part.positions.max(axis=0).tolist())}
    if part.normals is not None:  # else the viewer computes them from the faces
        octa = meshopt.encode_filter_oct(_padded(part.normals, 4, 1.0), 4, 8)
        nrm = writer.compressed_view(octa, "ATTRIBUTES", ARRAY_BUFFER, "OCTAHEDRAL")
        attributes["NORMAL"] = writer.accessor(nrm, BYTE, n, "VEC3", normalized=True)
    if part.colors is not None:  # YCoCg through the COLOR filter: 30 % smaller, within one level of the RGB
        rgba = _padded(part.colors, 4, 255).astype(np.float32) / 255
        col = writer.compressed_view(meshopt.encode_filter_color(rgba, 4, COLOR_BITS), "ATTRIBUTES",
                                     ARRAY_BUFFER, "COLOR")
        attributes["COLOR_0"] = writer.accessor(col, UNSIGNED_BYTE, n, "VEC3", normalized=True)
    if part.uvs is not None:  # integers 0 .. 2**uv_bits - 1; the texture transform scales them back
        uv16 = np.rint(np.clip(part.uvs, 0.0, 1.0) * ((1 << uv_bits) - 1)).astype(np.uint16)
        uvs = writer.compressed_view(uv16.view(np.uint8).reshape(n, 4), "ATTRIBUTES", ARRAY_BUFFER)
        attributes["TEXCOORD_0"] = writer.accessor(uvs, UNSIGNED_SHORT, n, "VEC2")
    small = n <= 65535
    flat = part.indices.reshape(-1).astype(np.uint16 if small else np.uint32)
    idx = writer.compressed_view(flat, "TRIANGLES", ELEMENT_ARRAY_BUFFER)
    indices = writer.accessor(idx, UNSIGNED_SHORT if small else UNSIGNED_INT, len(flat), "SCALAR")
    return {"attributes": attributes, "indices": indices, "material": material, "mode": TRIANGLES}


def encode_meshopt_glb(parts: list[Part], grid: Grid, *, texture: GlbTexture | None = None,
                       name: str = "model", vertex_version: int = 1, uv_bits: int = 12) -> bytes:
    """A GLB holding ``parts`` under one root node (``name``) that maps grid coordinates to scan units.

    The material is :mod:`.page_glb`'s, with ``texture`` when given. ``vertex_version`` is
    meshoptimizer's vertex codec (1 needs the KHR extension; 0 is what EXT_meshopt_compression decoders
    read). UVs are ``uv_bits``-bit integers that ``KHR_texture_transform`` (scale 1 / (2**uv_bits - 1))
    maps back to 0..1.
    """
    writer = _Writer(vertex_version)
    image = texture_info = None
    if texture is not None:
        image = writer.plain_view(texture.data), texture.mime
        scale = 1.0 / ((1 << uv_bits) - 1)
        texture_info = {"index": 0, "extensions": {TEXTURE_TRANSFORM: {"scale": [scale, scale]}}}
    primitives = [_primitive(writer, part, 0, uv_bits) for part in parts]
    extensions = [MESHOPT, QUANTIZATION] + ([TEXTURE_TRANSFORM] if texture is not None else [])
    gltf = page_document(parts, primitives, grid, name=name, extensions=extensions, image=image,
                         texture_info=texture_info)
    gltf.update({
        "accessors": writer.accessors, "bufferViews": writer.views,
        "buffers": [{"byteLength": len(writer.binary)},
                    {"byteLength": writer.fallback, "extensions": {MESHOPT: {"fallback": True}}}],
    })
    return pack_glb(gltf, bytes(writer.binary))
