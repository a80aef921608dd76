"""Records to framed block bytes and back (clause 9.2 framing, clause 9.4 to 9.8 fields).

Every block: U32 type, U32 data size, U32 metadata size, the data, zero padding to 4 bytes, the
metadata, zero padding to 4 bytes; sizes exclude the padding (clause 9.2.1).
"""

from __future__ import annotations

import struct

from . import meshblocks
from .errors import DecodeError
from .plain import PlainReader, PlainWriter, pad4
from .records import (
    BaseMesh,
    BlockType,
    FileHeader,
    GroupNode,
    ImageFormat,
    LitTextureShader,
    MaterialBlock,
    MeshDeclaration,
    MetaEntry,
    ModelNode,
    ModifierChain,
    Parent,
    PriorityUpdate,
    Profile,
    ProgressiveMesh,
    Record,
    ShadingModifier,
    TextureContinuation,
    TextureDeclaration,
    TextureLayer,
    UnknownBlock,
)

__all__ = ["frame", "write_block", "read_blocks", "BLOCK_HEADER", "META_BINARY"]

BLOCK_HEADER = struct.Struct("<III")  # 9.2.1: type, data size, metadata size
META_BINARY = 0x1  # 9.2.6.2: key/value pair attribute, the value is binary


def frame(block_type: int, data: bytes, metadata: bytes = b"") -> bytes:
    """One framed block (9.2.1)."""
    return b"".join((
        BLOCK_HEADER.pack(block_type, len(data), len(metadata)),
        data, bytes(pad4(len(data))), metadata, bytes(pad4(len(metadata))),
    ))


# ---- metadata (9.2.6) ------------------------------------------------------------------------


def _write_metadata(entries: tuple[MetaEntry, ...]) -> bytes:
    if not entries:
        return b""
    w = PlainWriter()
    w.u32(len(entries))
    for e in entries:
        w.u32(e.attributes)
        w.string(e.key)
        if e.attributes & META_BINARY:
            w.u32(len(e.value))
            w.raw(e.value)
        else:
            w.string(e.value)
    return w.getvalue()


def _read_metadata(r: PlainReader) -> tuple[MetaEntry, ...]:
    if not r.data:
        return ()
    entries = []
    for i in range(r.u32("metadata: key/value pair count")):
        attributes = r.u32(f"metadata[{i}]: attributes")
        key = r.string(f"metadata[{i}]: key")
        if attributes & META_BINARY:
            value: str | bytes = r.raw(r.u32(f"metadata[{key}]: size"), f"metadata[{key}]: value")
        else:
            value = r.string(f"metadata[{key}]: value")
        entries.append(MetaEntry(key, value, attributes))
    return tuple(entries)


# ---- one writer and one reader per record kind -------------------------------------------------


def _w_header(rec: FileHeader, w: PlainWriter) -> None:
    # 9.4.1: I16 major, I16 minor, U32 profile, U32 declaration size, U64 file size,
    # U32 character encoding, F64 units scaling factor (only with Profile.DEFINED_UNITS).
    w.u16(rec.major_version & 0xFFFF)
    w.u16(rec.minor_version & 0xFFFF)
    w.u32(rec.profile)
    w.u32(rec.declaration_size)
    w.u64(rec.file_size)
    w.u32(rec.character_encoding)
    if rec.profile & Profile.DEFINED_UNITS:
        w.f64(rec.units_scale)


def _r_header(r: PlainReader, meta, ctx) -> FileHeader:
    major, minor = r.u16("major version"), r.u16("minor version")
    profile = r.u32("profile identifier")
    decl, size, enc = r.u32("declaration size"), r.u64("file size"), r.u32("character encoding")
    units = r.f64("units scaling factor") if profile & Profile.DEFINED_UNITS else None
    return FileHeader(major, minor, profile, decl, size, enc, units, meta)


def _w_priority(rec: PriorityUpdate, w: PlainWriter) -> None:
    # priority update: U32 new priority.
    w.u32(rec.priority)


def _r_priority(r: PlainReader, meta, ctx) -> PriorityUpdate:
    return PriorityUpdate(r.u32("priority"), meta)


def _w_parents(parents: tuple[Parent, ...], w: PlainWriter) -> None:
    # 9.5.1.2: U32 parent node count; per parent: String name, F32[16] transform (column-major).
    w.u32(len(parents))
    for p in parents:
        w.string(p.name)
        w.f32s(p.transform)


def _r_parents(r: PlainReader) -> tuple[Parent, ...]:
    out = []
    for i in range(r.u32("parent node count")):
        name = r.string(f"parent {i} name")
        out.append(Parent(name, tuple(float(x) for x in r.f32s(1, 16, f"parent {name!r} transform")[0])))
    return tuple(out)


def _w_group(rec: GroupNode, w: PlainWriter) -> None:
    w.string(rec.name)
    _w_parents(rec.parents, w)


def _r_group(r: PlainReader, meta, ctx) -> GroupNode:
    return GroupNode(r.string("node name"), _r_parents(r), meta)


def _w_model(rec: ModelNode, w: PlainWriter) -> None:
    # 9.5.2: the group node fields, String model resource name, U32 model visibility.
    w.string(rec.name)
    _w_parents(rec.parents, w)
    w.string(rec.resource)
    w.u32(rec.visibility)


def _r_model(r: PlainReader, meta, ctx) -> ModelNode:
    name = r.string("node name")
    parents = _r_parents(r)
    return ModelNode(name, parents, r.string("model resource name"), r.u32("model visibility"), meta)


def _w_progressive(rec: ProgressiveMesh, w: PlainWriter) -> None:
    # 9.6.1.3: String name, U32 chain index, U32 start and end resolution (plain: the coder is
    # still in its initial state), then the resolution updates (coded, byte-aligned here).
    w.string(rec.name)
    w.u32(rec.chain_index)
    w.u32(rec.start_resolution)
    w.u32(rec.end_resolution)
    w.raw(rec.updates)


def _r_progressive(r: PlainReader, meta, ctx) -> ProgressiveMesh:
    name, index = r.string("mesh name"), r.u32("chain index")
    start, end = r.u32("start resolution"), r.u32("end resolution")
    return ProgressiveMesh(name, index, start, end, r.rest(), meta)


def _w_shading_modifier(rec: ShadingModifier, w: PlainWriter) -> None:
    # 9.7: String name, U32 chain index, U32 shading attributes, U32 shader list count;
    # per list: U32 shader count, String shader names.
    w.string(rec.name)
    w.u32(rec.chain_index)
    w.u32(rec.attributes)
    w.u32(len(rec.shader_lists))
    for names in rec.shader_lists:
        w.u32(len(names))
        for n in names:
            w.string(n)


def _r_shading_modifier(r: PlainReader, meta, ctx) -> ShadingModifier:
    name, index, attrs = r.string("modifier name"), r.u32("chain index"), r.u32("shading attributes")
    lists = []
    for i in range(r.u32("shader list count")):
        lists.append(tuple(r.string(f"shader list {i} name") for _ in range(r.u32(f"shader list {i} count"))))
    return ShadingModifier(name, index, attrs, tuple(lists), meta)


def _w_chain(rec: ModifierChain, w: PlainWriter) -> None:
    # 9.4.2: String name, U32 chain type, U32 attributes, bounds, padding to 4 bytes from the
    # start of the block data, U32 modifier count, the modifier blocks framed.
    w.string(rec.name)
    w.u32(rec.chain_type)
    w.u32(rec.attributes)
    w.f32s(rec.bounds)
    w.raw(bytes(pad4(len(w))))
    w.u32(len(rec.blocks))
    for block in rec.blocks:
        w.raw(write_block(block))


CHAIN_TYPES = (0, 1, 2)


def _r_chain(r: PlainReader, meta, ctx) -> ModifierChain:
    name, kind = r.string("chain name"), r.u32("chain type")
    if kind not in CHAIN_TYPES:
        # 9.4.2: 0 node, 1 model resource, 2 texture; the reference SDK refuses any other
        raise DecodeError(r.base + r.pos - 4, f"chain {name!r}",
                          f"modifier chain type {kind} is none of 0 (node), 1 (model resource), 2 (texture)")
    attrs = r.u32("chain attributes")
    nbounds = (4 if attrs & 0x1 else 0) + (6 if attrs & 0x2 else 0)
    bounds = tuple(float(x) for x in r.f32s(1, nbounds, "bounds")[0]) if nbounds else ()
    r.raw(pad4(r.pos), "chain padding")
    count = r.u32("modifier count")
    blocks = _read_sequence(r.data, r.pos, r.base, count, ctx, f"chain {name!r}")
    return ModifierChain(name, kind, attrs, tuple(b for b, _ in blocks), bounds, meta)


def _w_shader(rec: LitTextureShader, w: PlainWriter) -> None:
    # 9.8.3: String name, U32 attributes, F32 alpha test reference, U32 alpha test function,
    # U32 colour blend function, U32 render pass flags, U32 shader channels, U32 alpha texture
    # channels, String material name, then per used channel its texture information.
    w.string(rec.name)
    w.u32(rec.attributes)
    w.f32(rec.alpha_test_reference)
    w.u32(rec.alpha_test_function)
    w.u32(rec.color_blend_function)
    w.u32(rec.render_pass_flags)
    w.u32(rec.channels)
    w.u32(rec.alpha_texture_channels)
    w.string(rec.material)
    for layer in rec.layers:
        # 9.8.3.10: String texture name, F32 intensity, U8 blend function, U8 blend source,
        # F32 blend constant, U8 texture mode, F32[16] transform, F32[16] wrap transform, U8 repeat.
        w.string(layer.texture)
        w.f32(layer.intensity)
        w.u8(layer.blend_function)
        w.u8(layer.blend_source)
        w.f32(layer.blend_constant)
        w.u8(layer.mode)
        w.f32s(layer.transform)
        w.f32s(layer.wrap_transform)
        w.u8(layer.repeat)


def _r_shader(r: PlainReader, meta, ctx) -> LitTextureShader:
    name, attrs = r.string("shader name"), r.u32("shader attributes")
    ref, func, blend = r.f32("alpha test reference"), r.u32("alpha test function"), r.u32("color blend function")
    passes, channels, alpha = r.u32("render pass flags"), r.u32("shader channels"), r.u32("alpha texture channels")
    material = r.string("material name")
    layers = []
    for i in range(bin(channels).count("1")):
        tex = r.string(f"layer {i} texture name")
        intensity, bf, bs = r.f32("intensity"), r.u8("blend function"), r.u8("blend source")
        bc, mode = r.f32("blend constant"), r.u8("texture mode")
        m1 = tuple(float(x) for x in r.f32s(1, 16, "texture transform")[0])
        m2 = tuple(float(x) for x in r.f32s(1, 16, "wrap transform")[0])
        layers.append(TextureLayer(tex, intensity, bf, bs, bc, mode, m1, m2, r.u8("texture repeat")))
    return LitTextureShader(name, attrs, ref, func, blend, passes, channels, alpha, material, tuple(layers), meta)


def _w_material(rec: MaterialBlock, w: PlainWriter) -> None:
    # 9.8.4: String name, U32 attributes, F32x3 ambient, diffuse, specular, emissive,
    # F32 reflectivity, F32 opacity.
    w.string(rec.name)
    w.u32(rec.attributes)
    for rgb in (rec.ambient, rec.diffuse, rec.specular, rec.emissive):
        w.f32s(rgb)
    w.f32(rec.reflectivity)
    w.f32(rec.opacity)


def _r_material(r: PlainReader, meta, ctx) -> MaterialBlock:
    name, attrs = r.string("material name"), r.u32("material attributes")
    colours = [tuple(float(x) for x in r.f32s(1, 3, what)[0])
               for what in ("ambient", "diffuse", "specular", "emissive")]
    return MaterialBlock(name, attrs, *colours, r.f32("reflectivity"), r.f32("opacity"), meta)


def _w_texture_declaration(rec: TextureDeclaration, w: PlainWriter) -> None:
    # 9.8.5.1: String name, U32 height, U32 width, U8 image type, U32 image count; per image:
    # U8 compression type, U8 channels, U16 attributes, then U32 byte count (attributes bit 0
    # clear) or U32 URL count and String URLs (bit 0 set: external file).
    w.string(rec.name)
    w.u32(rec.height)
    w.u32(rec.width)
    w.u8(rec.image_type)
    w.u32(len(rec.images))
    for im in rec.images:
        w.u8(im.compression)
        w.u8(im.channels)
        w.u16(im.attributes)
        if im.attributes & 0x1:
            w.u32(len(im.urls))
            for url in im.urls:
                w.string(url)
        else:
            w.u32(im.byte_count)


def _r_texture_declaration(r: PlainReader, meta, ctx) -> TextureDeclaration:
    name, height, width, kind = r.string("texture name"), r.u32("height"), r.u32("width"), r.u8("image type")
    images = []
    for i in range(r.u32("image count")):
        comp, chans, attrs = r.u8(f"image {i} compression"), r.u8(f"image {i} channels"), r.u16(f"image {i} attributes")
        if attrs & 0x1:
            urls = tuple(r.string(f"image {i} url") for _ in range(r.u32(f"image {i} url count")))
            images.append(ImageFormat(comp, chans, attrs, 0, urls))
        else:
            images.append(ImageFormat(comp, chans, attrs, r.u32(f"image {i} byte count")))
    return TextureDeclaration(name, height, width, kind, tuple(images), meta)


def _w_texture_continuation(rec: TextureContinuation, w: PlainWriter) -> None:
    # 9.8.5.2: String name, U32 image index, the image bytes.
    w.string(rec.name)
    w.u32(rec.image_index)
    w.raw(rec.data)


def _r_texture_continuation(r: PlainReader, meta, ctx) -> TextureContinuation:
    return TextureContinuation(r.string("texture name"), r.u32("image index"), r.rest(), meta)


_WRITERS = {
    FileHeader: (BlockType.FILE_HEADER, _w_header),
    PriorityUpdate: (BlockType.PRIORITY_UPDATE, _w_priority),
    GroupNode: (BlockType.GROUP_NODE, _w_group),
    ModelNode: (BlockType.MODEL_NODE, _w_model),
    ShadingModifier: (BlockType.SHADING_MODIFIER, _w_shading_modifier),
    ModifierChain: (BlockType.MODIFIER_CHAIN, _w_chain),
    MeshDeclaration: (BlockType.CLOD_MESH_DECLARATION, meshblocks.write_declaration),
    ProgressiveMesh: (BlockType.CLOD_PROGRESSIVE_MESH, _w_progressive),
    LitTextureShader: (BlockType.LIT_TEXTURE_SHADER, _w_shader),
    MaterialBlock: (BlockType.MATERIAL, _w_material),
    TextureDeclaration: (BlockType.TEXTURE_DECLARATION, _w_texture_declaration),
    TextureContinuation: (BlockType.TEXTURE_CONTINUATION, _w_texture_continuation),
}

_READERS = {
    BlockType.FILE_HEADER: _r_header,
    BlockType.PRIORITY_UPDATE: _r_priority,
    BlockType.GROUP_NODE: _r_group,
    BlockType.MODEL_NODE: _r_model,
    BlockType.SHADING_MODIFIER: _r_shading_modifier,
    BlockType.MODIFIER_CHAIN: _r_chain,
    BlockType.CLOD_MESH_DECLARATION: meshblocks.read_declaration,
    BlockType.CLOD_BASE_MESH: meshblocks.read_base_mesh,
    BlockType.CLOD_PROGRESSIVE_MESH: _r_progressive,
    BlockType.LIT_TEXTURE_SHADER: _r_shader,
    BlockType.MATERIAL: _r_material,
    BlockType.TEXTURE_DECLARATION: _r_texture_declaration,
    BlockType.TEXTURE_CONTINUATION: _r_texture_continuation,
}


def write_block(rec: Record, *, no_compression: bool = False) -> bytes:
    """The framed bytes of one record (a base mesh is coded unless no_compression)."""
    meta = _write_metadata(rec.metadata)
    if isinstance(rec, BaseMesh):
        return frame(BlockType.CLOD_BASE_MESH, meshblocks.write_base_mesh(rec, no_compression), meta)
    if isinstance(rec, UnknownBlock):
        return frame(rec.block_type, rec.data, meta)
    block_type, writer = _WRITERS[type(rec)]
    w = PlainWriter()
    writer(rec, w)
    return frame(block_type, w.getvalue(), meta)


def _read_sequence(data: bytes, pos: int, base: int, count: int | None, ctx: dict, where: str):
    """Parse framed blocks from data[pos:]: count of them, or all when count is None.

    Returns [(record, file offset)]. ctx carries what later blocks need (``no_compression``,
    mesh declarations by name).
    """
    out = []
    while (count is None and pos < len(data)) or (count is not None and len(out) < count):
        offset = base + pos
        if pos + BLOCK_HEADER.size > len(data):
            raise DecodeError(offset, where, f"block header needs 12 bytes, {len(data) - pos} left")
        block_type, size, msize = BLOCK_HEADER.unpack_from(data, pos)
        start = pos + BLOCK_HEADER.size
        meta_start = start + size + pad4(size)
        end = meta_start + msize + pad4(msize)
        if meta_start + msize > len(data):
            raise DecodeError(offset, where, f"block {block_type:#010x} of {size} + {msize} bytes runs past the end")
        label = f"{where} block {block_type:#010x}"
        meta = _read_metadata(PlainReader(data[meta_start : meta_start + msize], base + meta_start,
                                          label + " metadata"))
        body = data[start : start + size]
        reader = _READERS.get(block_type)
        if reader is None:
            rec: Record = UnknownBlock(block_type, bytes(body), meta)
        else:
            rec = reader(PlainReader(body, base + start, label), meta, ctx)
        if isinstance(rec, FileHeader):
            ctx["no_compression"] = bool(rec.profile & Profile.NO_COMPRESSION)
        if isinstance(rec, MeshDeclaration):
            ctx.setdefault("declarations", {})[rec.name] = rec
        out.append((rec, offset))
        pos = min(end, len(data))
    return out


def read_blocks(data: bytes) -> list[tuple[Record, int]]:
    """Every top-level block of a file with its byte offset, the file header first."""
    return _read_sequence(memoryview(data).tobytes() if not isinstance(data, bytes) else data, 0, 0, None, {}, "file")
