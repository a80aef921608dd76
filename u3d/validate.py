"""Refuse scenes that would make a wrong or unreadable file, naming the node and field at fault.

Checks run cheapest first: counts before contents, so a (2**32, 3) broadcast array is refused
without being read.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np

from .errors import SceneError
from .image import sniff
from .scene import Group, Model, Scene

__all__ = ["validate_scene", "check_name", "node_order", "U32_MAX"]

U32_MAX = 0xFFFFFFFF
_STRING_MAX = 0xFFFF  # clause 9.2.3: a String is U16 length + bytes


def check_name(owner: str, field: str, name: object) -> None:
    """Names are addresses: non-empty printable ASCII, no dots (media9 cuts at the last dot)."""
    if not isinstance(name, str):
        raise SceneError(str(owner), field, f"must be a str, not {type(name).__name__}")
    if not name:
        raise SceneError(owner, field, "must not be empty")
    bad = [c for c in name if not (" " <= c <= "~")]
    if bad:
        raise SceneError(owner, field, f"must be printable ASCII, has {bad[0]!r}")
    if "." in name:
        raise SceneError(owner, field, "must not contain '.' (viewers cut names at the last dot)")
    if len(name) > _STRING_MAX:
        raise SceneError(owner, field, f"is {len(name)} characters long, more than {_STRING_MAX}")


def _unique(kind: str, names: Iterable[str]) -> set[str]:
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise SceneError(name, "name", f"duplicate {kind} name")
        seen.add(name)
    return seen


def _check_metadata(owner: str, metadata: Mapping[str, str]) -> None:
    for key, value in metadata.items():
        if not isinstance(key, str) or not key:
            raise SceneError(owner, "metadata", f"key {key!r} must be a non-empty str")
        if not isinstance(value, str):
            raise SceneError(owner, f"metadata[{key!r}]", "value must be a str")
        for what, text in (("key", key), ("value", value)):
            if len(text.encode("utf-8")) > _STRING_MAX:
                raise SceneError(owner, f"metadata[{key!r}]", f"{what} is longer than {_STRING_MAX} bytes")


def _check_array(owner: str, field: str, a: object, shape: tuple, kinds: str, *, finite: bool) -> np.ndarray:
    """Shape and dtype-kind check; a None in ``shape`` means any length, a number that length."""
    arr = np.asarray(a)
    if arr.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, arr.shape)):
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise SceneError(owner, field, f"has shape {arr.shape}, expected {want}")
    if arr.dtype.kind not in kinds:
        raise SceneError(owner, field, f"has dtype {arr.dtype}, expected kind {kinds!r}")
    if arr.shape[0] > U32_MAX:
        raise SceneError(owner, field, f"has {arr.shape[0]} rows, past the U32 limit 2**32 - 1")
    if finite and arr.size and not np.isfinite(arr).all():
        row = int(np.flatnonzero(~np.isfinite(arr).reshape(arr.shape[0], -1).all(axis=1))[0])
        raise SceneError(owner, field, f"row {row} is not finite (NaN or infinity)")
    return arr


def _check_mesh(model: Model) -> None:
    owner, mesh = model.name, model.mesh
    positions = _check_array(owner, "mesh.positions", mesh.positions, (None, 3), "f", finite=False)
    faces = _check_array(owner, "mesh.faces", mesh.faces, (None, 3), "iu", finite=False)
    n, m = positions.shape[0], faces.shape[0]
    if n == 0:
        raise SceneError(owner, "mesh.positions", "is empty")
    if m == 0:
        raise SceneError(owner, "mesh.faces", "is empty")
    if mesh.normals is not None:
        _check_array(owner, "mesh.normals", mesh.normals, (n, 3), "f", finite=False)
    if mesh.colors is not None:
        colors = _check_array(owner, "mesh.colors", mesh.colors, (n, 4), "u", finite=False)
        if colors.dtype != np.uint8:
            raise SceneError(owner, "mesh.colors", f"has dtype {colors.dtype}, expected uint8")
    if mesh.uvs is not None:
        _check_array(owner, "mesh.uvs", mesh.uvs, (m, 3, 2), "f", finite=False)
    # Contents, now that every count is known to fit.
    _check_array(owner, "mesh.positions", positions, (n, 3), "f", finite=True)
    bad = (faces < 0) | (faces >= n)
    if bad.any():
        face = int(np.flatnonzero(bad.any(axis=1))[0])
        raise SceneError(owner, "mesh.faces", f"face {face} has index {faces[face].tolist()} out of range [0, {n})")
    if mesh.normals is not None:
        _check_array(owner, "mesh.normals", mesh.normals, (n, 3), "f", finite=True)
    if mesh.uvs is not None:
        _check_array(owner, "mesh.uvs", mesh.uvs, (m, 3, 2), "f", finite=True)


def node_order(scene: Scene) -> list:
    """Nodes with every parent before its children; SceneError on a missing parent or a cycle."""
    by_name = {node.name: node for node in scene.nodes}
    placed: dict[str, int] = {}
    order = []
    for node in scene.nodes:
        chain = []
        cur = node
        while cur.name not in placed:
            if cur in chain:
                raise SceneError(node.name, "parent", "the parent chain loops back to this node")
            chain.append(cur)
            if cur.parent == "":
                break
            if cur.parent not in by_name:
                raise SceneError(cur.name, "parent", f"no node named {cur.parent!r}")
            cur = by_name[cur.parent]
        for item in reversed(chain):
            placed[item.name] = len(order)
            order.append(item)
    return order


def validate_scene(scene: Scene) -> None:
    """Raise :class:`SceneError` for the first problem found; return None for a writable scene."""
    for node in scene.nodes:
        if not isinstance(node, (Group, Model)):
            raise SceneError(str(getattr(node, "name", node)), "type", "a node must be a Group or a Model")
        check_name(node.name, "name", node.name)
        if node.parent != "":
            check_name(node.name, "parent", node.parent)
        _check_array(node.name, "transform", node.transform, (4, 4), "fiu", finite=True)
        _check_metadata(node.name, node.metadata)
    for items in (scene.shaders, scene.materials, scene.textures):
        for item in items:
            check_name(item.name, "name", item.name)
    _unique("node", (n.name for n in scene.nodes))
    shaders = {s.name: s for s in scene.shaders}
    materials = _unique("material", (m.name for m in scene.materials))
    textures = _unique("texture", (t.name for t in scene.textures))
    _unique("shader", shaders)
    node_order(scene)
    for shader in scene.shaders:
        if shader.material not in materials:
            raise SceneError(shader.name, "material", f"no material named {shader.material!r}")
        if shader.texture is not None and shader.texture not in textures:
            raise SceneError(shader.name, "texture", f"no texture named {shader.texture!r}")
    for texture in scene.textures:
        if not isinstance(texture.data, (bytes, bytearray, memoryview)):
            raise SceneError(texture.name, "data", "must be bytes")
        try:
            sniff(bytes(texture.data[:65536]) if len(texture.data) > 65536 else bytes(texture.data))
        except ValueError as exc:
            raise SceneError(texture.name, "data", str(exc)) from None
        if len(texture.data) > U32_MAX:
            raise SceneError(texture.name, "data", "is larger than 4 GiB")
    for model in scene.models:
        if model.visibility not in (0, 1, 2, 3):
            raise SceneError(model.name, "visibility", f"is {model.visibility!r}, expected 0, 1, 2 or 3")
        if model.shader not in shaders:
            raise SceneError(model.name, "shader", f"no shader named {model.shader!r}")
        _check_mesh(model)
        shader = shaders[model.shader]
        if shader.vertex_colors and model.mesh.colors is None:
            raise SceneError(model.name, "mesh.colors",
                             f"shader {shader.name!r} uses vertex colours; the mesh has none")
        if shader.texture is not None and model.mesh.uvs is None:
            raise SceneError(model.name, "mesh.uvs", f"shader {shader.name!r} is textured; the mesh has no UVs")
