"""The scene description that :func:`u3d.encode` writes: frozen records, arrays inside.

A scene is a flat tuple of nodes forming a hierarchy by name (``parent=""`` is the world), plus the
shaders, materials and textures the models refer to by name. Arrays are taken as given; their
dtypes and shapes are checked by :func:`u3d.validate.validate_scene`, which ``encode`` calls.

Names (of nodes, shaders, materials, textures) are the addresses viewers use: printable ASCII,
no dots, unique within their kind. Human-readable names and descriptions (any UTF-8) go into a
node's ``metadata``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Mesh", "Group", "Model", "Shader", "Material", "Texture", "Scene", "Node", "IDENTITY"]

#: The identity transform, (4, 4) float64.
IDENTITY = np.eye(4)


@dataclass(frozen=True, eq=False)
class Mesh:
    """One triangle mesh, written as one CLOD base mesh.

    positions : (n, 3) float32 (other float dtypes are converted)
    faces     : (m, 3) integer, indices into positions, counter-clockwise front faces
    normals   : (n, 3) float32 per-vertex unit normals, or None (the viewer computes them)
    colors    : (n, 4) uint8 per-vertex RGBA, or None
    uvs       : (m, 3, 2) float32 per-face-corner texture coordinates (U, V), or None
    """

    positions: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None = None
    colors: np.ndarray | None = None
    uvs: np.ndarray | None = None

    @property
    def n_positions(self) -> int:
        return int(np.shape(self.positions)[0])

    @property
    def n_faces(self) -> int:
        return int(np.shape(self.faces)[0])


@dataclass(frozen=True, eq=False)
class Group:
    """A group node: a named transform other nodes hang from.

    name      : ASCII id without dots, unique among all nodes
    parent    : name of the parent group, "" for the world
    transform : (4, 4) float, maps local to parent coordinates (column vectors, ``p' = T @ p``)
    metadata  : key -> UTF-8 value, written as the node block's metadata
    """

    name: str
    parent: str = ""
    transform: np.ndarray = field(default_factory=lambda: IDENTITY.copy())
    metadata: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class Model:
    """A model node with its own mesh resource (one per segment).

    name       : ASCII id without dots, unique among all nodes; also names the mesh resource
    mesh       : the geometry
    shader     : name of the :class:`Shader` the model is drawn with
    parent     : name of the parent group, "" for the world
    transform  : (4, 4) float, local to parent
    visibility : 0 none, 1 front, 2 back, 3 both sides (the default: scans are open shells)
    metadata   : key -> UTF-8 value (e.g. the segment's human name and description)
    """

    name: str
    mesh: Mesh
    shader: str
    parent: str = ""
    transform: np.ndarray = field(default_factory=lambda: IDENTITY.copy())
    visibility: int = 3
    metadata: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Material:
    """A material resource; colours are linear RGB in [0, 1]."""

    name: str
    ambient: tuple[float, float, float] = (0.2, 0.2, 0.2)
    diffuse: tuple[float, float, float] = (0.8, 0.8, 0.8)
    specular: tuple[float, float, float] = (0.05, 0.05, 0.05)
    emissive: tuple[float, float, float] = (0.0, 0.0, 0.0)
    reflectivity: float = 0.1
    opacity: float = 1.0


@dataclass(frozen=True)
class Shader:
    """A lit texture shader.

    material      : name of a :class:`Material`
    texture       : name of a :class:`Texture` applied on layer 0, or None
    vertex_colors : take the diffuse colour from the mesh's per-vertex colours
    lighting      : lit (True) or flat emissive (False)
    """

    name: str
    material: str
    texture: str | None = None
    vertex_colors: bool = False
    lighting: bool = True


@dataclass(frozen=True)
class Texture:
    """An embedded texture image.

    data : the bytes of an 8-bit RGB or RGBA PNG, or of a 3-channel JPEG; embedded as is
    """

    name: str
    data: bytes = field(repr=False)


Node = Group | Model


@dataclass(frozen=True, eq=False)
class Scene:
    """Everything one U3D file holds.

    nodes     : groups and models; parents may come in any order (they are written parents first)
    shaders, materials, textures : resources referenced by name
    """

    nodes: tuple[Node, ...]
    shaders: tuple[Shader, ...] = ()
    materials: tuple[Material, ...] = ()
    textures: tuple[Texture, ...] = ()

    @property
    def models(self) -> tuple[Model, ...]:
        return tuple(n for n in self.nodes if isinstance(n, Model))
