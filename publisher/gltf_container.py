"""The glTF 2.0 binary container (GLB) and the specification's numeric tables, shared by every GLB writer
(:mod:`publisher.archival_glb`, :mod:`publisher.builders.html.meshopt_glb`,
:mod:`publisher.builders.html.draco_glb`) and both readers (:mod:`publisher.ingest.gltf`,
:mod:`publisher.builders.html.glb_read`).

Layout (glTF 2.0, section 4.4 "GLB File Format Specification")::

    header  <4sII  magic b"glTF", version 2, total length in bytes
    chunk   <I4s   length, type b"JSON" | b"BIN\\0", then the chunk data
    JSON chunk first, padded with spaces to 4 bytes; the optional BIN chunk next, padded with zeros

Padding keeps every chunk (and so every bufferView that starts on a 4-byte boundary of the BIN chunk)
4-byte aligned from the start of the file.
"""

from __future__ import annotations

import json
import struct

import numpy as np

__all__ = ["GlbError", "pack_glb", "unpack_glb", "glb_chunks", "pad", "texture_entries", "COMPONENT_DTYPES",
           "ACCESSOR_WIDTHS"]

MAGIC, VERSION = b"glTF", 2
HEADER = struct.Struct("<4sII")  # section 4.4.3.1 "Header"
CHUNK = struct.Struct("<I4s")  # section 4.4.3.2 "Chunks"
JSON_CHUNK, BIN_CHUNK = b"JSON", b"BIN\0"
ALIGNMENT = 4

# Section 3.6.2.2 "Accessor Data Types": componentType and the little-endian numpy dtype it stores.
BYTE, UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT, UNSIGNED_INT, FLOAT = 5120, 5121, 5122, 5123, 5125, 5126
COMPONENT_DTYPES = {BYTE: np.dtype("<i1"), UNSIGNED_BYTE: np.dtype("<u1"), SHORT: np.dtype("<i2"),
                    UNSIGNED_SHORT: np.dtype("<u2"), UNSIGNED_INT: np.dtype("<u4"), FLOAT: np.dtype("<f4")}
"""componentType -> numpy dtype of one component."""
ACCESSOR_WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
"""Accessor type -> components per element."""

# Section 5.11 "BufferView": target hints.
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
# Section 5.24.2 "Mesh Primitive" mode.
POINTS, TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN = 0, 4, 5, 6
# Section 5.26 "Sampler": filters and wrapping.
LINEAR, LINEAR_MIPMAP_LINEAR, CLAMP_TO_EDGE = 9729, 9987, 33071

DRACO = "KHR_draco_mesh_compression"
"""The extension of Draco-compressed primitives (the page's Draco GLB writes them, ingest reads them)."""

ASSET = {"version": "2.0", "generator": "heritage-publisher"}
"""The ``asset`` object every GLB we write carries (copy it: writers own their document)."""


class GlbError(ValueError):
    """A GLB container that cannot be read; the message says which part is wrong, in one line."""


def pad(data: bytes, fill: bytes = b"\0") -> bytes:
    """``data`` followed by ``fill`` bytes up to a multiple of 4 (zeros for binary, a space for JSON)."""
    return data + fill * (-len(data) % ALIGNMENT)


def texture_entries(image_view: int, mime: str) -> dict:
    """The ``images``, ``samplers`` and ``textures`` of one embedded base-colour image (texture 0): the
    image in bufferView ``image_view`` ("image/jpeg" or "image/png"), sampled linearly with mipmaps and
    clamped at the edges (a scan's texture atlas does not repeat)."""
    return {"images": [{"bufferView": image_view, "mimeType": mime}],
            "samplers": [{"magFilter": LINEAR, "minFilter": LINEAR_MIPMAP_LINEAR, "wrapS": CLAMP_TO_EDGE,
                          "wrapT": CLAMP_TO_EDGE}],
            "textures": [{"sampler": 0, "source": 0}]}


def pack_glb(document: dict, binary: bytes, *, sort_keys: bool = False) -> bytes:
    """The GLB of ``document`` (compact JSON, keys in insertion order unless ``sort_keys``) and the BIN
    chunk ``binary``, left out when empty. The caller's ``buffers[0].byteLength`` must be
    ``len(pad(binary))``: the chunk is padded here."""
    text = pad(json.dumps(document, separators=(",", ":"), sort_keys=sort_keys).encode("utf-8"), b" ")
    chunks = [CHUNK.pack(len(text), JSON_CHUNK), text]
    if binary:
        binary = pad(bytes(binary))
        chunks += [CHUNK.pack(len(binary), BIN_CHUNK), binary]
    total = HEADER.size + sum(len(c) for c in chunks)
    return b"".join([HEADER.pack(MAGIC, VERSION, total), *chunks])


def unpack_glb(data: bytes) -> tuple[bytes, bytes | None]:
    """The JSON chunk and the BIN chunk (None when there is none) of a GLB; bytes after the length the
    header gives are ignored. Raises :class:`GlbError` saying what is wrong."""
    if len(data) < HEADER.size:
        raise GlbError(f"corrupt GLB: {len(data)} bytes is shorter than the {HEADER.size}-byte header")
    magic, version, length = HEADER.unpack_from(data)
    if magic != MAGIC:
        raise GlbError(f"corrupt GLB: magic is {magic!r}, not {MAGIC!r}")
    if version != VERSION:
        raise GlbError(f"GLB version {version} is not supported (only glTF 2.0)")
    if length > len(data):
        raise GlbError(f"corrupt GLB: truncated, the header says {length} bytes, the file has {len(data)}")
    chunks: list[tuple[bytes, bytes]] = []
    offset = HEADER.size
    while offset + CHUNK.size <= length:
        size, kind = CHUNK.unpack_from(data, offset)
        offset += CHUNK.size
        if offset + size > length:
            raise GlbError(f"corrupt GLB: chunk {len(chunks)} runs past the end of the file")
        chunks.append((kind, data[offset: offset + size]))
        offset += size
    if not chunks or chunks[0][0] != JSON_CHUNK:
        raise GlbError("corrupt GLB: the first chunk is not JSON")
    binary = next((body for kind, body in chunks[1:] if kind == BIN_CHUNK), None)
    return chunks[0][1], binary


def glb_chunks(data: bytes) -> tuple[dict, bytes]:
    """The parsed JSON document and the BIN chunk (b"" when there is none) of a GLB; :class:`GlbError`
    when the container or its JSON cannot be read."""
    text, binary = unpack_glb(data)
    try:
        document = json.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise GlbError(f"corrupt glTF: the JSON cannot be read ({exc})") from None
    return document, binary or b""
