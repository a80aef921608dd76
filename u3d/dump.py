"""Text listing of a U3D file's blocks and their decoded fields (``python -m u3d dump FILE``),
then what the whole file decodes to: each mesh at its full resolution, each texture's image.

The summary comes from :func:`u3d.decode`, so a stream that does not decode (a damaged
progressive continuation, a file without a header) ends the listing with its DecodeError."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import fields, is_dataclass

import numpy as np

from .blocks import read_blocks
from .reader import decode, image_size
from .records import ModifierChain, UnknownBlock

__all__ = ["dump_lines", "summary_lines"]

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


def summary_lines(data: bytes) -> Iterator[str]:
    """What the file decodes to: one line per mesh (full resolution) and per texture.

    Raises :class:`u3d.DecodeError` when the file does not decode."""
    f = decode(data)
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
