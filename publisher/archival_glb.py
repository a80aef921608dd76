"""``lods/<level>.glb``: the archival GLB, a level of detail as plain glTF 2.0 binary for archives and other
software.

No extension is required (unlike the page's :mod:`~publisher.builders.html.meshopt_glb` and
:mod:`~publisher.builders.html.draco_glb`): float32 positions relative to the scan's origin under a root
node whose float64 ``translation`` restores the scan's coordinates, per-vertex colour as normalised uint8
``COLOR_0``, wedge UVs as float32 ``TEXCOORD_0`` with the texture embedded (the input's own JPEG or PNG
bytes when the level still has them, else the PNG beside the PLY), uint32 indices; one child node (and mesh)
per segment, named by the segment id, with the segment's name and metadata in ``extras``. Any glTF reader
opens it (tests read it back with ``publisher.ingest``).

The container (header, chunks, padding) is :mod:`publisher.gltf_container`'s; JSON keys are sorted.
"""

from __future__ import annotations

import numpy as np

from .gltf_container import (
    ARRAY_BUFFER,
    ASSET,
    ELEMENT_ARRAY_BUFFER,
    FLOAT,
    TRIANGLES,
    UNSIGNED_BYTE,
    UNSIGNED_INT,
    pack_glb,
    pad,
    texture_entries,
)
from .model import Lod, Segment

__all__ = ["encode_archival_glb"]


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


def encode_archival_glb(lod: Lod, segments: tuple[Segment, ...], origin: np.ndarray,
                   image: tuple[bytes, str] | None = None) -> bytes:
    """GLB bytes of ``lod`` (faces required); ``image`` is the encoded texture of a textured level and
    its mime type ("image/png" or "image/jpeg")."""
    mesh = lod.mesh
    buffer = _Buffer()
    textured = image is not None and mesh.uvs is not None
    gltf: dict = {"asset": dict(ASSET), "scene": 0}
    material: dict = {"name": "scan", "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 1.0}}
    if textured:
        data, mime = image
        gltf.update(texture_entries(buffer.view(data), mime))
        material["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    gltf["materials"] = [material]
    meshes, children = [], []
    for segment in segments:
        mask = mesh.labels == segment.code
        if not mask.any():
            continue
        source, local, uvs = _corners(mesh.faces[mask], mesh.uvs[mask] if textured else None)
        attributes = {"POSITION": buffer.accessor(mesh.vertices[source].astype(np.float32), "VEC3", FLOAT,
                                                  ARRAY_BUFFER, bounds=True)}
        if uvs is not None:
            flipped = np.column_stack([uvs[:, 0], 1.0 - uvs[:, 1]]).astype(np.float32)  # glTF: v points down
            attributes["TEXCOORD_0"] = buffer.accessor(flipped, "VEC2", FLOAT, ARRAY_BUFFER)
        elif mesh.colors is not None:
            attributes["COLOR_0"] = buffer.accessor(mesh.colors[source], "VEC4", UNSIGNED_BYTE, ARRAY_BUFFER,
                                                    normalized=True)
        indices = buffer.accessor(local.reshape(-1).astype(np.uint32), "SCALAR", UNSIGNED_INT,
                                  ELEMENT_ARRAY_BUFFER)
        meshes.append({"name": segment.id, "primitives": [{"attributes": attributes, "indices": indices,
                                                           "material": 0, "mode": TRIANGLES}]})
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
    binary = pad(bytes(buffer.data))
    gltf["buffers"] = [{"byteLength": len(binary)}]
    return pack_glb(gltf, binary, sort_keys=True)
