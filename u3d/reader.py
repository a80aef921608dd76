"""``decode``: the reader twin of :func:`u3d.encode`, also for the files of the reference SDK's writer
(MeshLab's, IDTFConverter's: progressive meshes without a base mesh, in blocks of 4,096 updates).

Priority update blocks only order the stream; the scene view ignores them.

:class:`DecodedFile` keeps every block record (for ``python -m u3d dump`` and field-level tests)
and offers the scene view the PDF builder needs: nodes with parents, models with their mesh
arrays, shaders, materials, textures and metadata.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import progressive as prog
from .blocks import read_blocks
from .errors import DecodeError
from .image import sniff
from .records import (
    BaseMesh,
    FileHeader,
    GroupNode,
    LitTextureShader,
    MaterialBlock,
    MeshAttr,
    MeshDeclaration,
    ModelNode,
    ModifierChain,
    ProgressiveMesh,
    ShadingAttr,
    ShadingModifier,
    TextureContinuation,
    TextureDeclaration,
)

__all__ = ["decode", "DecodedFile", "DecodedNode", "DecodedMesh", "DecodedTexture"]


def _matrix(column_major: tuple[float, ...]) -> np.ndarray:
    """(4, 4) float32 from 16 column-major values."""
    return np.asarray(column_major, dtype=np.float32).reshape(4, 4).T


def _meta_dict(entries) -> dict:
    return {e.key: e.value for e in entries}


@dataclass(frozen=True, eq=False)
class DecodedMesh:
    """A model resource: its declaration and base mesh, with per-vertex views where they exist.

    positions (n, 3) float32; faces (m, 3) int64 position indices; the ``base`` record holds
    every array of the mesh (see :class:`u3d.records.BaseMesh`): as stored for a base mesh, or
    rebuilt from the base mesh and the progressive continuations (``progressive``, in file order;
``stored_base`` is the base mesh block itself, None when the file has none). Vertices and faces of a progressive mesh
    come in decoder order (base, then one vertex and its new faces per update).
    """

    declaration: MeshDeclaration
    base: BaseMesh
    progressive: tuple = ()
    stored_base: BaseMesh | None = None

    @property
    def name(self) -> str:
        return self.base.name

    @property
    def positions(self) -> np.ndarray:
        return self.base.positions

    @property
    def faces(self) -> np.ndarray:
        return self.base.corner_positions

    @property
    def counts(self) -> dict:
        """face, position, normal, diffuse, specular, texcoord counts as stored."""
        b = self.base
        return {"faces": b.face_count, "positions": len(b.positions), "normals": len(b.normals),
                "diffuse": len(b.diffuse), "specular": len(b.specular), "texcoords": len(b.texcoords)}

    @property
    def normals(self) -> np.ndarray | None:
        """(n, 3) float32 per-vertex normals, or None when excluded or not per-vertex."""
        return self._per_vertex(self.base.normals, self.base.corner_normals)

    @property
    def colors(self) -> np.ndarray | None:
        """(n, 4) uint8 per-vertex RGBA, or None when absent or not per-vertex."""
        c = self._per_vertex(self.base.diffuse, self.base.corner_diffuse)
        return None if c is None else np.clip(np.rint(c * 255.0), 0, 255).astype(np.uint8)

    @property
    def uvs(self) -> np.ndarray | None:
        """(m, 3, 2) float32 per-corner UVs of texture layer 0, or None."""
        t = self.base.corner_texcoords
        if t.shape[1] == 0 or (t[:, 0] < 0).any():
            return None
        return self.base.texcoords[t[:, 0], :2]

    def _per_vertex(self, values: np.ndarray, corners: np.ndarray) -> np.ndarray | None:
        faces = self.faces
        if corners.shape != faces.shape or not len(values) or (corners < 0).any():
            return None
        out = np.zeros((len(self.positions), values.shape[1]), dtype=values.dtype)
        out[faces.ravel()] = values[corners.ravel()]
        if not np.array_equal(out[faces], values[corners]):
            return None  # one position takes two different values
        return out


@dataclass(frozen=True, eq=False)
class DecodedNode:
    """A group (``resource`` None) or model node.

    parents : ((parent name, (4, 4) float32 transform), ...); "" is the world
    shaders : the shader names of the node's shading modifier (first list), if any
    """

    kind: str
    name: str
    parents: tuple[tuple[str, np.ndarray], ...]
    resource: str | None = None
    visibility: int | None = None
    shaders: tuple[str, ...] = ()
    metadata: dict = field(default_factory=dict)

    @property
    def parent(self) -> str:
        return self.parents[0][0] if self.parents else ""

    @property
    def transform(self) -> np.ndarray:
        return self.parents[0][1] if self.parents else np.eye(4, dtype=np.float32)


@dataclass(frozen=True, eq=False)
class DecodedTexture:
    """declaration : the texture declaration; images : the bytes of each continuation image."""

    declaration: TextureDeclaration
    images: tuple[bytes, ...]

    @property
    def width(self) -> int:
        return self.declaration.width

    @property
    def height(self) -> int:
        return self.declaration.height


@dataclass(frozen=True, eq=False)
class DecodedFile:
    """header; blocks: [(record, byte offset)] top level; then the scene view by name."""

    header: FileHeader
    blocks: list
    nodes: dict
    meshes: dict
    shaders: dict
    materials: dict
    textures: dict

    @property
    def models(self) -> dict:
        return {n: node for n, node in self.nodes.items() if node.kind == "model"}

    def mesh_of(self, node_name: str) -> DecodedMesh:
        return self.meshes[self.nodes[node_name].resource]


def _walk(records):
    """Every record, descending into modifier chains."""
    for rec in records:
        yield rec
        if isinstance(rec, ModifierChain):
            yield from _walk(rec.blocks)


def _empty_base(decl: MeshDeclaration) -> BaseMesh:
    """The base mesh of a mesh whose progressive blocks start at resolution 0 (none stored)."""
    layers = len(decl.shadings[0].texcoord_dims) if decl.shadings else 0
    excluded = bool(decl.attributes & MeshAttr.EXCLUDE_NORMALS)
    return BaseMesh(decl.name, decl.chain_index, np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32),
                    np.zeros((0, 4), np.float32), np.zeros((0, 4), np.float32), np.zeros((0, 4), np.float32),
                    np.zeros(0, np.int64), np.zeros((0, 3), np.int64), np.zeros((0, 0 if excluded else 3), np.int64),
                    np.zeros((0, 3), np.int64), np.zeros((0, 3), np.int64), np.zeros((0, layers, 3), np.int64))


def _rebuild(decl: MeshDeclaration, base: BaseMesh, blocks: list, offset: int) -> BaseMesh:
    """The mesh at the resolution its progressive blocks reach, as one BaseMesh record."""
    sh = decl.shadings
    coloured = len(sh) == 1 and sh[0].attributes == ShadingAttr.DIFFUSE
    textured = len(sh) == 1 and tuple(sh[0].texcoord_dims) == (2,)
    if not (decl.attributes & MeshAttr.EXCLUDE_NORMALS) or len(sh) != 1 or sh[0].attributes not in (
            0, ShadingAttr.DIFFUSE) or not (textured or not sh[0].texcoord_dims):
        raise DecodeError(offset, f"progressive mesh {base.name!r}",
                          "normals, several shadings, specular colours or texture layers other than one 2-D "
                          "layer in progressive updates are not read here")
    try:
        got = prog.decode_updates(
            decl.position_count, decl.face_count, decl.position_iq, base.positions, base.corner_positions,
            [(b.start_resolution, b.end_resolution, b.updates) for b in blocks], n_colors=decl.diffuse_count,
            color_step=decl.diffuse_iq, base_colors=base.diffuse if coloured else None,
            base_color_faces=base.corner_diffuse if coloured else None, n_tex=decl.texcoord_count,
            tex_step=decl.texcoord_iq, base_tex=base.texcoords if textured else None,
            base_tex_faces=base.corner_texcoords[:, 0, :] if textured else None)
    except ValueError as e:
        raise DecodeError(offset, f"progressive mesh {base.name!r}", str(e)) from None
    m = len(got.faces)
    absent = np.full((m, 3), -1, np.int64)
    return BaseMesh(base.name, base.chain_index, got.positions, base.normals,
                    got.colors if coloured else base.diffuse, base.specular,
                    got.texcoords if textured else base.texcoords,
                    np.zeros(m, np.int64), got.faces, np.zeros((m, 0), np.int64),
                    got.color_faces if coloured else absent, absent,
                    got.tex_faces.reshape(m, 1, 3) if textured else np.zeros((m, 0, 3), np.int64), base.metadata)


def decode(data: bytes) -> DecodedFile:
    """Read a U3D file; :class:`u3d.DecodeError` gives the byte offset of what is wrong."""
    data = bytes(data)
    blocks = read_blocks(data)
    if not blocks or not isinstance(blocks[0][0], FileHeader):
        raise DecodeError(0, "file", "does not start with a file header block (0x00443355)")
    header = blocks[0][0]
    if header.file_size != len(data):
        raise DecodeError(0, "file header", f"file size field says {header.file_size}, the file has {len(data)} bytes")
    records = [r for r, _ in blocks]
    offsets = {id(r): o for r, o in blocks}
    updates: dict[str, list] = {}
    nodes, declarations, bases, shaders, materials, tex_decl = {}, {}, {}, {}, {}, {}
    images: dict[str, dict[int, bytes]] = {}
    shading: dict[str, tuple[str, ...]] = {}
    for rec in _walk(records):
        if isinstance(rec, (GroupNode, ModelNode)):
            parents = tuple((p.name, _matrix(p.transform)) for p in rec.parents)
            if isinstance(rec, ModelNode):
                nodes[rec.name] = DecodedNode("model", rec.name, parents, rec.resource, rec.visibility,
                                              metadata=_meta_dict(rec.metadata))
            else:
                nodes[rec.name] = DecodedNode("group", rec.name, parents, metadata=_meta_dict(rec.metadata))
        elif isinstance(rec, ShadingModifier):
            shading[rec.name] = rec.shader_lists[0] if rec.shader_lists else ()
        elif isinstance(rec, MeshDeclaration):
            declarations[rec.name] = rec
        elif isinstance(rec, BaseMesh):
            bases[rec.name] = rec
        elif isinstance(rec, ProgressiveMesh):
            updates.setdefault(rec.name, []).append(rec)
        elif isinstance(rec, LitTextureShader):
            shaders[rec.name] = rec
        elif isinstance(rec, MaterialBlock):
            materials[rec.name] = rec
        elif isinstance(rec, TextureDeclaration):
            tex_decl[rec.name] = rec
        elif isinstance(rec, TextureContinuation):
            images.setdefault(rec.name, {})[rec.image_index] = rec.data
    for name, sh in shading.items():
        if name in nodes:
            n = nodes[name]
            nodes[name] = DecodedNode(n.kind, n.name, n.parents, n.resource, n.visibility, sh, n.metadata)
    stored = set(bases)
    for name in updates:
        if name in declarations and name not in bases:  # MeshLab and IDTF write no base mesh
            bases[name] = _empty_base(declarations[name])
    meshes = {}
    for name, base in bases.items():
        if name not in declarations:
            continue
        if name in updates:
            ups = updates[name]
            full = _rebuild(declarations[name], base, ups, offsets.get(id(ups[0]), 0))
            meshes[name] = DecodedMesh(declarations[name], full, tuple(ups), base if name in stored else None)
        else:
            meshes[name] = DecodedMesh(declarations[name], base, (), base)
    textures = {
        name: DecodedTexture(d, tuple(images.get(name, {}).get(i, b"") for i in range(len(d.images))))
        for name, d in tex_decl.items()
    }
    return DecodedFile(header, blocks, nodes, meshes, shaders, materials, textures)


def image_size(texture: DecodedTexture, index: int = 0) -> tuple[int, int]:
    """(width, height) read from the embedded image itself, to compare with the declaration."""
    info = sniff(texture.images[index])
    return info.width, info.height
