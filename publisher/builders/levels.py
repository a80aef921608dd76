"""The level files, ``lods/``: every level as binary PLY (and glTF binary), the textures they name,
and whether the licence lets the deliverable carry them.

    built = build(lods, origin, segments, project)     # Built[LevelsFacts]

The files are always made (the reports measure them); ``built.files`` holds only those the deliverable
carries: the formats of ``outputs.lod_meshes``, none when :func:`meshes_withheld` says why not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..archival_glb import encode_archival_glb
from ..config import Project
from ..ingest import write_ply
from ..model import Lod, Segment
from ..software import versions
from .built import Built

__all__ = ["NAME", "MAKES", "LevelFile", "LevelsFacts", "build", "lod_files", "texture_files", "encode_png",
           "meshes_withheld", "delivered_meshes", "Withholding"]

NAME = "levels"
MAKES = ("lods/<level>.ply", "lods/<level>.glb", "lods/<level>.png", "lods/full.jpg")


@dataclass(frozen=True)
class LevelFile:
    """One level's files as made (carried or not): faces; ply, glb, texture : bytes (None: not made);
    texture_file : the texture's name under lods/ (a passed-through JPEG is shared by the levels using it)."""

    level: str
    faces: int
    ply: int
    glb: int | None
    texture: int | None
    texture_file: str | None


@dataclass(frozen=True)
class LevelsFacts:
    """levels : every level, "full" first; withheld : why lods/ is left out (the licence), or None when
    carried; formats : the formats carried ("ply", "glb"), () when withheld."""

    levels: tuple[LevelFile, ...]
    withheld: Withholding | None
    formats: tuple[str, ...]

    @property
    def ply_sizes(self) -> dict[str, int]:
        return {f.level: f.ply for f in self.levels}


def encode_png(image: np.ndarray) -> bytes:
    """PNG bytes of an (h, w, 3|4) uint8 image (deterministic: no timestamps; zlib level 3 is half
    the time of level 6 for 15 % more bytes on baked scan textures)."""
    import io

    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(image).save(buffer, format="PNG", optimize=False, compress_level=3)
    return buffer.getvalue()


def texture_files(lods: list[Lod]) -> dict[str, tuple[str, bytes, str]]:
    """Level name -> (file name under lods/, bytes, mime) of its texture, for the textured levels.

    A texture read from a file and never changed (the levels of a textured mesh share it) is written
    once, as its own bytes, named after the first level using it (``full.jpg``): re-encoding a JPEG
    as PNG made a 2 MB photograph 13 MB, once per level. A baked texture is a PNG per level
    (encoded in threads: zlib releases the GIL)."""
    from concurrent.futures import ThreadPoolExecutor

    out: dict[str, tuple[str, bytes, str]] = {}
    passed: dict[int, tuple[str, bytes, str]] = {}  # id(texture) -> its file
    baked = []
    for lod in lods:
        texture = lod.mesh.texture
        if texture is None:
            continue
        if texture.encoded is not None and texture.mime in ("image/jpeg", "image/png"):
            if id(texture) not in passed:
                suffix = ".jpg" if texture.mime == "image/jpeg" else ".png"
                passed[id(texture)] = (f"{lod.name}{suffix}", texture.encoded, texture.mime)
            out[lod.name] = passed[id(texture)]
        else:
            baked.append(lod)
    with ThreadPoolExecutor(max_workers=2) as pool:
        pngs = pool.map(lambda lod: encode_png(lod.mesh.texture.image), baked)
        for lod, png in zip(baked, pngs):
            out[lod.name] = (f"{lod.name}.png", png, "image/png")
    return out


def lod_files(lods: list[Lod], origin: np.ndarray, segments: tuple[Segment, ...] = (),
              glb: bool = False) -> dict[str, bytes]:
    """``lods/<name>.ply`` for every level (binary PLY; absolute coordinates when ``origin`` (3,) is not
    zero), the textures they name (see :func:`texture_files`) and, with ``glb``, ``lods/<name>.glb``
    (glTF binary, one node per segment, texture embedded) for every level with faces."""
    return _level_files(lods, texture_files(lods), origin, segments, glb)


def _level_files(lods, textures, origin, segments, glb) -> dict[str, bytes]:
    files: dict[str, bytes] = {}
    for lod in lods:
        texture = textures.get(lod.name)
        if texture:
            files[f"lods/{texture[0]}"] = texture[1]
        files[f"lods/{lod.name}.ply"] = write_ply(lod.mesh, origin=origin,
                                                  texture_file=texture[0] if texture else None)
        if glb and segments and not lod.mesh.is_point_cloud:
            files[f"lods/{lod.name}.glb"] = encode_archival_glb(lod, segments, origin,
                                                                texture[1:] if texture else None)
    return files


_WITHHELD_PREFIXES = ("https://rightsstatements.org/vocab/InC", "http://rightsstatements.org/vocab/InC",
                      "LicenseRef-", "NOASSERTION")


@dataclass(frozen=True)
class Withholding:
    """Why the level meshes are left out: ``reason`` for readers of the rights pages, ``remedy`` for
    the project's author; ``str()`` is both (the build's warning and the manifest's lods_withheld)."""

    reason: str
    remedy: str = ""

    def __str__(self) -> str:
        return f"{self.reason} ({self.remedy})" if self.remedy else self.reason


def meshes_withheld(project: Project) -> Withholding | None:
    """Why the level meshes must not be handed on (outputs.redistribution, or with "auto" the
    licence: an In Copyright statement, a LicenseRef- or NOASSERTION), or None when they may be."""
    setting, licence = project.outputs.redistribution, project.object.licence
    if setting == "forbidden":
        return Withholding("outputs.redistribution is \"forbidden\"")
    if setting == "auto" and licence.startswith(_WITHHELD_PREFIXES):
        return Withholding(f"the licence {licence} does not allow redistribution",
                           "set outputs.redistribution = \"allowed\" if the rights holder agrees")
    return None


_SUFFIXES = {"ply": (".ply", ".png", ".jpg"), "glb": (".glb",)}


def delivered_meshes(meshes: dict[str, bytes], project: Project) -> dict[str, bytes]:
    """The level files the deliverable carries: the formats of ``outputs.lod_meshes`` (a PLY's PNG
    goes with it), none when :func:`meshes_withheld`."""
    if meshes_withheld(project):
        return {}
    suffixes = tuple(s for f in set(project.outputs.lod_meshes) for s in _SUFFIXES[f])
    return {name: data for name, data in meshes.items() if name.endswith(suffixes)}


def build(lods: list[Lod], origin: np.ndarray, segments: tuple[Segment, ...], project: Project) -> Built[LevelsFacts]:
    """The level files of ``lods`` that the deliverable carries, and the facts of every one made."""
    textures = texture_files(lods)
    made = _level_files(lods, textures, origin, segments, "glb" in project.outputs.lod_meshes)
    levels = tuple(LevelFile(lod.name, lod.mesh.n_faces, len(made[f"lods/{lod.name}.ply"]),
                             len(made[f"lods/{lod.name}.glb"]) if f"lods/{lod.name}.glb" in made else None,
                             len(textures[lod.name][1]) if lod.name in textures else None,
                             textures[lod.name][0] if lod.name in textures else None)
                   for lod in lods)
    carried = delivered_meshes(made, project)
    formats = tuple(f for f in ("ply", "glb") if any(name.endswith(f".{f}") for name in carried))
    software = versions(("pillow",)) if textures else {}
    return Built(NAME, carried, LevelsFacts(levels, meshes_withheld(project), formats), software)
