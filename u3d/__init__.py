"""ECMA-363 (U3D) writer and reader for segmented, coloured and textured meshes.

By default each model's whole mesh is one CLOD base mesh continuation block, the faces through
the standard's arithmetic coder (a numba kernel); ``encode(scene, progressive=u3d.Progressive(
position_step=...))`` writes meshes without normals (colours and UVs allowed) as vertex splits (CLOD
progressive mesh continuations), far smaller. The blocks are laid out as the reference SDK's writer
lays them out (priority updates, no base mesh, blocks of at most 4,096 updates) unless
``layout="single"``. Depends on numpy and numba.

    >>> data = u3d.encode(scene)            # bytes of a .u3d file
    >>> data = u3d.encode(scene, progressive=u3d.Progressive(position_step=1e-4))
    >>> f = u3d.decode(data)                # blocks, nodes, meshes, shaders, materials, textures

The compiled kernels are cached per version of the sources (:mod:`u3d.cache`); ``python -m u3d
warm`` compiles them all ahead of the first encode.
"""

from . import cache

cache.install()  # before any kernel module: numba then keeps u3d's kernels per version of its sources

from .errors import DecodeError, SceneError, U3DError
from .progressive import Progressive
from .reader import DecodedFile, DecodedMesh, DecodedNode, DecodedTexture, decode
from .scene import IDENTITY, Group, Material, Mesh, Model, Scene, Shader, Texture
from .writer import encode

__all__ = [
    "encode", "decode", "Progressive", "Scene", "Group", "Model", "Mesh", "Shader", "Material", "Texture",
    "IDENTITY", "DecodedFile", "DecodedNode", "DecodedMesh", "DecodedTexture", "U3DError",
    "SceneError", "DecodeError",
]
