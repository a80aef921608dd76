"""Wavefront OBJ with MTL materials and textures: our own reader.

Reads ``v x y z [w]`` and ``v x y z r g b`` (vertex colours, 0..1 or 0..255), ``vt``, ``vn`` and ``f``
in all four corner forms (``v``, ``v/vt``, ``v//vn``, ``v/vt/vn``) with negative (relative) indices;
polygons are fan-triangulated. ``mtllib`` / ``usemtl`` select materials whose ``map_Kd`` image is read
with Pillow. Positions stay shared between faces: texture coordinates become wedge UVs (one per face
corner) and ``vn`` normals are averaged per position.

Each kind of line is gathered with one list comprehension and parsed by numpy in one call per kind;
no per-vertex or per-face Python.

Several materials with different textures: the images are packed into one grid atlas and the UVs
remapped (:func:`publisher.ingest._texture.pack_atlas`); faces of untextured materials map onto a small
tile of their ``Kd`` colour. A texture that repeats (UVs outside 0..1) cannot be packed: InputError.
A missing MTL file is a warning (the geometry is complete without it); a missing ``map_Kd`` image is an
:class:`InputError` naming the MTL file and the material.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model import Texture
from ._common import MeshArrays, count_tokens, fan_triangulate, parse_text_table, to_rgba8, warn
from ._texture import pack_atlas, solid_texture, texture_from_file

__all__ = ["read_obj", "read_mtl", "READERS", "FORMAT"]

FORMAT = "obj"

# map_Kd options and how many arguments each takes (MTL specification, "Options for texture maps").
_MAP_OPTIONS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1, "-imfchan": 1,
                "-mm": 2, "-o": 3, "-s": 3, "-t": 3, "-texres": 1, "-type": 1}  # fmt: skip


def read_mtl(path: Path) -> dict[str, dict]:
    """Materials of an MTL file: name -> {"Kd": (3,) float or None, "map_Kd": Path or None, "mtl": path}."""
    materials: dict[str, dict] = {}
    current = None
    for raw in path.read_text("utf-8", "replace").splitlines():
        words = raw.strip().split()
        if not words:
            continue
        key = words[0]
        if key == "newmtl":
            current = materials.setdefault(" ".join(words[1:]), {"Kd": None, "map_Kd": None, "mtl": path})
        elif current is None:
            continue
        elif key == "Kd" and len(words) >= 4:
            try:
                current["Kd"] = np.array([float(w) for w in words[1:4]])
            except ValueError:
                pass
        elif key == "map_Kd":
            rest = words[1:]
            while rest and rest[0] in _MAP_OPTIONS:
                rest = rest[1 + _MAP_OPTIONS[rest[0]] :]
            if rest:
                current["map_Kd"] = path.parent / " ".join(rest).replace("\\", "/")
    return materials


def _select(lines: list[bytes], prefix: bytes) -> tuple[list[bytes], np.ndarray]:
    """The lines starting with ``prefix`` + space or tab (prefix removed) and their 1-based numbers."""
    n = len(prefix)
    numbers = [i for i, ln in enumerate(lines, 1) if ln[:n] == prefix and ln[n : n + 1] in (b" ", b"\t")]
    return [lines[i - 1][n + 1 :] for i in numbers], np.asarray(numbers, np.int64)


def _rows(body: list[bytes], numbers: np.ndarray, path: Path, what: str, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Parse selected lines as numbers: (rows (r, width) float64 padded with NaN, counts (r,))."""
    if not body:
        return np.zeros((0, width)), np.zeros(0, np.int64)
    table = parse_text_table(b"\n".join(body), path, line_numbers=numbers)
    if len(table.counts) != len(body):
        empty = np.setdiff1d(numbers, table.lines)[0]
        raise InputError(f"'{what}' line with no values", path=path, where=f"line {int(empty)}")
    take = np.minimum(table.counts, width)
    index = table.starts[:, None] + np.arange(width)
    rows = np.where(np.arange(width) < take[:, None], table.values[np.minimum(index, len(table.values) - 1)], np.nan)
    return rows, table.counts


def _resolve(raw: np.ndarray, before: np.ndarray, total: int, path: Path, lines: np.ndarray, what: str) -> np.ndarray:
    """OBJ indices (1-based, negative = relative to the lines read so far) -> 0-based; check the range.

    raw : (k,) int64 indices as written; before : (k,) how many elements were defined before each
    corner's line; lines : (k,) that line's number, for messages.
    """
    idx = np.where(raw > 0, raw - 1, before + raw)
    bad = (raw == 0) | (idx < 0) | (idx >= total)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        if raw[k] == 0:
            problem = "0 is not an index (OBJ counts from 1)"
        elif raw[k] < 0:
            problem = f"{int(raw[k])} points before the first {what}"
        else:
            problem = f"{int(raw[k])} is past the end of the {what} list ({total} defined)"
        raise InputError(f"{what} index {problem}; {int(bad.sum())} corners are affected", path=path,
                         where=f"line {int(lines[k])}")  # fmt: skip
    return idx


def read_obj(path: Path) -> MeshArrays:
    """Read an OBJ file with its materials.

    Returns vertices (n, 3) float64, faces (m, 3) int64 (face_rows: the line of each triangle),
    colours (n, 4) uint8 from ``v x y z r g b``, normals (n, 3) float32 averaged per position,
    wedge UVs (m, 3, 2) float32 with their texture.
    """
    lines = path.read_bytes().split(b"\n")
    lines = [ln.lstrip() for ln in lines]
    v_body, v_lines = _select(lines, b"v")
    vt_body, vt_lines = _select(lines, b"vt")
    vn_body, vn_lines = _select(lines, b"vn")
    f_body, f_lines = _select(lines, b"f")

    v, v_count = _rows(v_body, v_lines, path, "v", 7)
    if len(v) and (v_count < 3).any():
        bad = int(np.flatnonzero(v_count < 3)[0])
        raise InputError(f"a vertex needs x y z, found {int(v_count[bad])} values", path=path,
                         where=f"line {int(v_lines[bad])}")  # fmt: skip
    out = MeshArrays(vertices=v[:, :3].copy(), face_what="line")
    if len(v) and (v_count >= 6).all():
        out.colors = to_rgba8([v[:, 3], v[:, 4], v[:, 5]])
    vt = _rows(vt_body, vt_lines, path, "vt", 2)[0]
    vn = _rows(vn_body, vn_lines, path, "vn", 3)[0]
    if not f_body:
        return out

    # Corners: one token per corner; normalise "a//c" to "a 0 c" and "/" to " ", then every corner of
    # the file must give the same number k of integers (1: v, 2: v/vt, 3: v/vt/vn or v//vn).
    joined = b"\n".join(f_body)
    _, _, corners = count_tokens(joined)
    if (corners == 0).any():
        bad = int(np.flatnonzero(corners == 0)[0])
        raise InputError("face with no vertices", path=path, where=f"line {int(f_lines[bad])}")
    ints = parse_text_table(joined.replace(b"//", b"/0/").replace(b"/", b" "), path, line_numbers=f_lines)
    k = int(ints.counts[0] // corners[0])
    if k not in (1, 2, 3) or (ints.counts != k * corners).any():
        bad = int(np.flatnonzero(ints.counts != k * corners)[0]) if k in (1, 2, 3) else 0
        raise InputError("face corners mix different forms (v, v/vt, v//vn, v/vt/vn)", path=path,
                         where=f"line {int(f_lines[bad])}")  # fmt: skip
    table = ints.values.reshape(-1, k).astype(np.int64)
    corner_line = np.repeat(f_lines, corners)
    n = len(out.vertices)
    vi = _resolve(table[:, 0], np.searchsorted(v_lines, corner_line), n, path, corner_line, "vertex")
    tris, face = fan_triangulate(vi, corners)
    out.faces, out.face_rows = tris, f_lines[face]
    if corners.min() < 3:
        warn(f"{path}: {int((corners < 3).sum())} faces with fewer than 3 corners skipped")

    has_vt = k >= 2 and (table[:, 1] != 0).any()
    if has_vt:
        missing = table[:, 1] == 0
        raw = np.where(missing, 1, table[:, 1]) if len(vt) else table[:, 1]
        ti = _resolve(raw, np.searchsorted(vt_lines, corner_line), len(vt), path, corner_line, "texture coordinate")
        corner_uv = np.where(missing[:, None], 0.0, np.nan_to_num(vt[ti]))
        uvs = fan_triangulate(corner_uv.astype(np.float32), corners)[0]
    if k == 3 and (table[:, 2] != 0).any():
        has = table[:, 2] != 0
        ni = _resolve(np.where(has, table[:, 2], 1), np.searchsorted(vn_lines, corner_line), len(vn), path,
                      corner_line, "normal")  # fmt: skip
        normal = np.where(has[:, None], np.nan_to_num(vn[ni]), 0.0)
        sums = np.stack([np.bincount(vi, normal[:, c], minlength=n) for c in range(3)], axis=1)
        length = np.linalg.norm(sums, axis=1, keepdims=True)
        out.normals = np.divide(sums, length, out=np.zeros_like(sums), where=length > 0).astype(np.float32)

    # Materials and textures.
    mtl_body, _ = _select(lines, b"mtllib")
    materials: dict[str, dict] = {}
    sources: list[Path] = []
    for name in mtl_body:
        file = path.parent / name.strip().decode("utf-8", "replace").replace("\\", "/")
        if file.is_file():
            materials.update(read_mtl(file))
            sources.append(file)
        else:
            warn(f"{path}: mtllib {file.name!r} not found; materials ignored")
    use_body, use_lines = _select(lines, b"usemtl")
    names = [u.strip().decode("utf-8", "replace") for u in use_body]
    group_of_line = np.searchsorted(use_lines, out.face_rows) - 1  # -1: before any usemtl
    used = sorted(set(group_of_line.tolist()))
    mats = {g: materials.get(names[g]) if g >= 0 else None for g in used}
    maps = {g: m["map_Kd"] for g, m in mats.items() if m and m["map_Kd"] is not None}
    out.sources = tuple(sources)
    if not maps:
        if has_vt and materials:
            warn(f"{path}: texture coordinates ignored: no material has a map_Kd texture")
        return out
    if not has_vt:
        warn(f"{path}: map_Kd textures ignored: the faces have no texture coordinates")
        return out
    files = sorted(set(maps.values()))
    textures: dict[Path, Texture] = {}
    for g, file in maps.items():
        if file not in textures:
            textures[file] = texture_from_file(file, path=mats[g]["mtl"], where=f"material {names[g]!r}, map_Kd")
    out.sources += tuple(files)
    if len(files) == 1 and len(maps) == len(used):
        out.texture, out.uvs = textures[files[0]], uvs
        return out
    # Several images, or textured and untextured faces: one atlas.
    atlas_items: list[Texture] = [textures[f] for f in files]
    slot = {}
    for g in used:
        if g in maps:
            slot[g] = files.index(maps[g])
        else:
            kd = mats[g]["Kd"] if mats[g] and mats[g]["Kd"] is not None else np.ones(3)
            atlas_items.append(solid_texture(np.clip(np.rint(kd * 255), 0, 255)))
            slot[g] = len(atlas_items) - 1
    lut = np.zeros(len(names) + 1, np.int64)
    lut[np.asarray(list(slot)) + 1] = list(slot.values())
    group = lut[group_of_line + 1]
    plain = ~np.isin(group_of_line, list(maps))
    uvs = np.where(plain[:, None, None], np.float32(0.5), uvs)
    out.texture, out.uvs = pack_atlas(atlas_items, uvs, group, path=path)
    width, height = out.texture.size
    warn(f"{path}: {len(atlas_items)} material images packed into one {width}x{height} atlas")
    return out


READERS = {"obj": read_obj}
