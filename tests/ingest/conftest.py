"""Shared helpers for the ingest tests: a small reference model and a sample writer per extension.

``SAMPLE_WRITERS`` maps every extension of :data:`publisher.ingest.READERS` to a function that writes the
reference model in that format (with whatever that format can carry); ``test_registry`` fails when a
reader is registered without a writer here, so each new format is tested on arrival.
"""

from __future__ import annotations

import hashlib
import io
import struct
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
SHARED_DATA = REPO_ROOT.parent / "shared" / "data"


@dataclass
class Sample:
    """What a sample file holds and what reading it back must give (file coordinates)."""

    vertices: np.ndarray  # (n, 3) float64
    faces: np.ndarray  # (m, 3) int
    colors: np.ndarray | None = None  # (n, 4) uint8
    normals: np.ndarray | None = None  # (n, 3)
    tolerance: float = 1e-6  # positions stored as float32 come back within this
    vertex_order_kept: bool = True


def octahedron(scale: float = 1.0, offset=(0.0, 0.0, 0.0)) -> Sample:
    """A closed octahedron: 6 vertices, 8 faces, one colour and outward normal per vertex."""
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], np.float64)
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    colors = np.array([[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255],
                       [255, 255, 0, 255], [0, 255, 255, 255], [128, 64, 32, 255]], np.uint8)  # fmt: skip
    return Sample(v * scale + np.asarray(offset), f, colors, v.copy())


def cloud(n: int = 50, seed: int = 1, offset=(0.0, 0.0, 0.0)) -> Sample:
    """A random coloured point cloud in the unit cube (values exact in float32)."""
    rng = np.random.default_rng(seed)
    v = np.round(rng.random((n, 3)) * 1024) / 1024 + np.asarray(offset)
    colors = np.concatenate([rng.integers(0, 256, (n, 3)), np.full((n, 1), 255)], axis=1).astype(np.uint8)
    return Sample(v, np.zeros((0, 3), int), colors)


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@contextmanager
def untouched(*paths: Path):
    """Assert that the files (all files of a folder) are byte-identical after the block."""
    files = [f for p in paths for f in ([p] if Path(p).is_file() else sorted(Path(p).rglob("*")))]
    before = {f: sha256(f) for f in files if f.is_file()}
    yield
    assert {f: sha256(f) for f in before} == before


# -- writers, one per extension -----------------------------------------------------------------


def write_ply_sample(path: Path, s: Sample) -> Path:
    from publisher.ingest import write_ply
    from publisher.model import Mesh

    path.write_bytes(write_ply(Mesh(s.vertices, s.faces, colors=s.colors, normals=s.normals)))
    return path


def obj_text(s: Sample, *, colors: bool = True) -> str:
    lines = []
    for i, p in enumerate(s.vertices):
        rgb = " " + " ".join(f"{c / 255:.6f}" for c in s.colors[i, :3]) if colors and s.colors is not None else ""
        lines.append("v " + " ".join(repr(float(x)) for x in p) + rgb)
    if s.normals is not None:
        lines += ["vn " + " ".join(repr(float(x)) for x in n) for n in s.normals]
        lines += ["f " + " ".join(f"{i + 1}//{i + 1}" for i in f) for f in s.faces]
    else:
        lines += ["f " + " ".join(str(i + 1) for i in f) for f in s.faces]
    return "\n".join(lines) + "\n"


def write_obj_sample(path: Path, s: Sample) -> Path:
    path.write_text(obj_text(s))
    return path


def gltf_document(
    s: Sample, *, draco: bool = False, uvs: np.ndarray | None = None, image: bytes | None = None,
    matrix: list[float] | None = None,
):
    """A pygltflib document of one primitive (positions, normals, 8-bit COLOR_0, optional UVs and image),
    its binary blob set; Draco-compressed with DracoPy when ``draco``."""
    import pygltflib as g

    pos = s.vertices.astype(np.float32)
    idx = s.faces.astype(np.uint32)
    blob = bytearray()
    views, accessors = [], []

    def add_view(data: bytes) -> int:
        while len(blob) % 4:
            blob.append(0)
        views.append(g.BufferView(buffer=0, byteOffset=len(blob), byteLength=len(data)))
        blob.extend(data)
        return len(views) - 1

    def add_accessor(array: np.ndarray, ctype: int, kind: str, *, normalized=False, data=True) -> int:
        view = add_view(array.tobytes()) if data else None
        bounded = kind == "VEC3" and array.dtype == np.float32
        extra = {"max": array.max(axis=0).tolist(), "min": array.min(axis=0).tolist()} if bounded else {}
        accessors.append(g.Accessor(bufferView=view, componentType=ctype, count=len(array), type=kind,
                                    normalized=normalized or None, **extra))  # fmt: skip
        return len(accessors) - 1

    attrs = {}
    extensions = {}
    if draco:
        import DracoPy

        enc = DracoPy.encode(pos.astype(np.float64), idx, quantization_bits=16,
                             colors=s.colors[:, :3] if s.colors is not None else None,
                             normals=s.normals.astype(np.float64) if s.normals is not None else None,
                             tex_coord=uvs.astype(np.float64) if uvs is not None else None,
                             preserve_order=True)  # fmt: skip
        dec = DracoPy.decode(enc)
        ids = {a["attribute_type"]: a["unique_id"] for a in dec.attributes}
        # Draco attribute types: 0 POSITION, 1 NORMAL, 2 COLOR, 3 TEX_COORD
        view = add_view(enc)
        names = {0: "POSITION", 1: "NORMAL", 2: "COLOR_0", 3: "TEXCOORD_0"}
        extensions = {"KHR_draco_mesh_compression": {"bufferView": view,
                                                     "attributes": {names[t]: u for t, u in ids.items()}}}
        attrs["POSITION"] = add_accessor(pos, g.FLOAT, "VEC3", data=False)
        if s.normals is not None:
            attrs["NORMAL"] = add_accessor(s.normals.astype(np.float32), g.FLOAT, "VEC3", data=False)
        if s.colors is not None:
            attrs["COLOR_0"] = add_accessor(s.colors[:, :3].copy(), g.UNSIGNED_BYTE, "VEC3", normalized=True,
                                            data=False)
        if uvs is not None:
            attrs["TEXCOORD_0"] = add_accessor(uvs.astype(np.float32), g.FLOAT, "VEC2", data=False)
        indices = add_accessor(idx.reshape(-1, 1), g.UNSIGNED_INT, "SCALAR", data=False)
    else:
        attrs["POSITION"] = add_accessor(pos, g.FLOAT, "VEC3")
        if s.normals is not None:
            attrs["NORMAL"] = add_accessor(s.normals.astype(np.float32), g.FLOAT, "VEC3")
        if s.colors is not None:
            attrs["COLOR_0"] = add_accessor(s.colors.copy(), g.UNSIGNED_BYTE, "VEC4", normalized=True)
        if uvs is not None:
            attrs["TEXCOORD_0"] = add_accessor(uvs.astype(np.float32), g.FLOAT, "VEC2")
        indices = add_accessor(idx.reshape(-1, 1), g.UNSIGNED_INT, "SCALAR")
    materials, textures, images = [], [], []
    if image is not None:
        images.append(g.Image(bufferView=add_view(image), mimeType="image/png"))
        textures.append(g.Texture(source=0))
        materials.append(g.Material(pbrMetallicRoughness=g.PbrMetallicRoughness(baseColorTexture=g.TextureInfo(index=0))))
    prim = g.Primitive(attributes=g.Attributes(**attrs), indices=indices, material=0 if materials else None,
                       extensions=extensions)  # fmt: skip
    doc = g.GLTF2(
        asset=g.Asset(version="2.0"),
        scene=0,
        scenes=[g.Scene(nodes=[0])],
        nodes=[g.Node(mesh=0, matrix=matrix)],
        meshes=[g.Mesh(primitives=[prim])],
        accessors=accessors,
        bufferViews=views,
        buffers=[g.Buffer(byteLength=len(blob))],
        materials=materials,
        textures=textures,
        images=images,
        extensionsUsed=["KHR_draco_mesh_compression"] if draco else [],
        extensionsRequired=["KHR_draco_mesh_compression"] if draco else [],
    )
    doc.set_binary_blob(bytes(blob))
    return doc


def save_gltf(doc, path: Path) -> Path:
    """Save as .glb (binary chunk) or .gltf (buffer as a data: URI)."""
    if path.suffix.lower() == ".glb":
        path.write_bytes(b"".join(doc.save_to_bytes()))
    else:
        import base64

        doc.buffers[0].uri = "data:application/octet-stream;base64," + base64.b64encode(doc.binary_blob()).decode()
        doc.destroy_binary_blob()
        path.write_text(doc.to_json())
    return path


def write_gltf_sample(path: Path, s: Sample) -> Path:
    return save_gltf(gltf_document(s, draco=path.suffix.lower() == ".glb"), path)


def write_las_sample(path: Path, s: Sample, *, scale: float = 1e-4, colors16: bool = True) -> Path:
    import laspy

    header = laspy.LasHeader(point_format=3, version="1.2")
    header.scales = np.array([scale] * 3)
    header.offsets = np.floor(s.vertices.min(axis=0))
    las = laspy.LasData(header)
    las.x, las.y, las.z = s.vertices[:, 0], s.vertices[:, 1], s.vertices[:, 2]
    if s.colors is not None:
        c = s.colors[:, :3].astype(np.uint16) * (257 if colors16 else 1)
        las.red, las.green, las.blue = c[:, 0], c[:, 1], c[:, 2]
    las.intensity = np.arange(len(s.vertices), dtype=np.uint16)
    las.write(str(path))
    return path


def write_e57_sample(path: Path, s: Sample) -> Path:
    import pye57

    e57 = pye57.E57(str(path), mode="w")
    data = {f"cartesian{a}": s.vertices[:, i].astype(np.float64) for i, a in enumerate("XYZ")}
    if s.colors is not None:
        data.update({c: s.colors[:, i].astype(np.uint8) for i, c in enumerate(("colorRed", "colorGreen", "colorBlue"))})
    data["intensity"] = np.linspace(0, 1, len(s.vertices))
    e57.write_scan_raw(data)
    e57.close()
    return path


def write_xyz_sample(path: Path, s: Sample) -> Path:
    """x y z r g b (XYZ), the same comma-separated (TXT), or a count line and x y z i r g b (PTS)."""
    pts = path.suffix.lower() == ".pts"
    sep = "," if path.suffix.lower() == ".txt" else " "
    rows = []
    for p, c in zip(s.vertices, s.colors):
        xyz = sep.join(repr(float(x)) for x in p)
        rgb = sep.join(str(int(x)) for x in c[:3])
        rows.append(f"{xyz} 0 {rgb}" if pts else f"{xyz}{sep}{rgb}")
    path.write_text("\n".join(([str(len(rows))] if pts else []) + rows) + "\n")
    return path


# extension -> (writer, sample factory); point-cloud formats get a cloud, mesh formats the octahedron.
SAMPLE_WRITERS: dict[str, tuple[Callable[[Path, Sample], Path], Callable[[], Sample]]] = {
    ".ply": (write_ply_sample, octahedron),
    ".obj": (write_obj_sample, octahedron),
    ".gltf": (write_gltf_sample, octahedron),
    ".glb": (write_gltf_sample, octahedron),
    ".las": (write_las_sample, cloud),
    ".laz": (write_las_sample, cloud),
    ".e57": (write_e57_sample, cloud),
    ".xyz": (write_xyz_sample, cloud),
    ".pts": (write_xyz_sample, cloud),
    ".txt": (write_xyz_sample, cloud),
}


def png_bytes(image: np.ndarray) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(image).save(buf, format="PNG")
    return buf.getvalue()


def ply_header(fmt: str, elements: list[tuple[str, int, list[str]]], comments=()) -> bytes:
    """A hand-written PLY header: elements as (name, count, ["float x", "list uchar int vertex_indices"])."""
    lines = ["ply", f"format {fmt} 1.0", *[f"comment {c}" for c in comments]]
    for name, count, props in elements:
        lines.append(f"element {name} {count}")
        lines += [f"property {p}" for p in props]
    return ("\n".join(lines) + "\nend_header\n").encode()


def pack(fmt: str, *values) -> bytes:
    return struct.pack(fmt, *values)


@pytest.fixture
def shared_data() -> Path:
    """The shared real scans, or skip (a fresh clone elsewhere has no ../shared/data)."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"shared scans not found at {SHARED_DATA} (only present on the project's machines)")
    return SHARED_DATA


@pytest.fixture
def kit():
    """This module's helpers (tests cannot import a conftest by name, and several conftest modules
    share the name "conftest"): ``kit.octahedron()``, ..."""
    import types

    return types.SimpleNamespace(**globals())
