"""From a validated :class:`u3d.scene.Scene` to the records of one file, in file order.

Layout choices made here, all within the standard:
- a node, its modifier chain, its shading modifier and its model resource share one name;
- per-vertex normals index like positions; per-vertex colours are de-duplicated and sorted (a
  scan with few distinct colours then codes each colour index in a small static context);
- per-corner UVs are de-duplicated (and sorted) into the texture coordinate array;
- with a :class:`u3d.progressive.Progressive` option, a mesh without normals (with or without
  per-vertex colours and per-corner UVs) is written progressively (clause 9.6.1.3); any other
  mesh as a base mesh;
- the block layout (:data:`LAYOUTS`): "sdk", what the reference SDK's writer makes: a priority
  update (priority 0) before the declarations, progressive meshes without a base mesh (minimum
  resolution 0) in blocks of at most 4,096 resolution updates, and the continuation blocks in
  priority groups, each after its priority update: group j (priority 256 j) holds the j-th
  continuation block of every mesh, in model order, and the first group the texture images
  after them; "single": a base mesh of one root per connected component, all updates in one
  block, the continuations mesh after mesh, then the textures, and no priority updates.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from . import progressive as prog
from .errors import SceneError
from .image import sniff
from .records import (
    BaseMesh,
    ChainType,
    GroupNode,
    ImageFormat,
    LitTextureShader,
    MaterialBlock,
    MeshAttr,
    MeshDeclaration,
    MetaEntry,
    ModelNode,
    ModifierChain,
    Parent,
    PriorityUpdate,
    ProgressiveMesh,
    Record,
    ShaderAttr,
    ShadingAttr,
    ShadingDescription,
    ShadingModifier,
    TextureContinuation,
    TextureDeclaration,
    TextureLayer,
)
from .scene import Model, Scene, Shader
from .validate import node_order

__all__ = ["declarations_and_continuations", "mesh_records", "progressive_mesh_records", "writes_progressively",
           "LAYOUTS", "PRIORITY_STEP"]

LAYOUTS = ("sdk", "single")
PRIORITY_STEP = 256  # the reference SDK's priority increment from one continuation block of a mesh to the next

SHADING_ALL = 0xF  # shading modifier attributes: meshes, lines, points, glyphs
ALPHA_TEST_ALWAYS = 0x617
BLEND_ALPHA = 0x606
MATERIAL_ALL = 0x3F


def _column_major(transform) -> tuple[float, ...]:
    return tuple(float(x) for x in np.asarray(transform, dtype=np.float32).T.ravel())


def _metadata(metadata) -> tuple[MetaEntry, ...]:
    return tuple(MetaEntry(k, v) for k, v in metadata.items())


def _unique_rows(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sorted unique rows, inverse index) of a 2-D array whose rows are 4 or 8 bytes."""
    a = np.ascontiguousarray(a)
    key_type = {4: np.uint32, 8: np.uint64}[a.dtype.itemsize * a.shape[1]]
    keys, inverse = np.unique(a.view(key_type).ravel(), return_inverse=True)
    return keys.view(a.dtype).reshape(-1, a.shape[1]), inverse.ravel().astype(np.int64)


def mesh_records(model: Model) -> tuple[MeshDeclaration, BaseMesh]:
    """The declaration and base mesh continuation of one model's mesh."""
    mesh = model.mesh
    positions = np.ascontiguousarray(mesh.positions, dtype=np.float32)
    faces = np.ascontiguousarray(mesh.faces, dtype=np.int64)
    n, m = len(positions), len(faces)
    absent = np.full((m, 3), -1, dtype=np.int64)
    attributes = 0
    if mesh.normals is not None:
        normals, corner_normals = np.ascontiguousarray(mesh.normals, dtype=np.float32), faces
    else:
        normals, corner_normals = np.zeros((0, 3), np.float32), np.zeros((m, 0), np.int64)
        attributes |= MeshAttr.EXCLUDE_NORMALS
    shading_attributes = 0
    diffuse, corner_diffuse = np.zeros((0, 4), np.float32), absent
    if mesh.colors is not None:
        palette, index = _unique_rows(np.asarray(mesh.colors, dtype=np.uint8))
        diffuse = palette.astype(np.float32) / np.float32(255.0)
        corner_diffuse = index[faces]
        shading_attributes |= ShadingAttr.DIFFUSE
    texcoords, corner_texcoords, dims = np.zeros((0, 4), np.float32), np.zeros((m, 0, 3), np.int64), ()
    if mesh.uvs is not None:
        uv, index = _unique_rows(np.asarray(mesh.uvs, dtype=np.float32).reshape(-1, 2))
        texcoords = np.zeros((len(uv), 4), np.float32)
        texcoords[:, :2] = uv
        corner_texcoords = index.reshape(m, 1, 3)
        dims = (2,)
    declaration = MeshDeclaration(
        name=model.name, chain_index=0, attributes=attributes, face_count=m, position_count=n,
        normal_count=len(normals), diffuse_count=len(diffuse), specular_count=0,
        texcoord_count=len(texcoords), shadings=(ShadingDescription(shading_attributes, dims, 0),),
        min_resolution=n, max_resolution=n,
    )
    base = BaseMesh(
        name=model.name, chain_index=0, positions=positions, normals=normals, diffuse=diffuse,
        specular=np.zeros((0, 4), np.float32), texcoords=texcoords, shading=np.zeros(m, np.int64),
        corner_positions=faces, corner_normals=corner_normals, corner_diffuse=corner_diffuse,
        corner_specular=absent, corner_texcoords=corner_texcoords,
    )
    return declaration, base


def writes_progressively(model: Model) -> bool:
    """Whether a model's mesh has only the content the progressive writer codes: positions,
    faces, per-vertex colours and per-corner UVs (no normals)."""
    m = model.mesh
    return m.normals is None and m.n_positions > 0


def progressive_mesh_records(model: Model, step: float, uv_step: float = prog.UV_STEP, layout: str = "sdk"
                             ) -> tuple[MeshDeclaration, list[BaseMesh | ProgressiveMesh]]:
    """The declaration and the continuation blocks (a base mesh unless the layout has none, then
    the progressive continuations, in resolution order) of a model that
    :func:`writes_progressively`; positions quantised to step, the updates' UVs to uv_step (the
    base mesh's are exact); layout one of :data:`LAYOUTS`."""
    mesh = model.mesh
    positions = np.ascontiguousarray(mesh.positions, dtype=np.float32)
    faces = np.ascontiguousarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    n, m = len(positions), len(faces)
    colors = None if mesh.colors is None else np.asarray(mesh.colors, dtype=np.uint8)
    uvs = None if mesh.uvs is None else np.asarray(mesh.uvs, dtype=np.float32)
    sdk = layout == "sdk"
    try:
        enc = prog.encode_updates(positions, faces, step, colors, uvs, uv_step, base_mesh=not sdk,
                                  block_updates=prog.SDK_BLOCK_UPDATES if sdk else None)
    except prog.UVStepError as e:
        raise SceneError(model.name, "mesh.uvs", f"cannot be coded at uv_step {uv_step:g}: {e}") from None
    except prog.PositionStepError as e:
        raise SceneError(model.name, "mesh.positions", f"cannot be coded at position_step {step:g}: {e}") from None
    nb, nbf = len(enc.base_positions), len(enc.base_faces)
    coloured = colors is not None
    textured = uvs is not None
    declaration = MeshDeclaration(
        name=model.name, chain_index=0, attributes=MeshAttr.EXCLUDE_NORMALS, face_count=m, position_count=n,
        normal_count=0, diffuse_count=n if coloured else 0, specular_count=0,
        texcoord_count=len(enc.texcoords) if textured else 0,
        shadings=(ShadingDescription(ShadingAttr.DIFFUSE if coloured else 0, (2,) if textured else (), 0),),
        min_resolution=nb, max_resolution=n, position_iq=float(step), diffuse_iq=prog.COLOR_STEP,
        texcoord_iq=float(uv_step) if textured else 1.0,
    )
    absent = np.full((nbf, 3), -1, dtype=np.int64)
    base = BaseMesh(
        name=model.name, chain_index=0, positions=enc.base_positions, normals=np.zeros((0, 3), np.float32),
        diffuse=enc.base_colors if coloured else np.zeros((0, 4), np.float32), specular=np.zeros((0, 4), np.float32),
        texcoords=enc.base_texcoords if textured else np.zeros((0, 4), np.float32), shading=np.zeros(nbf, np.int64),
        corner_positions=enc.base_faces,
        corner_normals=np.zeros((nbf, 0), np.int64), corner_diffuse=enc.base_faces if coloured else absent,
        corner_specular=absent,
        corner_texcoords=enc.base_tex_faces.reshape(nbf, 1, 3) if textured else np.zeros((nbf, 0, 3), np.int64),
    )
    updates = [ProgressiveMesh(model.name, 0, start, end, data) for start, end, data in enc.blocks]
    return declaration, ([base] if nb or not sdk else []) + updates


def _shader_record(shader: Shader) -> LitTextureShader:
    attributes = ((ShaderAttr.LIGHTING if shader.lighting else 0)
                  | (ShaderAttr.VERTEX_COLOR if shader.vertex_colors else 0))
    layers = (TextureLayer(shader.texture),) if shader.texture is not None else ()
    return LitTextureShader(
        name=shader.name, attributes=attributes, alpha_test_reference=0.0,
        alpha_test_function=ALPHA_TEST_ALWAYS, color_blend_function=BLEND_ALPHA, render_pass_flags=1,
        channels=(1 << len(layers)) - 1, alpha_texture_channels=0, material=shader.material, layers=layers,
    )


def _mesh_blocks(model: Model, progressive: prog.Progressive | None, layout: str
                 ) -> tuple[MeshDeclaration, list[Record]]:
    """A model's mesh declaration and its continuation blocks (base mesh, then any updates)."""
    if progressive is not None and writes_progressively(model):
        return progressive_mesh_records(model, progressive.position_step, progressive.uv_step, layout)
    declaration, base = mesh_records(model)
    return declaration, [base]


def _priority_groups(per_mesh: list[list[Record]], textures: list[Record]) -> list[Record]:
    """The continuation blocks as the reference SDK's writer orders them: group j (j = 1, 2, ...)
    is a priority update of priority PRIORITY_STEP * j, then the j-th block of every mesh that
    has one (model order), and in group 1 the texture images after them."""
    out: list[Record] = []
    depth = max([len(blocks) for blocks in per_mesh] + [1 if textures else 0])
    for j in range(depth):
        out.append(PriorityUpdate(PRIORITY_STEP * (j + 1)))
        out.extend(blocks[j] for blocks in per_mesh if j < len(blocks))
        if j == 0:
            out.extend(textures)
    return out


def declarations_and_continuations(scene: Scene, progressive: prog.Progressive | None = None,
                                   map_: Callable = map, layout: str = "sdk") -> tuple[list[Record], list[Record]]:
    """The declaration blocks (without the file header) and the continuation blocks, in order.

    progressive : write the models that :func:`writes_progressively` progressively
    map_ : how the models' meshes are prepared (an executor's map runs them at once: each mesh is
        independent and its kernels release the GIL); results keep the models' order
    layout : one of :data:`LAYOUTS` (see the module's docstring)
    """
    node_chains: list[Record] = []
    resources: list[Record] = []
    per_mesh: list[list[Record]] = []
    nodes = node_order(scene)
    models = [node for node in nodes if isinstance(node, Model)]
    meshes = dict(zip((m.name for m in models), map_(lambda m: _mesh_blocks(m, progressive, layout), models)))
    for node in nodes:
        parents = (Parent(node.parent, _column_major(node.transform)),)
        meta = _metadata(node.metadata)
        if isinstance(node, Model):
            blocks: tuple = (
                ModelNode(node.name, parents, node.name, node.visibility, meta),
                ShadingModifier(node.name, 1, SHADING_ALL, ((node.shader,),)),
            )
            declaration, mesh_continuations = meshes[node.name]
            per_mesh.append(mesh_continuations)
            resources.append(ModifierChain(node.name, ChainType.MODEL_RESOURCE, 0, (declaration,)))
        else:
            blocks = (GroupNode(node.name, parents, meta),)
        node_chains.append(ModifierChain(node.name, ChainType.NODE, 0, blocks))
    textures: list[Record] = []
    images: list[Record] = []
    for texture in scene.textures:
        info = sniff(bytes(texture.data))
        image = ImageFormat(info.compression, info.channels, 0, len(texture.data))
        declaration = TextureDeclaration(texture.name, info.height, info.width, info.channels, (image,))
        textures.append(ModifierChain(texture.name, ChainType.TEXTURE, 0, (declaration,)))
        images.append(TextureContinuation(texture.name, 0, bytes(texture.data)))
    shaders = [_shader_record(s) for s in scene.shaders]
    materials = [
        MaterialBlock(m.name, MATERIAL_ALL, tuple(m.ambient), tuple(m.diffuse), tuple(m.specular),
                      tuple(m.emissive), m.reflectivity, m.opacity)
        for m in scene.materials
    ]
    declarations = node_chains + resources + textures + shaders + materials
    if layout == "single":
        return declarations, [block for blocks in per_mesh for block in blocks] + images
    return [PriorityUpdate(0), *declarations], _priority_groups(per_mesh, images)
