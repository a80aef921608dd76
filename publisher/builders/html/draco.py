"""GLB writer with Draco geometry: one node per segment (node name = Segment.id), one
``KHR_draco_mesh_compression`` primitive each (DracoPy, Google's encoder, edgebreaker at ``level``).

Same layout as :mod:`.glb` (a root node whose scale/translation map grid coordinates to scan units, a
child node per segment with ``extras`` segment/code, one explicit matte material), so the viewer and the
reader twin treat both codecs alike. Positions are the shared :class:`.geometry.Grid` coordinates,
handed to Draco as integers with quantisation origin 0 and range ``2**bits - 1``: Draco's quantiser then
keeps every coordinate exactly, and segments still meet without cracks. Colours are uint8, UVs Draco's
``uv_bits``-bit quantised floats (so no ``KHR_texture_transform``), normals Draco's octahedral
``normal_bits`` bits when the parts carry them (html.normals = "stored"), else left out, as with
``normal_bits=0``: the viewer then computes them over the whole level, its parts' vertices welded by grid
point, so UV seams and segment borders shade as with stored normals (leaving them out saves 10-15 % of
Draco's geometry: nefertiti 164 -> 141 KB, bali mask 340 -> 304 KB gzip + base64).

Accessors of Draco primitives have no bufferView (glTF 2.0 + KHR_draco_mesh_compression): their counts
are what the decoder produces, so each encoded segment is decoded once here to read them (edgebreaker
may split a non-manifold vertex in two; faces are never dropped).
"""

from __future__ import annotations

import json
import struct

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import DracoPy
import numpy as np

from ...errors import StageError
from ...resources import resource_dir
from .geometry import Grid, Part
from .glb import _CHUNK, _HEADER, GlbTexture, _pad

__all__ = ["DRACO", "DracoDecoder", "decoder_files", "encode_draco_glb"]

DRACO = "KHR_draco_mesh_compression"
_UNSIGNED_BYTE, _UNSIGNED_SHORT, _UNSIGNED_INT, _FLOAT = 5121, 5123, 5125, 5126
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
        acc: dict = {"componentType": _FLOAT, "count": n, "type": f"VEC{width}"}
        if name == "POSITION":
            acc.update(min=decoded.points.min(axis=0).tolist(), max=decoded.points.max(axis=0).tolist())
        elif name == "COLOR_0":
            acc.update(componentType=_UNSIGNED_BYTE, normalized=True)
        accessors.append(acc)
        attributes[name] = len(accessors) - 1
        ids[name] = int(attr["unique_id"])
    accessors.append({"componentType": _UNSIGNED_SHORT if n <= 65535 else _UNSIGNED_INT,
                      "count": int(decoded.faces.size), "type": "SCALAR"})
    return {"attributes": attributes, "indices": len(accessors) - 1, "material": material, "mode": 4,
            "extensions": {DRACO: {"bufferView": view, "attributes": ids}}}


def encode_draco_glb(parts: list[Part], grid: Grid, *, texture: GlbTexture | None = None, name: str = "model",
                     level: int = 10, uv_bits: int = 12, normal_bits: int = 8) -> bytes:
    """A GLB holding ``parts`` as Draco primitives under one root node (``name``) mapping grid
    coordinates to scan units; the material as in :func:`.glb.encode_glb`. Deterministic bytes."""
    if not parts:
        raise ValueError("a GLB needs at least one part")
    binary = bytearray()
    views: list[dict] = []
    accessors: list[dict] = []

    def view_of(data: bytes) -> int:
        views.append({"buffer": 0, "byteOffset": len(binary), "byteLength": len(data)})
        binary.extend(_pad(data))
        return len(views) - 1

    pbr: dict = {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0, "roughnessFactor": 0.9}
    gltf: dict = {"asset": {"version": "2.0", "generator": "heritage-publisher"}}
    if texture is not None:
        gltf["images"] = [{"bufferView": view_of(texture.data), "mimeType": texture.mime}]
        gltf["samplers"] = [{"magFilter": 9729, "minFilter": 9987, "wrapS": 33071, "wrapT": 33071}]
        gltf["textures"] = [{"sampler": 0, "source": 0}]
        pbr["baseColorTexture"] = {"index": 0}
    gltf["materials"] = [{"name": "surface", "pbrMetallicRoughness": pbr, "doubleSided": True}]
    meshes, nodes = [], [{"name": name, "children": list(range(1, len(parts) + 1)),
                          "translation": [float(c) for c in grid.origin], "scale": [grid.step] * 3}]
    for part in parts:
        blob = _encode_part(part, grid, level, uv_bits, normal_bits)
        primitive = _primitive(blob, view_of(blob), accessors, 0)
        meshes.append({"name": part.segment.id, "primitives": [primitive]})
        nodes.append({"name": part.segment.id, "mesh": len(meshes) - 1,
                      "extras": {"segment": part.segment.id, "code": part.segment.code}})
    gltf.update({
        "extensionsUsed": [DRACO], "extensionsRequired": [DRACO],
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": nodes, "meshes": meshes,
        "accessors": accessors, "bufferViews": views, "buffers": [{"byteLength": len(binary)}],
    })
    text = _pad(json.dumps(gltf, separators=(",", ":")).encode(), b" ")
    total = struct.calcsize(_HEADER) + 2 * struct.calcsize(_CHUNK) + len(text) + len(binary)
    return b"".join([struct.pack(_HEADER, b"glTF", 2, total), struct.pack(_CHUNK, len(text), b"JSON"), text,
                     struct.pack(_CHUNK, len(binary), b"BIN\0"), bytes(binary)])


@dataclass(frozen=True)
class DracoDecoder:
    """What a page with Draco levels carries: three's Emscripten wrapper (``wrapper``, JavaScript that
    defines ``DracoDecoderModule``) and the WebAssembly it instantiates (``wasm``)."""

    wrapper: str
    wasm: bytes


DECODER = ("html/dist/draco_wasm_wrapper.js", "html/dist/draco_decoder.wasm")
"""Where ``npm run build`` copies the decoder (from node_modules/three/examples/jsm/libs/draco/gltf)."""


@lru_cache(maxsize=4)
def _read(wrapper: Path, wasm: Path, mtimes: tuple[int, int]) -> DracoDecoder:
    return DracoDecoder(wrapper.read_text(encoding="utf-8"), wasm.read_bytes())


def decoder_files() -> DracoDecoder:
    """The Draco decoder from the templates folder, or a :class:`StageError` telling how to get it."""
    paths = [resource_dir("templates") / name for name in DECODER]
    missing = [str(path) for path in paths if not path.is_file()]
    if missing:
        raise StageError(f"the Draco decoder {', '.join(missing)} is missing: build it with `npm ci && npm run "
                         "build` in the source checkout (installed wheels carry it)", where="html")
    return _read(paths[0], paths[1], tuple(path.stat().st_mtime_ns for path in paths))
