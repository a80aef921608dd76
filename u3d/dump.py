"""Text listing of a U3D file's blocks and their decoded fields (``python -m u3d dump FILE``),
then the block sequence (one short line per block: priorities, resolution ranges), then what the
whole file decodes to: each mesh at its full resolution, each texture's image.

The summary comes from :func:`u3d.decode`, so a stream that does not decode (a damaged
progressive continuation, a file without a header) ends the listing with its DecodeError."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import fields, is_dataclass

import numpy as np

from .blocks import read_blocks
from .reader import decode, image_size
from .records import BaseMesh, MeshDeclaration, ModifierChain, PriorityUpdate, ProgressiveMesh, UnknownBlock

__all__ = ["dump_lines", "summary_lines", "block_sequence"]

_ARRAY_ROWS = 3  # rows of each array shown


def _value(v) -> str:
    if isinstance(v, np.ndarray):
        head = np.array2string(v[:_ARRAY_ROWS], threshold=50, precision=6).replace("\n", "")
        more = f" ... ({len(v)} rows)" if len(v) > _ARRAY_ROWS else ""
        return f"{v.dtype}{list(v.shape)} {head}{more}"
    if isinstance(v, bytes):
        return f"<{len(v)} bytes {v[:16].hex()}{'...' if len(v) > 16 else ''}>"
    if isinstance(v, float):
        return f"{v:.9g}"
    if isinstance(v, tuple) and v and all(isinstance(x, float) for x in v):
        return "(" + ", ".join(f"{x:.6g}" for x in v) + ")"
    return repr(v)


def _record_lines(rec, offset: int | None, depth: int) -> Iterator[str]:
    pad = "  " * depth
    where = f"@{offset} " if offset is not None else ""
    code = f" {rec.block_type:#010x}" if isinstance(rec, UnknownBlock) else ""
    yield f"{pad}{where}{type(rec).__name__}{code}"
    for f in fields(rec):
        value = getattr(rec, f.name)
        if f.name == "blocks" and isinstance(rec, ModifierChain):
            continue
        if f.name == "metadata" and not value:
            continue
        if isinstance(value, tuple) and value and is_dataclass(value[0]):
            yield f"{pad}  {f.name}:"
            for item in value:
                yield f"{pad}    {item!r}"
        else:
            yield f"{pad}  {f.name} = {_value(value)}"
    if isinstance(rec, ModifierChain):
        for child in rec.blocks:
            yield from _record_lines(child, None, depth + 1)


def dump_lines(data: bytes) -> Iterator[str]:
    """One line per block and per field; arrays show their first rows."""
    for rec, offset in read_blocks(data):
        yield from _record_lines(rec, offset, 0)


def _shape(rec) -> str:
    name = type(rec).__name__
    if isinstance(rec, PriorityUpdate):
        return f"{name} {rec.priority}"
    if isinstance(rec, ProgressiveMesh):
        return f"{name} {rec.name!r} {rec.start_resolution}..{rec.end_resolution}"
    if isinstance(rec, BaseMesh):
        return f"{name} {rec.name!r} {len(rec.positions)} positions {rec.face_count} faces"
    if isinstance(rec, MeshDeclaration):
        return f"{name} {rec.name!r} resolution {rec.min_resolution}..{rec.max_resolution}"
    if isinstance(rec, UnknownBlock):
        return f"{name} {rec.block_type:#010x}"
    if isinstance(rec, ModifierChain):
        return f"{name} {rec.name!r} [{', '.join(_shape(b) for b in rec.blocks)}]"
    return name


def block_sequence(data: bytes) -> list[str]:
    """One short line per top-level block: its kind, and for priority updates the priority, for
    mesh blocks the name and resolutions (a progressive block's start..end), for modifier chains
    the blocks inside."""
    return [_shape(rec) for rec, _ in read_blocks(data)]


def summary_lines(data: bytes) -> Iterator[str]:
    """The block sequence (:func:`block_sequence`), then what the file decodes to: one line per
    mesh (full resolution) and per texture.

    Raises :class:`u3d.DecodeError` when the file does not decode."""
    f = decode(data)
    yield "sequence:"
    for line in block_sequence(data):
        yield f"  {line}"
    yield "decoded:"
    for name, mesh in f.meshes.items():
        c = mesh.counts
        d = mesh.declaration
        res = f" resolution {d.min_resolution}..{d.max_resolution}" if mesh.progressive else ""
        yield (f"  mesh {name!r}: {c['positions']} positions, {c['faces']} faces, {c['normals']} normals,"
               f" {c['diffuse']} diffuse colours, {c['texcoords']} texcoords{res}")
    for name, texture in f.textures.items():
        sizes = ", ".join(f"{w}x{h}" for w, h in (image_size(texture, i) for i in range(len(texture.images))))
        yield f"  texture {name!r}: declared {texture.declaration.width}x{texture.declaration.height}, image {sizes}"
