"""Byte-exact files small enough to build by hand from the clauses of ECMA-363."""

from __future__ import annotations

import struct

import numpy as np

import u3d

IDENTITY = struct.pack("<16f", *np.eye(4).T.ravel())


def block(kind: int, data: bytes, meta: bytes = b"") -> bytes:
    """9.2.1: type, data size, metadata size, data, padding, metadata, padding."""
    pad = lambda b: b + bytes(-len(b) % 4)  # noqa: E731
    return struct.pack("<III", kind, len(data), len(meta)) + pad(data) + pad(meta)


def string(s: str) -> bytes:
    raw = s.encode("utf-8")
    return struct.pack("<H", len(raw)) + raw


def header(profile: int, size: int) -> bytes:
    # 9.4.1: the declaration section is the whole file here (no continuation blocks)
    return block(0x00443355, struct.pack("<HHIIQI", 0, 0, profile, size, size, 106))


def priority(value: int) -> bytes:
    # the priority update block (0xFFFFFF15): U32 the priority of the blocks after it; the
    # reference SDK's writer puts priority 0 before the declarations and 256 before the first
    # continuation blocks
    return block(0xFFFFFF15, struct.pack("<I", value))


def test_one_group_node_file():
    # Modifier chain 9.4.2: name "g", type 0 (node), attributes 0, then 11 bytes so far: one
    # byte of padding to reach 12, the modifier count 1, and the group node block 9.5.1 with one
    # parent, the world (""), and the identity transform.
    group = block(0xFFFFFF21, string("g") + struct.pack("<I", 1) + string("") + IDENTITY)
    chain = block(0xFFFFFF14, string("g") + struct.pack("<II", 0, 0) + b"\x00" + struct.pack("<I", 1) + group)
    assert len(group) == 12 + 73 + 3 and len(chain) == 12 + 104
    expected = header(0, 36 + 16 + len(chain)) + priority(0) + chain
    assert u3d.encode(u3d.Scene((u3d.Group("g"),))) == expected
    assert u3d.encode(u3d.Scene((u3d.Group("g"),)), layout="single") == header(0, 36 + len(chain)) + chain


def test_metadata_bytes():
    # 9.2.6: U32 pair count, then per pair U32 attributes (0: string value), String key, String value.
    meta = struct.pack("<I", 1) + struct.pack("<I", 0) + string("k") + string("ü")
    group = block(0xFFFFFF21, string("g") + struct.pack("<I", 1) + string("") + IDENTITY, meta)
    chain = block(0xFFFFFF14, string("g") + struct.pack("<II", 0, 0) + b"\x00" + struct.pack("<I", 1) + group)
    got = u3d.encode(u3d.Scene((u3d.Group("g", metadata={"k": "ü"}),)))
    assert got == header(0, 36 + 16 + len(chain)) + priority(0) + chain


def test_one_triangle_no_compression():
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    scene = u3d.Scene((u3d.Model("t", u3d.Mesh(pos, np.array([[0, 1, 2]])), "s"),),
                      (u3d.Shader("s", "m"),),
                      (u3d.Material("m", (0, 0, 0), (1, 1, 1), (0, 0, 0), (0, 0, 0), 0.5, 1.0),))

    def chain_head(name, kind):
        return string(name) + struct.pack("<II", kind, 0) + b"\x00" + struct.pack("<I", 1 if kind else 2)

    # 9.5.2 model node: group node fields, resource name, visibility 3 (both sides)
    model = block(0xFFFFFF22, string("t") + struct.pack("<I", 1) + string("") + IDENTITY + string("t")
                  + struct.pack("<I", 3))
    # 9.7 shading modifier: chain index 1, attributes 0xF, one list of one shader
    shading = block(0xFFFFFF45, string("t") + struct.pack("<IIII", 1, 0xF, 1, 1) + string("s"))
    nodes = block(0xFFFFFF14, chain_head("t", 0) + model + shading)
    # 9.6.1.1: normals excluded (1); 1 face, 3 positions, no other arrays; one shading without
    # colours or layers; resolutions 3..3; qualities 1000; inverse quantisation 1.0; crease 0.9,
    # update 0.5, tolerance 0.985; no bones.
    decl = block(0xFFFFFF31, string("t") + struct.pack("<I", 0) + struct.pack("<IIIIIIII", 1, 1, 3, 0, 0, 0, 0, 1)
                 + struct.pack("<IIIIIIII", 0, 0, 0, 3, 3, 1000, 1000, 1000)
                 + struct.pack("<8f", 1, 1, 1, 1, 1, 0.9, 0.5, 0.985) + struct.pack("<I", 0))
    resource = block(0xFFFFFF14, chain_head("t", 1) + decl)
    # 9.8.3: lighting (1), alpha test 0 / ALWAYS 0x617, blend 0x606, one pass, no channels
    shader = block(0xFFFFFF53, string("s") + struct.pack("<IfIIIII", 1, 0, 0x617, 0x606, 1, 0, 0) + string("m"))
    material = block(0xFFFFFF54, string("m") + struct.pack("<I", 0x3F)
                     + struct.pack("<14f", 0, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0.5, 1))
    # 9.6.1.2 in the no-compression profile: every value plain; the faces (shading id 0, indices
    # 0 1 2) and the SDK's trailing U32 0, no flush.
    base = block(0xFFFFFF3B, string("t") + struct.pack("<I", 0) + struct.pack("<6I", 1, 3, 0, 0, 0, 0)
                 + pos.tobytes() + struct.pack("<4I", 0, 0, 1, 2) + struct.pack("<I", 0))
    # the priority updates: 0 before the declarations (counted in the declaration size), 256
    # before the base mesh
    declarations = priority(0) + nodes + resource + shader + material
    continuations = priority(256) + base
    size = 36 + len(declarations) + len(continuations)
    header = block(0x00443355, struct.pack("<HHIIQI", 0, 0, 0x4, 36 + len(declarations), size, 106))
    expected = header + declarations + continuations
    assert u3d.encode(scene, no_compression=True) == expected
    # the "single" layout writes no priority updates
    single = block(0x00443355, struct.pack("<HHIIQI", 0, 0, 0x4, 36 + len(declarations) - 16, size - 32, 106))
    assert u3d.encode(scene, no_compression=True, layout="single") == single + declarations[16:] + base
    # Compressed, the same file differs only in the face stream of the base mesh: the shading id
    # escape costs nothing (probability 1), its U32 0 is four zero bytes from the initial state,
    # and the indices 0 1 2 in the static context of 3 symbols follow.
    data = u3d.encode(scene)
    assert data[: 36 + len(declarations)][36:] == declarations
    assert data[36 + len(declarations):][:16] == priority(256)


def test_units_scale_in_header():
    data = u3d.encode(u3d.Scene((u3d.Group("g"),)), units_scale=0.001)
    assert data[:12] == struct.pack("<III", 0x00443355, 32, 0)
    assert struct.unpack_from("<HHIIQId", data, 12) == (0, 0, 0x8, len(data), len(data), 106, 0.001)
