"""GLB writer: one node per segment (node name = Segment.id), meshopt-compressed, quantised attributes.

Extensions used (all required): ``KHR_meshopt_compression`` (bufferViews compressed with meshoptimizer's
codecs; a fallback buffer without data gives the decoded sizes), ``KHR_mesh_quantization`` (positions
as uint16 grid coordinates under a root node whose scale/translation restore scan units; normals, when
the parts carry them, as normalised int8 through the octahedral filter (else the viewer computes them);
UVs as uint16 integers of a few bits; colours as normalised uint8 RGB(A) through the COLOR filter, which
stores them as YCoCg of ``COLOR_BITS`` bits: each channel comes back within one level of the scan's)
and, when textured, ``KHR_texture_transform`` (scales the integer UVs back to 0..1).

Layout (glTF 2.0, section 4.4 "GLB File Format Specification")::

    header  <III  magic b"glTF", version 2, total length
    chunk   <II   length, type b"JSON" | b"BIN\\0", then the chunk data padded to 4 bytes
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass

import meshopt
import numpy as np

from .geometry import Grid, Part

__all__ = ["MESHOPT", "COLOR_BITS", "GlbTexture", "encode_glb", "glb_chunks"]

MESHOPT = "KHR_meshopt_compression"
QUANTIZATION = "KHR_mesh_quantization"
TEXTURE_TRANSFORM = "KHR_texture_transform"

_HEADER = "<4sII"  # glTF 2.0 section 4.4.2
_CHUNK = "<I4s"  # section 4.4.3
_BYTE, _UNSIGNED_BYTE, _UNSIGNED_SHORT, _UNSIGNED_INT = 5120, 5121, 5123, 5125
COLOR_BITS = 8
"""Bits of the COLOR filter's YCoCg channels (8: at most one level off per RGB channel)."""
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963


@dataclass(frozen=True)
class GlbTexture:
    """An encoded image for the base colour: ``data`` bytes of ``mime`` ("image/jpeg" or "image/png")."""

    data: bytes
    mime: str


def _pad(data: bytes, fill: bytes = b"\0") -> bytes:
    return data + fill * (-len(data) % 4)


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
        self.binary += _pad(data)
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
    pos = writer.compressed_view(_padded(part.positions, 4).view(np.uint8), "ATTRIBUTES", _ARRAY_BUFFER)
    attributes = {"POSITION": writer.accessor(
        pos, _UNSIGNED_SHORT, n, "VEC3", min=part.positions.min(axis=0).tolist(),
        max=part.positions.max(axis=0).tolist())}
    if part.normals is not None:  # else the viewer computes them from the faces
        octa = meshopt.encode_filter_oct(_padded(part.normals, 4, 1.0), 4, 8)
        nrm = writer.compressed_view(octa, "ATTRIBUTES", _ARRAY_BUFFER, "OCTAHEDRAL")
        attributes["NORMAL"] = writer.accessor(nrm, _BYTE, n, "VEC3", normalized=True)
    if part.colors is not None:  # YCoCg through the COLOR filter: 30 % smaller, within one level of the RGB
        rgba = _padded(part.colors, 4, 255).astype(np.float32) / 255
        col = writer.compressed_view(meshopt.encode_filter_color(rgba, 4, COLOR_BITS), "ATTRIBUTES",
                                     _ARRAY_BUFFER, "COLOR")
        attributes["COLOR_0"] = writer.accessor(col, _UNSIGNED_BYTE, n, "VEC3", normalized=True)
    if part.uvs is not None:  # integers 0 .. 2**uv_bits - 1; the texture transform scales them back
        uv16 = np.rint(np.clip(part.uvs, 0.0, 1.0) * ((1 << uv_bits) - 1)).astype(np.uint16)
        uvs = writer.compressed_view(uv16.view(np.uint8).reshape(n, 4), "ATTRIBUTES", _ARRAY_BUFFER)
        attributes["TEXCOORD_0"] = writer.accessor(uvs, _UNSIGNED_SHORT, n, "VEC2")
    small = n <= 65535
    flat = part.indices.reshape(-1).astype(np.uint16 if small else np.uint32)
    idx = writer.compressed_view(flat, "TRIANGLES", _ELEMENT_ARRAY_BUFFER)
    indices = writer.accessor(idx, _UNSIGNED_SHORT if small else _UNSIGNED_INT, len(flat), "SCALAR")
    return {"attributes": attributes, "indices": indices, "material": material, "mode": 4}


def encode_glb(parts: list[Part], grid: Grid, *, texture: GlbTexture | None = None, name: str = "model",
               vertex_version: int = 1, uv_bits: int = 12) -> bytes:
    """A GLB holding ``parts`` under one root node (``name``) that maps grid coordinates to scan units.

    The material is explicit and matte (metallic 0, roughness 0.9, double-sided): base colour white times
    the vertex colours or ``texture``. ``vertex_version`` is meshoptimizer's vertex codec (1 needs the
    KHR extension; 0 is what EXT_meshopt_compression decoders read). UVs are ``uv_bits``-bit integers
    that ``KHR_texture_transform`` (scale 1 / (2**uv_bits - 1)) maps back to 0..1.
    """
    if not parts:
        raise ValueError("a GLB needs at least one part")
    writer = _Writer(vertex_version)
    pbr: dict = {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0, "roughnessFactor": 0.9}
    gltf: dict = {"asset": {"version": "2.0", "generator": "heritage-publisher"}}
    if texture is not None:
        image = writer.plain_view(texture.data)
        gltf["images"] = [{"bufferView": image, "mimeType": texture.mime}]
        gltf["samplers"] = [{"magFilter": 9729, "minFilter": 9987, "wrapS": 33071, "wrapT": 33071}]
        gltf["textures"] = [{"sampler": 0, "source": 0}]
        scale = 1.0 / ((1 << uv_bits) - 1)
        pbr["baseColorTexture"] = {"index": 0, "extensions": {TEXTURE_TRANSFORM: {"scale": [scale, scale]}}}
    gltf["materials"] = [{"name": "surface", "pbrMetallicRoughness": pbr, "doubleSided": True}]
    meshes, nodes = [], [{"name": name, "children": list(range(1, len(parts) + 1)),
                          "translation": [float(c) for c in grid.origin], "scale": [grid.step] * 3}]
    for part in parts:
        meshes.append({"name": part.segment.id, "primitives": [_primitive(writer, part, 0, uv_bits)]})
        nodes.append({"name": part.segment.id, "mesh": len(meshes) - 1,
                      "extras": {"segment": part.segment.id, "code": part.segment.code}})
    extensions = [MESHOPT, QUANTIZATION] + ([TEXTURE_TRANSFORM] if texture is not None else [])
    gltf.update({
        "extensionsUsed": extensions, "extensionsRequired": extensions,
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": nodes, "meshes": meshes,
        "accessors": writer.accessors, "bufferViews": writer.views,
        "buffers": [{"byteLength": len(writer.binary)},
                    {"byteLength": writer.fallback, "extensions": {MESHOPT: {"fallback": True}}}],
    })
    text = _pad(json.dumps(gltf, separators=(",", ":")).encode(), b" ")
    binary = bytes(writer.binary)
    total = struct.calcsize(_HEADER) + 2 * struct.calcsize(_CHUNK) + len(text) + len(binary)
    return b"".join([struct.pack(_HEADER, b"glTF", 2, total), struct.pack(_CHUNK, len(text), b"JSON"), text,
                     struct.pack(_CHUNK, len(binary), b"BIN\0"), binary])


def glb_chunks(data: bytes) -> tuple[dict, bytes]:
    """The JSON document and the binary chunk of a GLB (errors name the byte offset)."""
    magic, version, total = struct.unpack_from(_HEADER, data, 0)
    if magic != b"glTF" or version != 2:
        raise ValueError(f"offset 0: not a glTF 2 binary (magic {magic!r}, version {version})")
    if total != len(data):
        raise ValueError(f"offset 8: header says {total} bytes, the data has {len(data)}")
    offset, json_doc, binary = 12, None, b""
    while offset < total:
        length, kind = struct.unpack_from(_CHUNK, data, offset)
        body = data[offset + 8: offset + 8 + length]
        if kind == b"JSON":
            json_doc = json.loads(body)
        elif kind == b"BIN\0":
            binary = body
        offset += 8 + length
    if json_doc is None:
        raise ValueError("offset 12: no JSON chunk")
    return json_doc, binary
