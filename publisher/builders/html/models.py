"""Which levels the page carries, and each one as a GLB (meshopt or Draco, quantised, JPEG texture)."""

from __future__ import annotations

import io
from collections.abc import Callable

import numpy as np

from ...config import HtmlSettings
from ...errors import ConfigError
from ...model import Lod, Segment, Texture
from .draco_decoder import decoder_files
from .draco_glb import encode_draco_glb
from .geometry import position_grid, split_parts
from .meshopt_glb import encode_meshopt_glb
from .page_glb import GlbTexture

__all__ = ["choose_lods", "log_spread", "lighter_levels", "encode_texture", "encode_lod", "encode_levels",
           "CODECS"]

CODECS = ("meshopt", "draco")


def choose_lods(lods: tuple[Lod, ...], settings: HtmlSettings) -> list[Lod]:
    """The levels the page carries, most faces first (the viewer shows the last one first; with "auto",
    :func:`lighter_levels` then makes it the lightest).

    ``settings.lods`` names them, or is "auto": the quadric (and original) levels with at most
    ``max_faces`` faces, thinned to ``max_levels`` spread evenly in log(faces) from the largest to the
    smallest (see :func:`log_spread`; remeshed variants only when nothing else fits). Point-cloud levels are skipped.
    """
    by_name = {lod.name: lod for lod in lods}
    if settings.lods != "auto":
        missing = [name for name in settings.lods if name not in by_name]
        if missing:
            raise ConfigError(f"no level named {', '.join(missing)} (levels: {', '.join(by_name)})",
                              where="html.lods")
        chosen = [by_name[name] for name in settings.lods]
    else:
        meshes = [lod for lod in lods if lod.mesh.n_faces and lod.mesh.n_faces <= settings.max_faces]
        chosen = [lod for lod in meshes if lod.method != "remesh"] or meshes
        if not chosen:
            smallest = min((lod for lod in lods if lod.mesh.n_faces), key=lambda lod: lod.mesh.n_faces,
                           default=None)
            if smallest is None:
                raise ConfigError("no level has faces: the page shows surfaces only", where="html.lods")
            chosen = [smallest]
        chosen.sort(key=lambda lod: -lod.mesh.n_faces)
        if len(chosen) > settings.max_levels:
            chosen = [chosen[i] for i in log_spread([lod.mesh.n_faces for lod in chosen], settings.max_levels)]
    return sorted(chosen, key=lambda lod: -lod.mesh.n_faces)


def log_spread(face_counts: list[int], k: int) -> list[int]:
    """Indices of ``k`` of the levels (face counts in decreasing order), always the first and the last,
    the others nearest to an even spacing of log(faces) between them; each level is picked once.

    Carrying full, d10 and d1 costs 1.11 times the full level's data, where full, d50 and d1 cost 1.51
    times: the smaller levels exist so a weak device can draw something at once, and a factor of ten
    between neighbours is what screen-size switching needs."""
    logs = np.log(np.maximum(np.asarray(face_counts, np.float64), 1.0))
    targets = np.linspace(logs[0], logs[-1], k)
    picked: list[int] = [0]
    for target in targets[1:-1]:
        free = [i for i in range(1, len(logs) - 1) if i not in picked]
        picked.append(min(free, key=lambda i: (abs(logs[i] - target), i)))
    picked.append(len(logs) - 1)
    return sorted(set(picked))


def lighter_levels(lods: list[Lod], glbs: list[bytes],
                   page_bytes: Callable[[bytes], int]) -> tuple[list[Lod], list[bytes]]:
    """The levels (most faces first, with their GLBs) each weighing fewer page bytes than every larger
    one kept: a level that is coarser yet no lighter than its parent shows less and no sooner, so it is
    left out. The largest is always kept, and the last one, which the viewer shows first, is the
    lightest to unpack, decode and draw. ``page_bytes(data)`` is what ``data`` weighs in the page."""
    kept_lods, kept_glbs, lightest = [], [], None
    for lod, glb in zip(lods, glbs):
        weight = page_bytes(glb)
        if lightest is None or weight < lightest:
            kept_lods.append(lod)
            kept_glbs.append(glb)
            lightest = weight
    return kept_lods, kept_glbs


def encode_texture(texture: Texture, size: int, quality: int) -> GlbTexture:
    """JPEG of ``texture`` whose longer edge is at most ``size`` pixels (Lanczos downscale; no metadata,
    so the bytes depend only on the pixels). Progressive: the same coefficients, so the same pixels as a
    baseline JPEG, in 4-5 % fewer bytes (the Bali mask's texture: 596 -> 573 kB at 2048 px), decoded
    about 30 ms slower at 2048 px by Chromium's createImageBitmap (off the main thread)."""
    from PIL import Image

    image = Image.fromarray(np.asarray(texture.image)[..., :3])
    if max(image.size) > size:
        scale = size / max(image.size)
        image = image.resize((max(1, round(image.width * scale)), max(1, round(image.height * scale))),
                             Image.Resampling.LANCZOS)
    buffer = io.BytesIO()
    image.save(buffer, format="JPEG", quality=quality, optimize=True, progressive=True)
    return GlbTexture(buffer.getvalue(), "image/jpeg")


def encode_lod(lod: Lod, segments: tuple[Segment, ...], settings: HtmlSettings, codec: str = "meshopt") -> bytes:
    """The GLB of one level: a node per segment named by its id, ``codec`` "meshopt"
    (:func:`.meshopt_glb.encode_meshopt_glb`) or "draco" (:func:`.draco_glb.encode_draco_glb`), on the same
    position grid; vertex normals only with ``settings.normals`` "stored"."""
    if codec not in CODECS:
        raise ValueError(f"unknown codec {codec!r}")
    mesh = lod.mesh
    grid = position_grid(mesh, settings.position_bits)
    parts = split_parts(mesh, segments, grid, normals=settings.normals == "stored")
    if not parts:
        raise ConfigError(f"level {lod.name}: no face belongs to any segment", where="html")
    texture = None
    if mesh.texture is not None and mesh.uvs is not None:
        texture = encode_texture(mesh.texture, settings.texture_size, settings.texture_quality)
    if codec == "draco":
        return encode_draco_glb(parts, grid, texture=texture, name=lod.name, uv_bits=settings.uv_bits)
    return encode_meshopt_glb(parts, grid, texture=texture, name=lod.name, uv_bits=settings.uv_bits)


def encode_levels(lods: list[Lod], segments: tuple[Segment, ...], settings: HtmlSettings,
                  page_bytes: Callable[[bytes], int]) -> tuple[str, list[bytes]]:
    """The codec of the page and the GLB of each level in it.

    ``settings.codec`` "meshopt" or "draco" is taken as it is; "auto" encodes the levels both ways and
    keeps the smaller page: ``page_bytes(data)`` is what ``data`` weighs in the page (its text
    encoding, after gzip), and Draco's side also pays for the decoder the page must then carry.
    """
    if settings.codec != "auto":
        return settings.codec, [encode_lod(lod, segments, settings, settings.codec) for lod in lods]
    meshopt = [encode_lod(lod, segments, settings, "meshopt") for lod in lods]
    draco = [encode_lod(lod, segments, settings, "draco") for lod in lods]
    decoder = decoder_files()
    draco_page = sum(map(page_bytes, draco)) + page_bytes(decoder.wasm) + page_bytes(decoder.wrapper.encode())
    if draco_page < sum(map(page_bytes, meshopt)):
        return "draco", draco
    return "meshopt", meshopt
