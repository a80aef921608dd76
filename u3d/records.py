"""One record per block of ECMA-363 (4th edition, clause 9) that this package writes or reads.

Records hold field values exactly as the file does (transforms as 16 column-major floats, colours
as floats); :mod:`u3d.blocks` turns them into bytes and back, :mod:`u3d.build` makes them from a
:class:`u3d.scene.Scene`. Every record ends with ``metadata``: the block's key/value pairs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "BlockType", "MetaEntry", "FileHeader", "Parent", "GroupNode", "ModelNode", "ShadingModifier",
    "ModifierChain", "ShadingDescription", "MeshDeclaration", "BaseMesh", "LitTextureShader",
    "TextureLayer", "MaterialBlock", "ImageFormat", "TextureDeclaration", "TextureContinuation",
    "UnknownBlock", "ProgressiveMesh", "PriorityUpdate", "Record", "Profile", "ChainType", "MeshAttr", "ShaderAttr",
    "ShadingAttr",
]


class BlockType:
    """Block type codes (clause 9.3 and the clause of each block)."""

    FILE_HEADER = 0x00443355  # 9.4.1
    MODIFIER_CHAIN = 0xFFFFFF14  # 9.4.2
    PRIORITY_UPDATE = 0xFFFFFF15  # 9.4 (priority update): the priority of the blocks after it
    GROUP_NODE = 0xFFFFFF21  # 9.5.1
    MODEL_NODE = 0xFFFFFF22  # 9.5.2
    CLOD_MESH_DECLARATION = 0xFFFFFF31  # 9.6.1.1
    CLOD_BASE_MESH = 0xFFFFFF3B  # 9.6.1.2
    CLOD_PROGRESSIVE_MESH = 0xFFFFFF3C  # 9.6.1.3 (written by ``encode(progressive=...)``)
    SHADING_MODIFIER = 0xFFFFFF45  # 9.7 (shading modifier)
    LIT_TEXTURE_SHADER = 0xFFFFFF53  # 9.8.3
    MATERIAL = 0xFFFFFF54  # 9.8.4
    TEXTURE_DECLARATION = 0xFFFFFF55  # 9.8.5.1
    TEXTURE_CONTINUATION = 0xFFFFFF5C  # 9.8.5.2


class Profile:
    """File header profile identifier bits (9.4.1.2)."""

    BASE = 0x0
    EXTENSIBLE = 0x2
    NO_COMPRESSION = 0x4
    DEFINED_UNITS = 0x8


class ChainType:
    """Modifier chain types (9.4.2.2)."""

    NODE = 0
    MODEL_RESOURCE = 1
    TEXTURE = 2


class MeshAttr:
    """CLOD mesh attributes (9.6.1.1.2)."""

    EXCLUDE_NORMALS = 0x1


class ShadingAttr:
    """Shading description attributes (9.6.1.1.3.8)."""

    DIFFUSE = 0x1
    SPECULAR = 0x2


class ShaderAttr:
    """Lit texture shader attributes (9.8.3.2)."""

    LIGHTING = 0x1
    ALPHA_TEST = 0x2
    VERTEX_COLOR = 0x4


@dataclass(frozen=True)
class MetaEntry:
    """A key/value pair (9.2.6): attributes bit 0x1 means ``value`` is bytes, else a str."""

    key: str
    value: str | bytes
    attributes: int = 0


@dataclass(frozen=True)
class FileHeader:
    """9.4.1. ``units_scale`` is present exactly when profile has ``DEFINED_UNITS``."""

    major_version: int
    minor_version: int
    profile: int
    declaration_size: int
    file_size: int
    character_encoding: int = 106
    units_scale: float | None = None
    metadata: tuple[MetaEntry, ...] = ()


@dataclass(frozen=True)
class PriorityUpdate:
    """The priority update block (0xFFFFFF15): U32 priority of the blocks that follow it (0 for
    declarations; the reference SDK's writer gives continuation blocks 256, 512, ...)."""

    priority: int
    metadata: tuple[MetaEntry, ...] = ()


@dataclass(frozen=True)
class Parent:
    """A parent node name ("" is the world) and the 16 column-major F32 of the local transform."""

    name: str
    transform: tuple[float, ...]


@dataclass(frozen=True)
class GroupNode:
    """9.5.1."""

    name: str
    parents: tuple[Parent, ...]
    metadata: tuple[MetaEntry, ...] = ()


@dataclass(frozen=True)
class ModelNode:
    """9.5.2: a group node's fields, then the model resource name and visibility."""

    name: str
    parents: tuple[Parent, ...]
    resource: str
    visibility: int
    metadata: tuple[MetaEntry, ...] = ()


@dataclass(frozen=True)
class ShadingModifier:
    """9.7: the shader lists, one list per renderable element group of the model."""

    name: str
    chain_index: int
    attributes: int
    shader_lists: tuple[tuple[str, ...], ...]
    metadata: tuple[MetaEntry, ...] = ()


@dataclass(frozen=True)
class ModifierChain:
    """9.4.2. ``bounds``: 4 floats (sphere, attribute 0x1) then 6 (box, 0x2), as present."""

    name: str
    chain_type: int
    attributes: int
    blocks: tuple[Record, ...]
    bounds: tuple[float, ...] = ()
    metadata: tuple[MetaEntry, ...] = ()


@dataclass(frozen=True)
class ShadingDescription:
    """9.6.1.1.3.8: attributes (ShadingAttr bits), the dimension of each texture layer."""

    attributes: int
    texcoord_dims: tuple[int, ...]
    original_shading_id: int


@dataclass(frozen=True)
class MeshDeclaration:
    """9.6.1.1: the maximum mesh description and the resource parameters."""

    name: str
    chain_index: int
    attributes: int
    face_count: int
    position_count: int
    normal_count: int
    diffuse_count: int
    specular_count: int
    texcoord_count: int
    shadings: tuple[ShadingDescription, ...]
    min_resolution: int
    max_resolution: int
    position_quality: int = 1000
    normal_quality: int = 1000
    texcoord_quality: int = 1000
    position_iq: float = 1.0
    normal_iq: float = 1.0
    texcoord_iq: float = 1.0
    diffuse_iq: float = 1.0
    specular_iq: float = 1.0
    normal_crease: float = 0.9
    normal_update: float = 0.5
    normal_tolerance: float = 0.985
    bone_count: int = 0
    metadata: tuple[MetaEntry, ...] = ()


@dataclass(frozen=True, eq=False)
class BaseMesh:
    """9.6.1.2: the whole mesh at full resolution.

    positions (n, 3), normals (nn, 3), diffuse (nd, 4) RGBA, specular (ns, 4), texcoords (nt, 4)
    U V S T: float32. shading (m,) int64 shading id per face. corner_positions, corner_normals,
    corner_diffuse, corner_specular: (m, 3) int64 indices; corner_texcoords (m, L, 3) int64 for
    L layers. Indices a face's shading does not have are -1; an attribute no face has is (m, 0)
    for normals when excluded, else all -1.
    """

    name: str
    chain_index: int
    positions: np.ndarray
    normals: np.ndarray
    diffuse: np.ndarray
    specular: np.ndarray
    texcoords: np.ndarray
    shading: np.ndarray
    corner_positions: np.ndarray
    corner_normals: np.ndarray
    corner_diffuse: np.ndarray
    corner_specular: np.ndarray
    corner_texcoords: np.ndarray
    metadata: tuple[MetaEntry, ...] = ()

    @property
    def face_count(self) -> int:
        return int(self.shading.shape[0])


@dataclass(frozen=True)
class ProgressiveMesh:
    """9.6.1.3: resolution updates start .. end - 1 of a CLOD mesh.

    updates : the block's bit stream after the four plain header fields (name, chain index,
        start and end resolution), as coded; :mod:`u3d.progressive` writes and reads it, which
        needs the mesh's declaration and base mesh (see :func:`u3d.decode`).
    """

    name: str
    chain_index: int
    start_resolution: int
    end_resolution: int
    updates: bytes
    metadata: tuple[MetaEntry, ...] = ()


@dataclass(frozen=True)
class TextureLayer:
    """One used texture layer of a lit texture shader (9.8.3.10)."""

    texture: str
    intensity: float = 1.0
    blend_function: int = 0  # multiply
    blend_source: int = 0  # 0 alpha value, 1 blend constant
    blend_constant: float = 1.0
    mode: int = 0  # texture coordinates from the mesh
    transform: tuple[float, ...] = tuple(np.eye(4, dtype=np.float32).ravel().tolist())
    wrap_transform: tuple[float, ...] = tuple(np.eye(4, dtype=np.float32).ravel().tolist())
    repeat: int = 3  # repeat in U and V


@dataclass(frozen=True)
class LitTextureShader:
    """9.8.3. ``layers`` holds one entry per set bit of ``channels``, lowest bit first."""

    name: str
    attributes: int
    alpha_test_reference: float
    alpha_test_function: int
    color_blend_function: int
    render_pass_flags: int
    channels: int
    alpha_texture_channels: int
    material: str
    layers: tuple[TextureLayer, ...]
    metadata: tuple[MetaEntry, ...] = ()


@dataclass(frozen=True)
class MaterialBlock:
    """9.8.4: colours RGB; attributes 0x3F says all six values are meaningful."""

    name: str
    attributes: int
    ambient: tuple[float, float, float]
    diffuse: tuple[float, float, float]
    specular: tuple[float, float, float]
    emissive: tuple[float, float, float]
    reflectivity: float
    opacity: float
    metadata: tuple[MetaEntry, ...] = ()


@dataclass(frozen=True)
class ImageFormat:
    """9.8.5.1.6: one continuation image; ``byte_count`` when attributes bit 0 (external) is 0."""

    compression: int
    channels: int
    attributes: int
    byte_count: int
    urls: tuple[str, ...] = ()


@dataclass(frozen=True)
class TextureDeclaration:
    """9.8.5.1."""

    name: str
    height: int
    width: int
    image_type: int
    images: tuple[ImageFormat, ...]
    metadata: tuple[MetaEntry, ...] = ()


@dataclass(frozen=True)
class TextureContinuation:
    """9.8.5.2: the bytes of one image of a texture."""

    name: str
    image_index: int
    data: bytes
    metadata: tuple[MetaEntry, ...] = ()


@dataclass(frozen=True)
class UnknownBlock:
    """Any other block, kept as bytes."""

    block_type: int
    data: bytes
    metadata: tuple[MetaEntry, ...] = ()


Record = (
    FileHeader | GroupNode | ModelNode | ShadingModifier | ModifierChain | MeshDeclaration | BaseMesh
    | LitTextureShader | MaterialBlock | TextureDeclaration | TextureContinuation | UnknownBlock
    | ProgressiveMesh | PriorityUpdate
)
