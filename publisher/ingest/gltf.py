"""glTF 2.0 (.gltf with .bin files or data: URIs, and binary .glb), including KHR_draco_mesh_compression.

The JSON is read with pygltflib; the GLB container (:mod:`publisher.gltf_container`) and the accessors are
ours (numpy views in one call). Every mesh primitive reachable from the default scene (``scene``, else scene
0, else every root node) is read with its node's world transform applied in float64 (normals by the inverse
transpose; winding flipped under a mirroring transform). Modes: triangles, strips and fans (points when no
primitive has faces).

glTF stores UVs per vertex, so a vertex is duplicated wherever a UV seam crosses it. Here UVs become wedge
UVs (per face corner, v flipped to the bottom-up convention of :class:`~publisher.model.Texture`) and the
vertices are then welded back by exact position (first occurrence order kept; normals averaged; colour of
the first), so later stages see one connected surface. The material's ``baseColorTexture`` becomes the
texture, keeping the original PNG/JPEG bytes; several different images are packed into one atlas
(untextured primitives on a tile of their ``baseColorFactor``). ``COLOR_0`` (float or normalised integers,
RGB or RGBA) becomes vertex colours.
"""

from __future__ import annotations

import base64
import json
import warnings
from pathlib import Path
from urllib.parse import unquote

import numpy as np

from ..errors import InputError
from ..gltf_container import (
    ACCESSOR_WIDTHS,
    COMPONENT_DTYPES,
    DRACO,
    POINTS,
    TRIANGLE_FAN,
    TRIANGLE_STRIP,
    TRIANGLES,
    GlbError,
    unpack_glb,
)
from ..model import Texture
from ._common import MeshArrays, warn
from ._texture import pack_atlas, solid_texture, texture_from_bytes

__all__ = ["read_gltf", "READERS", "FORMAT"]

FORMAT = "gltf"


def _load(path: Path):
    """(pygltflib.GLTF2 document, list of buffer bytes, files read besides ``path``)."""
    from pygltflib import GLTF2

    data = path.read_bytes()
    if path.suffix.lower() == ".glb" or data[:4] == b"glTF":
        try:
            text, binary = unpack_glb(data)
        except GlbError as exc:
            raise InputError(str(exc), path=path) from None
    else:
        text, binary = data, None
    try:
        doc = json.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"corrupt glTF: the JSON cannot be read ({exc})", path=path) from None
    if not isinstance(doc, dict) or not str(doc.get("asset", {}).get("version", "")).startswith("2"):
        raise InputError("not a glTF 2.0 document (no asset.version 2.0)", path=path)
    try:
        with warnings.catch_warnings():  # dataclasses_json warns about optional fields left out
            warnings.simplefilter("ignore", RuntimeWarning)
            gltf = GLTF2.from_json(json.dumps(doc))
    except (AttributeError, TypeError, KeyError, ValueError) as exc:
        raise InputError(f"corrupt glTF: {exc}", path=path) from None
    buffers, files = [], []
    for i, buf in enumerate(gltf.buffers):
        buffers.append(_resolve_uri(buf.uri, path, f"buffers[{i}].uri", files) if buf.uri is not None else binary)
        if buffers[-1] is None:
            raise InputError("has no data (no uri and no GLB BIN chunk)", path=path, where=f"buffers[{i}]")
    return gltf, buffers, files


def _resolve_uri(uri: str, path: Path, where: str, files: list[Path]) -> bytes:
    """The bytes a buffer or image URI names (data: URI or a file beside ``path``, recorded in ``files``)."""
    if uri.startswith("data:"):
        head, _, payload = uri.partition(",")
        try:
            return base64.b64decode(payload) if head.endswith(";base64") else unquote(payload).encode("latin-1")
        except ValueError as exc:
            raise InputError(f"bad data: URI ({exc})", path=path, where=where) from None
    file = path.parent / unquote(uri)
    if not file.is_file():
        raise InputError(f"file {unquote(uri)!r} not found", path=path, where=where)
    files.append(file)
    return file.read_bytes()


def _accessor(gltf, index: int, buffers: list[bytes], path: Path) -> np.ndarray:
    """(count, width) array of accessor ``index`` in its component type (normalisation is the caller's)."""
    acc = gltf.accessors[index]
    where = f"accessors[{index}]"
    if acc.componentType not in COMPONENT_DTYPES or acc.type not in ACCESSOR_WIDTHS:
        raise InputError(f"unknown component type {acc.componentType} / type {acc.type}", path=path, where=where)
    dtype, width = COMPONENT_DTYPES[acc.componentType], ACCESSOR_WIDTHS[acc.type]
    if acc.bufferView is None:
        out = np.zeros((acc.count, width), dtype)
    else:
        view = gltf.bufferViews[acc.bufferView]
        buf = buffers[view.buffer]
        stride = view.byteStride or dtype.itemsize * width
        start = (view.byteOffset or 0) + (acc.byteOffset or 0)
        end = start + stride * (acc.count - 1) + dtype.itemsize * width if acc.count else start
        if end > min(len(buf), (view.byteOffset or 0) + view.byteLength):
            raise InputError(
                f"needs bytes up to {end} but buffer view {acc.bufferView} / buffer {view.buffer} is shorter "
                f"(truncated or corrupt)",
                path=path,
                where=where,
            )
        out = np.ndarray((acc.count, width), dtype, buf, start, (stride, dtype.itemsize)).copy()
    if acc.sparse is not None:
        sp = acc.sparse
        iview, vview = gltf.bufferViews[sp.indices.bufferView], gltf.bufferViews[sp.values.bufferView]
        idx = np.frombuffer(buffers[iview.buffer], COMPONENT_DTYPES[sp.indices.componentType], sp.count,
                            (iview.byteOffset or 0) + (sp.indices.byteOffset or 0))  # fmt: skip
        val = np.frombuffer(buffers[vview.buffer], dtype, sp.count * width,
                            (vview.byteOffset or 0) + (sp.values.byteOffset or 0))  # fmt: skip
        out[idx] = val.reshape(-1, width)
    return out


def _unit(values: np.ndarray, normalized: bool) -> np.ndarray:
    """Float values of an attribute: normalised integers to 0..1 (signed: -1..1), floats as they are."""
    if values.dtype.kind == "f" or not normalized:
        return values.astype(np.float64)
    info = np.iinfo(values.dtype)
    return np.maximum(values.astype(np.float64) / info.max, -1.0)


def _node_matrix(node) -> np.ndarray:
    """(4, 4) local transform of a node: its matrix (column-major in JSON) or T * R * S."""
    if node.matrix is not None:
        return np.asarray(node.matrix, np.float64).reshape(4, 4).T
    m = np.eye(4)
    if node.scale is not None:
        m = np.diag([*node.scale, 1.0]) @ m
    if node.rotation is not None:
        x, y, z, w = node.rotation
        r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])  # fmt: skip
        rot = np.eye(4)
        rot[:3, :3] = r
        m = rot @ m
    if node.translation is not None:
        t = np.eye(4)
        t[:3, 3] = node.translation
        m = t @ m
    return m


def _instances(gltf) -> list[tuple[int, np.ndarray]]:
    """(mesh index, world matrix) for every node with a mesh under the default scene."""
    if gltf.scenes:
        scene = gltf.scenes[gltf.scene if gltf.scene is not None else 0]
        roots = list(scene.nodes or [])
    elif gltf.nodes:
        children = {c for n in gltf.nodes for c in (n.children or [])}
        roots = [i for i in range(len(gltf.nodes)) if i not in children]
    else:
        return [(i, np.eye(4)) for i in range(len(gltf.meshes))]
    out, stack, seen = [], [(i, np.eye(4)) for i in reversed(roots)], set()
    while stack:
        i, parent = stack.pop()
        if i in seen:  # a cycle is invalid glTF; do not loop forever
            continue
        seen.add(i)
        node = gltf.nodes[i]
        world = parent @ _node_matrix(node)
        if node.mesh is not None:
            out.append((node.mesh, world))
        stack.extend((c, world) for c in reversed(node.children or []))
    return out


def _triangles(indices: np.ndarray, mode: int) -> np.ndarray:
    """(t, 3) triangles from an index list of a triangle list, strip or fan."""
    if mode == TRIANGLES:
        return indices[: len(indices) // 3 * 3].reshape(-1, 3)
    k = np.arange(max(len(indices) - 2, 0))
    if mode == TRIANGLE_STRIP:
        odd = k % 2 == 1
        a, b = np.where(odd, k + 1, k), np.where(odd, k, k + 1)
        return np.stack([indices[a], indices[b], indices[k + 2]], axis=1)
    return np.stack([np.full_like(k, indices[0]), indices[k + 1], indices[k + 2]], axis=1)  # fan


def _primitive(gltf, prim, where: str, buffers: list[bytes], path: Path, texcoord: int) -> dict:
    """Arrays of one primitive in its mesh's space: position, normal, uv, color, triangles."""
    attrs = prim.attributes
    names = {"position": "POSITION", "normal": "NORMAL", "uv": f"TEXCOORD_{texcoord}", "color": "COLOR_0"}
    ids = {k: getattr(attrs, v, None) for k, v in names.items()}
    ext = (prim.extensions or {}).get(DRACO)
    raw: dict[str, np.ndarray] = {}
    if ext is not None:
        import DracoPy

        view = gltf.bufferViews[ext["bufferView"]]
        blob = buffers[view.buffer][(view.byteOffset or 0) : (view.byteOffset or 0) + view.byteLength]
        try:
            decoded = DracoPy.decode(blob)
        except Exception as exc:  # noqa: BLE001 - DracoPy raises several unrelated types
            raise InputError(f"Draco data cannot be decoded ({exc})", path=path, where=where) from None
        for key, gl_name in names.items():
            uid = ext.get("attributes", {}).get(gl_name)
            if uid is not None:
                attribute = decoded.get_attribute_by_unique_id(uid)
                if attribute is None:
                    raise InputError(f"Draco attribute {uid} ({gl_name}) missing", path=path, where=where)
                raw[key] = np.asarray(attribute["data"]).reshape(len(decoded.points), -1)
        faces = getattr(decoded, "faces", None)
        indices = None if faces is None else np.asarray(faces, np.int64).reshape(-1)
        mode = prim.mode if prim.mode is not None else TRIANGLES
        if faces is not None and mode != TRIANGLES:
            mode = TRIANGLES  # Draco decodes to a triangle list
    else:
        for key, acc in ids.items():
            if acc is not None:
                raw[key] = _accessor(gltf, acc, buffers, path)
        indices = None if prim.indices is None else _accessor(gltf, prim.indices, buffers, path)[:, 0].astype(np.int64)
        mode = prim.mode if prim.mode is not None else TRIANGLES
    if "position" not in raw:
        raise InputError("primitive has no POSITION", path=path, where=where)
    n = len(raw["position"])
    norm = {k: bool(ids[k] is not None and gltf.accessors[ids[k]].normalized) for k in ids}
    # integer positions and normals (KHR_mesh_quantization) are normalised when flagged so
    out = {"position": _unit(raw["position"][:, :3], norm["position"])}
    if "normal" in raw:
        out["normal"] = _unit(raw["normal"][:, :3], norm["normal"])
    if "uv" in raw:
        out["uv"] = _unit(raw["uv"][:, :2], norm["uv"])
    if "color" in raw:
        c = raw["color"]
        if c.dtype.kind != "f" and not norm["color"]:
            c = c.astype(np.float64) / np.iinfo(c.dtype).max  # tolerate a missing "normalized": true
        c = _unit(c, True)
        if c.shape[1] == 3:
            c = np.concatenate([c, np.ones((n, 1))], axis=1)
        out["color"] = np.clip(np.rint(c * 255), 0, 255).astype(np.uint8)
    if mode == POINTS:
        out["triangles"] = np.zeros((0, 3), np.int64)
    elif mode in (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN):
        out["triangles"] = _triangles(np.arange(n) if indices is None else indices, mode)
    else:
        warn(f"{path}: {where}: lines (mode {mode}) ignored")
        out["triangles"] = None
    return out


def _image(gltf, texture_index: int, buffers: list[bytes], path: Path, files: list[Path]) -> tuple[int, Texture]:
    """(image index, Texture) of a texture, keeping the encoded bytes."""
    source = gltf.textures[texture_index].source
    where = f"images[{source}]"
    image = gltf.images[source]
    if image.uri is not None:
        data = _resolve_uri(image.uri, path, where + ".uri", files)
    else:
        view = gltf.bufferViews[image.bufferView]
        data = buffers[view.buffer][(view.byteOffset or 0) : (view.byteOffset or 0) + view.byteLength]
    return source, texture_from_bytes(data, path=path, where=where)


def read_gltf(path: Path) -> MeshArrays:
    """Read a .gltf or .glb file: vertices (n, 3) float64 welded, faces (m, 3) int64, normals (n, 3)
    float32, colours (n, 4) uint8 from COLOR_0, wedge UVs (m, 3, 2) float32 with the base colour texture."""
    gltf, buffers, files = _load(path)
    parts, images, groups, tints = [], {}, [], {}
    for mesh_index, world in _instances(gltf):
        for p, prim in enumerate(gltf.meshes[mesh_index].primitives):
            where = f"meshes[{mesh_index}].primitives[{p}]"
            material = gltf.materials[prim.material] if prim.material is not None else None
            pbr = material.pbrMetallicRoughness if material is not None else None
            tex = pbr.baseColorTexture if pbr is not None else None
            part = _primitive(gltf, prim, where, buffers, path, tex.texCoord or 0 if tex is not None else 0)
            if part["triangles"] is None:
                continue
            linear, shift = world[:3, :3], world[:3, 3]
            part["position"] = part["position"] @ linear.T + shift
            if "normal" in part:
                nrm = part["normal"] @ np.linalg.inv(linear)
                length = np.linalg.norm(nrm, axis=1, keepdims=True)
                part["normal"] = np.divide(nrm, length, out=np.zeros_like(nrm), where=length > 0)
            if np.linalg.det(linear) < 0:
                part["triangles"] = part["triangles"][:, [0, 2, 1]]
            group = -1
            if tex is not None and "uv" in part:
                if (tex.extensions or {}).get("KHR_texture_transform"):
                    warn(f"{path}: {where}: KHR_texture_transform ignored")
                if source_of(gltf, tex.index) not in images:
                    source, texture = _image(gltf, tex.index, buffers, path, files)
                    images[source] = texture
                group = source_of(gltf, tex.index)
            elif pbr is not None and pbr.baseColorFactor is not None:
                tints[id(part)] = np.asarray(pbr.baseColorFactor[:3])
            parts.append(part)
            groups.append(group)
    if not parts:
        raise InputError("the default scene has no mesh primitives", path=path)
    out = _combine(parts, groups, images, tints, path)
    out.sources = tuple(dict.fromkeys(files))
    return out


def source_of(gltf, texture_index: int) -> int:
    """The image index a texture samples."""
    return gltf.textures[texture_index].source


def _combine(parts: list[dict], groups: list[int], images: dict[int, Texture], tints: dict, path: Path) -> MeshArrays:
    """Concatenate primitives, build wedge UVs and the texture (or atlas), weld by exact position."""
    sizes = np.array([len(p["position"]) for p in parts])
    base = np.concatenate(([0], np.cumsum(sizes)[:-1]))
    position = np.concatenate([p["position"] for p in parts])
    faces = np.concatenate([p["triangles"] + b for p, b in zip(parts, base)])
    is_cloud = not len(faces)
    normal = color = None
    if any("normal" in p for p in parts):
        normal = np.concatenate([p.get("normal", np.zeros((len(p["position"]), 3))) for p in parts])
    if any("color" in p for p in parts):
        color = np.concatenate([p.get("color", np.full((len(p["position"]), 4), 255, np.uint8)) for p in parts])
    out = MeshArrays(vertices=position, faces=faces)
    textured = [g for g in groups if g >= 0]
    if textured and not is_cloud:
        uv_parts, face_group = [], []
        for p, g in zip(parts, groups):
            t = p["triangles"]
            if g >= 0:
                uv = p["uv"].copy()
                uv[:, 1] = 1.0 - uv[:, 1]  # glTF v runs down the image; the model's runs up
                uv_parts.append(uv[t])
            else:
                uv_parts.append(np.full((len(t), 3, 2), 0.5))
            face_group.append(np.full(len(t), g))
        uvs, face_group = np.concatenate(uv_parts), np.concatenate(face_group)
        sources = sorted(set(textured))
        if len(sources) == 1 and len(textured) == len(groups):
            out.texture, out.uvs = images[sources[0]], uvs.astype(np.float32)
        else:
            atlas = [images[s] for s in sources]
            slot = np.zeros(len(face_group), np.int64)
            for k, s in enumerate(sources):
                slot[face_group == s] = k
            plain = [i for i, g in enumerate(groups) if g < 0]
            face_base = np.concatenate(([0], np.cumsum([len(p["triangles"]) for p in parts])))
            for i in plain:
                tint = tints.get(id(parts[i]), np.ones(3))
                atlas.append(solid_texture(np.clip(np.rint(tint * 255), 0, 255)))
                slot[face_base[i] : face_base[i + 1]] = len(atlas) - 1
            out.texture, out.uvs = pack_atlas(atlas, uvs, slot, path=path)
            warn(f"{path}: {len(atlas)} material images packed into one atlas")
    if not is_cloud:
        key = np.ascontiguousarray(position + 0.0).view(np.dtype((np.void, 24))).ravel()
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        order = np.argsort(first)
        rank = np.zeros(len(first), np.int64)
        rank[order] = np.arange(len(first))
        new = rank[inverse.reshape(-1)]
        keep = first[order]
        out.vertices, out.faces = position[keep], new[faces]
        if normal is not None:
            sums = np.stack([np.bincount(new, normal[:, c], minlength=len(keep)) for c in range(3)], axis=1)
            length = np.linalg.norm(sums, axis=1, keepdims=True)
            normal = np.divide(sums, length, out=np.zeros_like(sums), where=length > 0)
        if color is not None:
            color = color[keep]
    out.normals = None if normal is None else normal.astype(np.float32)
    out.colors = color
    return out


READERS = {"gltf": read_gltf, "glb": read_gltf}
