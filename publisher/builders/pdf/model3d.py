"""Segments of a level of detail as a U3D scene: one part of the model tree per segment.

Each segment becomes a node named by its id (ASCII, no dots): a Model node, or, with
``split_models``, a Group node whose children ``<id>-0``, ``<id>-1``, ... are spatially compact
sub-models of at most ``piece_vertices`` vertices (their face indices are then coded in small static
contexts instead of plain 32-bit values). The human name, description, material and period go into
the node's metadata. Colour is the level's texture (embedded as JPEG) or its vertex colours,
quantised to ``colour_bits``; positions are snapped to a power-of-two grid; normals are left out
unless asked for (viewers recompute them). With ``mesh_encoding = "progressive"`` the meshes u3d can
write progressively (every mesh without normals, see :func:`u3d.build.writes_progressively`) are one
model per segment (pieces under a group past ``PROGRESSIVE_PIECE_VERTICES``), coded as vertex
splits on that grid (UVs on u3d's 2^-14 grid), in the block layout ``u3d_layout``.

Annotations become markers (:mod:`.markers`): a group ``annotations`` (metadata name "Annotations",
a model-tree part the reader can hide) holding one small ball per annotation, named ``note-<id>``.
"""

from __future__ import annotations

import io
import re
import zlib
from dataclasses import dataclass

import numpy as np

import u3d
from u3d.build import writes_progressively
from u3d.layout import power_of_two_step, snap_positions
from u3d.pieces import split_compact

from ...config import PdfSettings
from ...errors import StageError
from ...model import Annotation, Lod, Mesh, Segment
from .markers import Marker, marker_scene_parts

__all__ = ["Part", "Model3D", "build_model3d", "choose_lod", "position_step", "quantise_colours"]

_NODE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]*$")
SHADER, MATERIAL, TEXTURE = "surface", "surface-material", "surface-texture"
AUTO_GRID_BITS = 14
"""position_step = "auto": the grid step is the diagonal / 2**14, rounded down to a power of two."""
PROGRESSIVE_PIECE_VERTICES = 0x3FFE
"""The most vertices of one progressive model: a vertex split codes its split position (and a new
face its third position, when not local) in the static context of the resolution, which past
0x3FFE positions becomes a plain 32-bit value (clause 10.4); so larger segments are cut into
compact pieces under a group, as split_models does (nefertiti: 14 % smaller, ankylosaurus 6 %)."""


@dataclass(frozen=True)
class Part:
    """One segment in the U3D file.

    node : the segment's node name (its id); models : every model node drawing it (``(node,)``
    when not split); faces, vertices : totals written for it (vertices repeated on cuts counted)
    """

    segment: Segment
    node: str
    models: tuple[str, ...]
    faces: int
    vertices: int

    @property
    def node_names(self) -> tuple[str, ...]:
        """The node and its sub-models: what a view lists to show or hide the segment."""
        return (self.node,) if self.models == (self.node,) else (self.node, *self.models)


@dataclass(frozen=True)
class Model3D:
    """The encoded model: ``data`` the U3D bytes; ``parts`` in segment order; ``lod`` the level used;
    ``step`` the position grid (None: not snapped); ``textured``; ``flate_size`` zlib level 6 size."""

    data: bytes
    parts: tuple[Part, ...]
    lod: Lod
    step: float | None
    textured: bool
    normals: bool
    colour_bits: int | None
    progressive: int = 0
    """How many of the parts are coded progressively (base mesh plus vertex splits)."""
    markers: tuple[Marker, ...] = ()
    """One marker node per annotation, in annotation order (empty without annotations)."""
    marker_group: str | None = None
    """The group node holding the markers, or None without annotations."""

    @property
    def flate_size(self) -> int:
        return len(zlib.compress(self.data, 6))

    @property
    def segment_node_names(self) -> tuple[str, ...]:
        """Every node drawing a segment (groups and their sub-models)."""
        return tuple(n for p in self.parts for n in p.node_names)

    @property
    def node_names(self) -> tuple[str, ...]:
        """Every node a view lists: the segments' nodes, then the marker group and its markers."""
        group = () if self.marker_group is None else (self.marker_group,)
        return (*self.segment_node_names, *group, *(m.node for m in self.markers))


def position_step(mesh: Mesh, settings: PdfSettings) -> float | None:
    """The snapping grid of ``settings.position_step`` for ``mesh`` (a power of two), or None."""
    if settings.position_step == "off":
        return None
    if settings.position_step == "auto":
        return power_of_two_step(max(mesh.diagonal(), 1e-30) / 2**AUTO_GRID_BITS)
    return power_of_two_step(float(settings.position_step))


def quantise_colours(colors: np.ndarray, bits: int) -> np.ndarray:
    """(n, 4) uint8 RGBA with RGB rounded to ``bits`` bits per channel (spread over 0..255), alpha 255."""
    if bits >= 8:
        out = np.array(colors, np.uint8)
    else:
        levels = (1 << bits) - 1
        q = np.rint(np.asarray(colors[:, :3], np.float64) * (levels / 255.0))
        out = np.empty((len(colors), 4), np.uint8)
        out[:, :3] = np.rint(q * (255.0 / levels))
    out[:, 3] = 255
    return out


def _texture_jpeg(mesh: Mesh, settings: PdfSettings) -> bytes:
    from PIL import Image

    image = Image.fromarray(np.asarray(mesh.texture.image[:, :, :3]))
    side = lambda v: min(settings.texture_size, 1 << max(int(v) - 1, 1).bit_length())  # noqa: E731
    size = (side(image.width), side(image.height))
    if size != image.size:
        image = image.resize(size, Image.LANCZOS)
    out = io.BytesIO()
    image.save(out, format="JPEG", quality=settings.texture_quality, optimize=True)
    return out.getvalue()


def _segment_mesh(mesh: Mesh, faces_of: np.ndarray, step, colors, textured, normals) -> u3d.Mesh:
    """The faces ``faces_of`` of ``mesh`` as one u3d mesh with only the vertices they use."""
    faces = mesh.faces[faces_of]
    used, local = np.unique(faces, return_inverse=True)
    part = u3d.Mesh(
        positions=mesh.vertices[used], faces=local.reshape(-1, 3).astype(np.int32),
        normals=None if not normals or mesh.normals is None else mesh.normals[used],
        colors=None if colors is None or textured else colors[used],
        uvs=mesh.uvs[faces_of] if textured else None)
    if step is None:
        return u3d.Mesh(part.positions.astype(np.float32), part.faces, part.normals, part.colors, part.uvs)
    return snap_positions(part, step)


def build_model3d(lod: Lod, segments: tuple[Segment, ...], settings: PdfSettings,
                  annotations: tuple[Annotation, ...] = ()) -> Model3D:
    """Encode ``lod`` with one node per segment present in it (segments without faces are skipped),
    and a marker per annotation under the markers' group.

    Raises StageError when a segment id is not a valid node name, or faces carry a label no
    segment describes.
    """
    mesh = lod.mesh
    if mesh.is_point_cloud:
        raise StageError(f"level {lod.name!r} has no faces; a 3D PDF needs a surface", where="pdf")
    known = {s.code for s in segments}
    unknown = sorted(set(np.unique(mesh.labels).tolist()) - known)
    if unknown:
        raise StageError(f"faces of level {lod.name!r} carry labels {unknown} that no segment describes", where="pdf")
    textured = bool(settings.texture and mesh.texture is not None and mesh.uvs is not None)
    colors = None
    if mesh.colors is not None and not textured:
        colors = quantise_colours(mesh.colors, settings.colour_bits)
    step = position_step(mesh, settings)
    progressive = u3d.Progressive(step) if settings.mesh_encoding == "progressive" and step is not None else None
    shader = u3d.Shader(SHADER, MATERIAL, texture=TEXTURE if textured else None, vertex_colors=colors is not None)
    material = u3d.Material(MATERIAL, ambient=(0.25, 0.25, 0.25),
                            diffuse=(0.8, 0.8, 0.8) if colors is None and not textured else (1.0, 1.0, 1.0),
                            specular=(0.02, 0.02, 0.02))
    nodes: list = []
    parts: list[Part] = []
    n_progressive = 0
    for segment in segments:
        if not _NODE_NAME.match(segment.id) or "." in segment.id:
            raise StageError(f"segment id {segment.id!r} is not an ASCII node name", where="pdf")
        faces_of = np.flatnonzero(mesh.labels == segment.code)
        if not len(faces_of):
            continue
        whole = _segment_mesh(mesh, faces_of, step, colors, textured, settings.normals)
        meta = {"name": segment.name, "description": segment.description, "material": segment.material,
                "period": segment.period}
        meta = {k: v for k, v in meta.items() if v}
        if progressive is not None and writes_progressively(u3d.Model(segment.id, whole, SHADER)):
            limit = PROGRESSIVE_PIECE_VERTICES
            n_progressive += 1
        else:
            limit = settings.piece_vertices if settings.split_models else None
        if limit is not None and whole.n_positions > limit:
            pieces = split_compact(whole, limit)
            names = tuple(f"{segment.id}-{i}" for i in range(len(pieces)))
            nodes.append(u3d.Group(segment.id, metadata=meta))
            nodes.extend(u3d.Model(n, p, SHADER, parent=segment.id) for n, p in zip(names, pieces))
            parts.append(Part(segment, segment.id, names, len(faces_of), sum(p.n_positions for p in pieces)))
        else:
            nodes.append(u3d.Model(segment.id, whole, SHADER, metadata=meta))
            parts.append(Part(segment, segment.id, (segment.id,), len(faces_of), whole.n_positions))
    textures = (u3d.Texture(TEXTURE, _texture_jpeg(mesh, settings)),) if textured else ()
    marker_nodes, marker_shaders, marker_materials, markers = marker_scene_parts(
        annotations, mesh.diagonal(), step if progressive is not None else None)
    nodes.extend(marker_nodes)
    scene = u3d.Scene(tuple(nodes), (shader, *marker_shaders), (material, *marker_materials), textures)
    try:
        data = u3d.encode(scene, progressive=progressive, layout=settings.u3d_layout)
    except u3d.U3DError as exc:
        raise StageError(f"level {lod.name!r}: U3D encoding failed: {exc}", where="pdf") from exc
    return Model3D(data, tuple(parts), lod, step, textured, settings.normals and mesh.normals is not None,
                   None if colors is None else settings.colour_bits, n_progressive, markers,
                   marker_nodes[0].name if marker_nodes else None)


def choose_lod(lods: tuple[Lod, ...], segments: tuple[Segment, ...], settings: PdfSettings,
               encoded: dict[str, Model3D] | None = None, annotations: tuple[Annotation, ...] = ()) -> Model3D:
    """The model for ``settings.lod``: that level by name, or with "auto" the level with the most
    faces whose compressed U3D is at most ``max_u3d_bytes`` (the smallest level if none is). A level
    in ``encoded`` (name -> its model with these settings) is not encoded again."""
    encoded = encoded or {}

    def model_of(lod: Lod) -> Model3D:
        return encoded[lod.name] if lod.name in encoded else build_model3d(lod, segments, settings, annotations)

    surfaces = [lod for lod in lods if not lod.mesh.is_point_cloud]
    if settings.lod != "auto":
        for lod in surfaces:
            if lod.name == settings.lod:
                return model_of(lod)
        names = ", ".join(lod.name for lod in lods)
        raise StageError(f"pdf.lod is {settings.lod!r}, but the levels are {names}", where="pdf.lod")
    if not surfaces:
        raise StageError("no level has faces; a 3D PDF needs a surface", where="pdf")
    ordered = sorted(surfaces, key=lambda lod: -lod.mesh.n_faces)
    model = None
    for lod in ordered:
        model = model_of(lod)
        if model.flate_size <= settings.max_u3d_bytes:
            return model
    return model
