"""The reader twin of the page's GLBs (:mod:`.meshopt_glb` and :mod:`.draco_glb`): a meshopt-compressed,
quantised GLB, or one with Draco primitives (decoded by DracoPy), back to arrays in scan units.

Reads only what :func:`.meshopt_glb.encode_meshopt_glb` and :func:`.draco_glb.encode_draco_glb` write
(:mod:`.page_glb`'s layout: one root node with translation/scale, one child node with one triangle
primitive per segment); used by the tests and the benchmark. The container is
:mod:`publisher.gltf_container`'s.
"""

from __future__ import annotations

from dataclasses import dataclass

import meshopt
import numpy as np

from ...gltf_container import ACCESSOR_WIDTHS, COMPONENT_DTYPES, DRACO, glb_chunks
from .meshopt_glb import MESHOPT

__all__ = ["GlbPart", "read_glb"]


@dataclass(frozen=True, eq=False)
class GlbPart:
    """One segment node: vertices (n, 3) float64 in scan units, faces (m, 3) int64, normals (n, 3)
    float32 (None when the level leaves them to the viewer: html.normals = "computed"), colors (n, 3)
    uint8 or None, uvs (n, 2) float32 (glTF orientation) or None."""

    id: str
    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None
    colors: np.ndarray | None
    uvs: np.ndarray | None


def _view_bytes(gltf: dict, binary: bytes, index: int) -> tuple[np.ndarray, int]:
    view = gltf["bufferViews"][index]
    ext = view.get("extensions", {}).get(MESHOPT)
    if ext is None:
        start = view.get("byteOffset", 0)
        return np.frombuffer(binary, np.uint8, view["byteLength"], start), view.get("byteStride", 0)
    data = binary[ext["byteOffset"]: ext["byteOffset"] + ext["byteLength"]]
    decoded = meshopt.decode_gltf_buffer(data, ext["count"], ext["byteStride"], ext["mode"],
                                         ext.get("filter", "NONE"))
    return np.ascontiguousarray(decoded).view(np.uint8).reshape(-1), ext["byteStride"]


def _accessor(gltf: dict, binary: bytes, index: int) -> np.ndarray:
    acc = gltf["accessors"][index]
    raw, stride = _view_bytes(gltf, binary, acc["bufferView"])
    dtype = COMPONENT_DTYPES[acc["componentType"]]
    width = ACCESSOR_WIDTHS[acc["type"]]
    stride = stride or dtype.itemsize * width
    rows = raw.reshape(acc["count"], stride)[:, : dtype.itemsize * width]
    values = np.ascontiguousarray(rows).view(dtype).reshape(acc["count"], width)
    if acc.get("normalized"):
        top = float(np.iinfo(dtype).max)
        values = np.maximum(values / top, -1.0).astype(np.float32)
    return values


def _draco(primitive: dict, gltf: dict, binary: bytes) -> tuple[np.ndarray, np.ndarray, np.ndarray | None,
                                                                np.ndarray | None, np.ndarray | None]:
    """Positions, faces, normals, colours and UVs of a KHR_draco_mesh_compression primitive."""
    import DracoPy

    ext = primitive["extensions"][DRACO]
    view = gltf["bufferViews"][ext["bufferView"]]
    start = view.get("byteOffset", 0)
    mesh = DracoPy.decode(binary[start: start + view["byteLength"]])
    arrays = {name: mesh.get_attribute_by_unique_id(uid)["data"] for name, uid in ext["attributes"].items()}
    colors = arrays.get("COLOR_0")
    return (np.asarray(arrays["POSITION"], np.float64), np.asarray(mesh.faces, np.int64).reshape(-1, 3),
            None if "NORMAL" not in arrays else np.asarray(arrays["NORMAL"], np.float32),
            None if colors is None else np.asarray(colors, np.uint8)[:, :3],
            None if "TEXCOORD_0" not in arrays else np.asarray(arrays["TEXCOORD_0"], np.float32))


def read_glb(data: bytes) -> list[GlbPart]:
    """The segment parts of a page GLB (either codec), in node order;
    :class:`~publisher.gltf_container.GlbError` when the container cannot be read."""
    gltf, binary = glb_chunks(data)
    root = gltf["nodes"][gltf["scenes"][gltf.get("scene", 0)]["nodes"][0]]
    scale = np.asarray(root.get("scale", [1, 1, 1]), float)
    offset = np.asarray(root.get("translation", [0, 0, 0]), float)
    parts = []
    for child in root["children"]:
        node = gltf["nodes"][child]
        primitive = gltf["meshes"][node["mesh"]]["primitives"][0]
        if DRACO in primitive.get("extensions", {}):
            positions, faces, normals, colors, uvs = _draco(primitive, gltf, binary)
            parts.append(GlbPart(id=node["name"], vertices=positions * scale + offset, faces=faces,
                                 normals=normals, colors=colors, uvs=uvs))
            continue
        attrs = primitive["attributes"]
        positions = _accessor(gltf, binary, attrs["POSITION"]).astype(np.float64)
        colors = None
        if "COLOR_0" in attrs:
            colors = np.rint(_accessor(gltf, binary, attrs["COLOR_0"]) * 255).astype(np.uint8)
        uvs = None
        if "TEXCOORD_0" in attrs:
            info = gltf["materials"][primitive["material"]]["pbrMetallicRoughness"]["baseColorTexture"]
            uv_scale = info.get("extensions", {}).get("KHR_texture_transform", {}).get("scale", [1.0, 1.0])
            uvs = (_accessor(gltf, binary, attrs["TEXCOORD_0"]) * np.asarray(uv_scale)).astype(np.float32)
        faces = _accessor(gltf, binary, primitive["indices"]).reshape(-1, 3).astype(np.int64)
        parts.append(GlbPart(id=node["name"], vertices=positions * scale + offset, faces=faces,
                             normals=_accessor(gltf, binary, attrs["NORMAL"]) if "NORMAL" in attrs else None,
                             colors=colors, uvs=uvs))
    return parts
