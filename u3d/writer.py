"""``encode``: a scene to the bytes of a U3D file.

Sizes are known before anything is written: the blocks are serialised first, then the file
header (whose size is fixed) is made with the exact declaration and file sizes.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor

from .blocks import write_block
from .build import LAYOUTS, declarations_and_continuations
from .errors import SceneError
from .progressive import Progressive
from .records import FileHeader, Profile
from .scene import Scene
from .validate import U32_MAX, validate_scene

__all__ = ["encode"]

UTF8 = 106  # IANA MIBenum of UTF-8, the header's character encoding


def encode(scene: Scene, *, no_compression: bool = False, units_scale: float | None = None,
           progressive: Progressive | None = None, threads: int | None = None, layout: str = "sdk") -> bytes:
    """The U3D file of scene.

    no_compression : set profile bit 0x4: every value plain, no arithmetic coding (the reference
        decoder reads it; Acrobat's support is unknown, so not the default)
    units_scale    : metres per scene unit (profile bit 0x8), e.g. 0.001 for millimetres
    progressive    : ``u3d.Progressive(position_step=..., uv_step=2**-14)``: write each mesh
        without normals (vertex colours and UVs allowed) as vertex splits (clause 9.6.1.3),
        positions quantised to position_step scene units and the updates' UVs to uv_step (both
        decoded within half a step); other meshes, and every mesh when no_compression is set,
        are written as base meshes. None (the default) writes base meshes only.
    threads        : how many meshes are coded at once (None: one per CPU); each mesh is coded
        on its own, so the bytes do not depend on it
    layout         : "sdk" (the default) writes the blocks as the reference SDK's writer does:
        priority updates, progressive meshes without a base mesh (minimum resolution 0) in
        blocks of at most 4,096 updates; "single" a small base mesh and one block per
        progressive mesh, no priority updates (see :mod:`u3d.build`)
    Raises :class:`u3d.SceneError` naming the node and field of the first problem.
    """
    validate_scene(scene)
    if not (isinstance(layout, str) and layout in LAYOUTS):
        raise SceneError("<file>", "layout", f"must be one of {', '.join(map(repr, LAYOUTS))}, not {layout!r}")
    profile = Profile.NO_COMPRESSION if no_compression else Profile.BASE
    if units_scale is not None:
        if not (isinstance(units_scale, (int, float)) and math.isfinite(units_scale) and units_scale > 0):
            raise SceneError("<file>", "units_scale", f"must be a positive finite number, not {units_scale!r}")
        profile |= Profile.DEFINED_UNITS
    if progressive is not None:
        if not isinstance(progressive, Progressive):
            raise SceneError("<file>", "progressive",
                             f"must be a u3d.Progressive or None, not {type(progressive).__name__}")
        step = progressive.position_step
        if not (isinstance(step, (int, float)) and not isinstance(step, bool) and math.isfinite(step) and step > 0):
            raise SceneError("<file>", "progressive.position_step", f"must be a positive finite number, not {step!r}")
        uv_step = progressive.uv_step
        if not (isinstance(uv_step, (int, float)) and not isinstance(uv_step, bool) and math.isfinite(uv_step)
                and uv_step > 0):
            raise SceneError("<file>", "progressive.uv_step", f"must be a positive finite number, not {uv_step!r}")
        if no_compression:
            progressive = None
    if threads is None:
        threads = os.cpu_count() or 1
    if not (isinstance(threads, int) and not isinstance(threads, bool) and threads >= 1):
        raise SceneError("<file>", "threads", f"must be a positive integer or None, not {threads!r}")
    with ThreadPoolExecutor(max_workers=threads) as pool:
        declarations, continuations = declarations_and_continuations(scene, progressive, pool.map, layout)
        decl_bytes = [write_block(r) for r in declarations]
        cont_bytes = list(pool.map(lambda rec: write_block(rec, no_compression=no_compression), continuations))
    for rec, data in zip(continuations, cont_bytes):
        if len(data) - 12 > U32_MAX:
            raise SceneError(rec.name, "mesh", "the block is larger than 4 GiB, past its U32 size field")
    header_size = len(write_block(FileHeader(0, 0, profile, 0, 0, UTF8, units_scale)))
    declaration_size = header_size + sum(map(len, decl_bytes))
    file_size = declaration_size + sum(map(len, cont_bytes))
    header = write_block(FileHeader(0, 0, profile, declaration_size, file_size, UTF8, units_scale))
    return b"".join([header, *decl_bytes, *cont_bytes])
