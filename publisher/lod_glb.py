"""``lods/<level>.glb``: a level of detail as plain glTF 2.0 binary, for archives and other software.

No extension is required (unlike the HTML page's meshopt GLB): float32 positions relative to the
scan's origin under a root node whose float64 ``translation`` restores the scan's coordinates, per-vertex
colour as normalised uint8 ``COLOR_0``, wedge UVs as float32 ``TEXCOORD_0`` with the texture embedded
(the input's own JPEG or PNG bytes when the level still has them, else the PNG beside the PLY), uint32
indices; one child node (and mesh) per segment, named by the segment id, with the segment's
name and metadata in ``extras``. Any glTF reader opens it (tests read it back with ``publisher.ingest``).

Layout (glTF 2.0, section 4.4 "GLB File Format Specification")::

    header  <4sII  magic b"glTF", version 2, total length
    chunk   <I4s   length, type b"JSON" | b"BIN\\0", then the chunk data padded to 4 bytes
"""

from __future__ import annotations

import json
import struct

import numpy as np

from .model import Lod, Segment

__all__ = ["encode_lod_glb"]

_HEADER = "<4sII"  # section 4.4.2
_CHUNK = "<I4s"  # section 4.4.3
_UNSIGNED_BYTE, _UNSIGNED_INT, _FLOAT = 5121, 5125, 5126
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963


class _Buffer:
    """Buffer 0 of the GLB: bufferViews and accessors appended in order, each view 4-byte aligned."""

    def __init__(self) -> None:
        self.data = bytearray()
        self.views: list[dict] = []
        self.accessors: list[dict] = []

    def view(self, data: bytes, target: int | None = None) -> int:
        self.data += b"\0" * (-len(self.data) % 4)
        view = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self.data += data
        self.views.append(view)
        return len(self.views) - 1

    def accessor(self, values: np.ndarray, kind: str, component: int, target: int, *, normalized=False,
                 bounds=False) -> int:
        accessor = {"bufferView": self.view(np.ascontiguousarray(values).tobytes(), target),
                    "componentType": component, "count": int(len(values)), "type": kind}
        if normalized:
            accessor["normalized"] = True
        if bounds:
            accessor["min"] = [float(v) for v in values.min(axis=0)]
            accessor["max"] = [float(v) for v in values.max(axis=0)]
        self.accessors.append(accessor)
        return len(self.accessors) - 1


def _corners(faces: np.ndarray, uvs: np.ndarray | None):
    """(source vertex of each corner (k,), (m, 3) local indices, (k, 2) UVs or None): a corner is a
    vertex, or a (vertex, UV) pair when the faces carry wedge UVs."""
    if uvs is None:
        used, inverse = np.unique(faces.reshape(-1), return_inverse=True)
        return used, inverse.reshape(-1, 3), None
    flat = np.ascontiguousarray(uvs.reshape(-1, 2), np.float32)
    keys = np.zeros(len(flat), dtype=[("v", np.int64), ("u", np.uint32), ("w", np.uint32)])
    keys["v"], keys["u"], keys["w"] = faces.reshape(-1), flat.view(np.uint32)[:, 0], flat.view(np.uint32)[:, 1]
    unique, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    return unique["v"], inverse.reshape(-1, 3), flat[first]


def encode_lod_glb(lod: Lod, segments: tuple[Segment, ...], origin: np.ndarray,
                   image: tuple[bytes, str] | None = None) -> bytes:
    """GLB bytes of ``lod`` (faces required); ``image`` is the encoded texture of a textured level and
    its mime type ("image/png" or "image/jpeg")."""
    mesh = lod.mesh
    buffer = _Buffer()
    textured = image is not None and mesh.uvs is not None
    gltf: dict = {"asset": {"version": "2.0", "generator": "heritage-publisher"}, "scene": 0}
    material: dict = {"name": "scan", "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 1.0}}
    if textured:
        data, mime = image
        gltf["images"] = [{"bufferView": buffer.view(data), "mimeType": mime}]
        gltf["samplers"] = [{"magFilter": 9729, "minFilter": 9987, "wrapS": 33071, "wrapT": 33071}]
        gltf["textures"] = [{"sampler": 0, "source": 0}]
        material["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    gltf["materials"] = [material]
    meshes, children = [], []
    for segment in segments:
        mask = mesh.labels == segment.code
        if not mask.any():
            continue
        source, local, uvs = _corners(mesh.faces[mask], mesh.uvs[mask] if textured else None)
        attributes = {"POSITION": buffer.accessor(mesh.vertices[source].astype(np.float32), "VEC3", _FLOAT,
                                                  _ARRAY_BUFFER, bounds=True)}
        if uvs is not None:
            flipped = np.column_stack([uvs[:, 0], 1.0 - uvs[:, 1]]).astype(np.float32)  # glTF: v points down
            attributes["TEXCOORD_0"] = buffer.accessor(flipped, "VEC2", _FLOAT, _ARRAY_BUFFER)
        elif mesh.colors is not None:
            attributes["COLOR_0"] = buffer.accessor(mesh.colors[source], "VEC4", _UNSIGNED_BYTE, _ARRAY_BUFFER,
                                                    normalized=True)
        indices = buffer.accessor(local.reshape(-1).astype(np.uint32), "SCALAR", _UNSIGNED_INT,
                                  _ELEMENT_ARRAY_BUFFER)
        meshes.append({"name": segment.id, "primitives": [{"attributes": attributes, "indices": indices,
                                                           "material": 0, "mode": 4}]})
        extras = {"name": segment.name, **{k: v for k, v in (("description", segment.description),
                                                           ("code", segment.code)) if v != ""}}
        children.append({"name": segment.id, "mesh": len(meshes) - 1, "extras": extras})
    root = {"name": lod.name, "children": list(range(1, len(children) + 1)),
            "extras": {"level": lod.name, "faces": mesh.n_faces, "method": lod.method}}
    if np.any(origin):
        root["translation"] = [float(v) for v in origin]
    gltf["nodes"] = [root, *children]
    gltf["scenes"] = [{"nodes": [0]}]
    gltf["meshes"] = meshes
    gltf["accessors"] = buffer.accessors
    gltf["bufferViews"] = buffer.views
    binary = bytes(buffer.data) + b"\0" * (-len(buffer.data) % 4)
    gltf["buffers"] = [{"byteLength": len(binary)}]
    text = json.dumps(gltf, separators=(",", ":"), sort_keys=True).encode("utf-8")
    text += b" " * (-len(text) % 4)
    total = struct.calcsize(_HEADER) + 2 * struct.calcsize(_CHUNK) + len(text) + len(binary)
    return (struct.pack(_HEADER, b"glTF", 2, total) + struct.pack(_CHUNK, len(text), b"JSON") + text
            + struct.pack(_CHUNK, len(binary), b"BIN\0") + binary)
