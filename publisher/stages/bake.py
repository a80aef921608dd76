"""Bake colour from the full-resolution source into a level's UV atlas, and read it back.

The engine is MeshLab's ``transfer_attributes_to_texture_per_vertex``: for every texel of the target's
charts it finds the closest point of the source (a mesh, or a point cloud) and copies its interpolated
vertex colour ('Vertex Color') or its texture colour ('Texture Color'). A textured source can only
reach MeshLab through a file, so it is written as a binary PLY (``comment TextureFile`` and per-face
``texcoord``) next to its image (the original JPEG/PNG bytes when it has them): about 0.1 s for 100k
faces. MeshLab's pull-push fills the whole background; we then grow every chart by ``padding`` texels
with its own border colour (nearest covered texel), so bilinear and mip-mapped lookups at seams see the
chart's colour rather than a blur of its neighbours.

Texel (row r, column c) has its centre at u = (c + 0.5) / w, v = 1 - (r + 0.5) / h: row 0 is the top of
the image and v = 0 its bottom, as in :class:`publisher.model.Texture`.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pymeshlab
from PIL import Image
from scipy.spatial import cKDTree

from .. import meshlab
from ..child import run_in_child
from ..errors import StageError
from ..model import Mesh, Texture

__all__ = ["bake", "rasterise", "coverage", "dilate", "sample_texture", "sample_image"]

def _spans(uvs: np.ndarray, width: int, height: int, eps: float) -> tuple[np.ndarray, ...]:
    """Row spans of texel centres inside each UV triangle: (face, row, first, last) int64 arrays.

    Works per face and texel row (about 10x fewer items than texels): the three barycentric edge
    functions are linear in x along a row, so each bounds the span from one side.
    """
    uvs = np.asarray(uvs, np.float64).reshape(-1, 3, 2)
    x = uvs[..., 0] * width - 0.5
    y = (1.0 - uvs[..., 1]) * height - 0.5
    d = (y[:, 1] - y[:, 2]) * (x[:, 0] - x[:, 2]) + (x[:, 2] - x[:, 1]) * (y[:, 0] - y[:, 2])
    ok = np.abs(d) > 1e-12
    d = np.where(ok, d, 1.0)
    # barycentric l_i = a_i * x + b_i * y + c_i, (m, 3)
    a = np.stack([(y[:, 1] - y[:, 2]) / d, (y[:, 2] - y[:, 0]) / d], axis=1)
    b = np.stack([(x[:, 2] - x[:, 1]) / d, (x[:, 0] - x[:, 2]) / d], axis=1)
    c = -(a * x[:, 2:3] + b * y[:, 2:3])
    a = np.concatenate([a, -a.sum(axis=1, keepdims=True)], axis=1)
    b = np.concatenate([b, -b.sum(axis=1, keepdims=True)], axis=1)
    c = np.concatenate([c, 1.0 - c.sum(axis=1, keepdims=True)], axis=1)
    y0 = np.clip(np.ceil(y.min(axis=1)), 0, height).astype(np.int64)
    y1 = np.clip(np.floor(y.max(axis=1)), -1, height - 1).astype(np.int64)
    rows = np.where(ok, np.maximum(y1 - y0 + 1, 0), 0)
    face = np.repeat(np.arange(len(rows)), rows)
    row = np.arange(len(face)) - np.repeat(np.cumsum(rows) - rows, rows) + y0[face]
    fa = a[face]
    r = b[face] * row[:, None] + c[face] + eps  # l_i >= -eps  <=>  fa * x + r >= 0
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = -r / fa
    lo = np.where(fa > 0, bound, -np.inf).max(axis=1)
    hi = np.where(fa < 0, bound, np.inf).min(axis=1)
    empty = ((fa == 0) & (r < 0)).any(axis=1)
    first = np.maximum(np.ceil(lo), 0)
    last = np.minimum(np.floor(hi), width - 1)
    keep = (first <= last) & ~empty
    return face[keep], row[keep], first[keep].astype(np.int64), last[keep].astype(np.int64)


def rasterise(uvs: np.ndarray, width: int, height: int | None = None, *,
              eps: float = 1e-7) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Texels whose centres lie inside each UV triangle.

    uvs : (m, 3, 2) float wedge UVs in [0, 1]
    width, height : image size in texels (height defaults to width)
    eps : barycentric tolerance; negative excludes texels exactly on edges (for overlap counts)

    Returns (texel, face, bary): texel (k,) int64 flat index row * width + column, face (k,) int64,
    bary (k, 3) float32 barycentric weights of the face's corners. A texel on an edge shared by two
    faces appears once per face.
    """
    height = width if height is None else height
    face, row, first, last = _spans(uvs, width, height, eps)
    length = last - first + 1
    span = np.repeat(np.arange(len(face)), length)
    col = np.arange(len(span)) - np.repeat(np.cumsum(length) - length, length) + first[span]
    face, row = face[span], row[span]
    uvs = np.asarray(uvs, np.float64).reshape(-1, 3, 2)
    x = uvs[face, :, 0] * width - 0.5
    y = (1.0 - uvs[face, :, 1]) * height - 0.5
    d = (y[:, 1] - y[:, 2]) * (x[:, 0] - x[:, 2]) + (x[:, 2] - x[:, 1]) * (y[:, 0] - y[:, 2])
    l0 = ((y[:, 1] - y[:, 2]) * (col - x[:, 2]) + (x[:, 2] - x[:, 1]) * (row - y[:, 2])) / d
    l1 = ((y[:, 2] - y[:, 0]) * (col - x[:, 2]) + (x[:, 0] - x[:, 2]) * (row - y[:, 2])) / d
    bary = np.stack([l0, l1, 1.0 - l0 - l1], axis=1).astype(np.float32)
    return row * width + col, face, bary


def coverage(uvs: np.ndarray, width: int, height: int | None = None, *, eps: float = 1e-7) -> np.ndarray:
    """(height, width) int32: how many UV triangles cover each texel centre (0 outside every chart)."""
    height = width if height is None else height
    _, row, first, last = _spans(uvs, width, height, eps)
    stride = width + 1
    diff = np.bincount(row * stride + first, minlength=height * stride)
    diff -= np.bincount(row * stride + last + 1, minlength=height * stride)
    return np.cumsum(diff.reshape(height, stride), axis=1)[:, :width].astype(np.int32)


def _max3x3(a: np.ndarray) -> np.ndarray:
    """3x3 maximum filter with a zero border, as two separable passes of shifted maxima."""
    rows = a.copy()
    np.maximum(rows[1:], a[:-1], out=rows[1:])
    np.maximum(rows[:-1], a[1:], out=rows[:-1])
    out = rows.copy()
    np.maximum(out[:, 1:], rows[:, :-1], out=out[:, 1:])
    np.maximum(out[:, :-1], rows[:, 1:], out=out[:, :-1])
    return out


def dilate(image: np.ndarray, covered: np.ndarray, padding: int, fill: np.ndarray | None = None) -> np.ndarray:
    """Grow the covered texels of ``image`` by ``padding`` rings of texels.

    Each ring (the uncovered texels touching the filled ones, 8-connected) copies the colour of one of
    its filled neighbours, so a chart's border colour spreads outwards unblurred. The colours are
    packed into one integer per texel and every ring is a 3x3 maximum filter (~30 ms at 2048 px).

    image : (h, w, c) uint8, c <= 4
    covered : (h, w) bool, texels that belong to a chart
    padding : rings to grow; texels farther away keep their value (or get ``fill``)
    fill : (c,) uint8 colour for texels farther than ``padding`` from every chart, or None to keep them

    Returns a new (h, w, c) uint8 image; covered texels are unchanged.
    """
    channels = image.shape[2]
    kind = np.int32 if channels <= 3 else np.int64
    shifts = np.arange(channels, dtype=kind)[::-1] * 8
    packed = np.ones(covered.shape, kind)  # colour + 1, so that 0 marks an empty texel
    for c in range(channels):
        packed += image[..., c].astype(kind) << shifts[c]
    packed[~covered] = 0
    for _ in range(padding if covered.any() else 0):
        packed = np.where(packed == 0, _max3x3(packed), packed)
    out = image.copy()
    grown = (packed > 0) & ~covered
    out[grown] = (((packed[grown] - 1)[:, None] >> shifts) & 255).astype(np.uint8)
    if fill is not None:
        out[packed == 0] = fill
    return out


def _write_textured_ply(folder: Path, mesh: Mesh) -> Path:
    """Write ``mesh`` (with wedge UVs and texture) as a binary PLY MeshLab reads with its texture."""
    texture = mesh.texture
    # pymeshlab's wheels carry no JPEG image plugin (it silently loads a checkerboard instead), so
    # only a PNG is passed through as it is; anything else goes as an uncompressed BMP
    if texture.encoded is not None and texture.mime == "image/png":
        name = "source.png"
        (folder / name).write_bytes(texture.encoded)
    else:
        name = "source.bmp"  # uncompressed: the fastest image both PIL and Qt handle
        Image.fromarray(np.asarray(texture.image[..., :3])).save(folder / name)
    n, m = mesh.n_vertices, mesh.n_faces
    header = (f"ply\nformat binary_little_endian 1.0\ncomment TextureFile {name}\nelement vertex {n}\n"
              "property double x\nproperty double y\nproperty double z\n"
              f"element face {m}\nproperty list uchar int vertex_indices\n"
              "property list uchar float texcoord\nend_header\n")
    record = np.dtype([("n", "u1"), ("index", "<i4", 3), ("t", "u1"), ("uv", "<f4", 6)])
    faces = np.zeros(m, record)
    faces["n"], faces["index"], faces["t"] = 3, mesh.faces, 6
    faces["uv"] = mesh.uvs.reshape(m, 6)
    path = folder / "source.ply"
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(np.ascontiguousarray(mesh.vertices, "<f8").tobytes())
        f.write(faces.tobytes())
    return path


def source_attribute(source: Mesh) -> str:
    """The MeshLab attribute :func:`bake` transfers from ``source``: 'Texture Color' or 'Vertex Color'."""
    if source.n_faces and source.uvs is not None and source.texture is not None:
        return "Texture Color"
    if source.colors is not None:
        return "Vertex Color"
    raise StageError("the colour source has neither vertex colours nor a texture")


def bake(target: Mesh, source: Mesh, *, size: int = 2048, padding: int = 4,
         max_distance: float = 0.02, background: str = "mean", index: cKDTree | None = None) -> Texture:
    """Bake the colour of ``source`` into a ``size`` x ``size`` texture mapped by ``target``'s UVs.

    target : a mesh with wedge UVs (from :func:`publisher.stages.atlas.unwrap`)
    source : the full-resolution colour: (a) a mesh with vertex colours, (b) a coloured point cloud (no
        faces) or (c) a mesh with wedge UVs and a texture (its texture wins over its vertex colours)
    size : width and height of the image in texels
    padding : texels every chart is grown by, copying its own border colour
    max_distance : search radius for the closest source point, as a fraction of the source's
        bounding-box diagonal (texels farther from the source keep MeshLab's pull-push fill)
    background : "mean" fills texels farther than ``padding`` from any chart with the charts' mean
        colour (smaller PNGs, clean mip levels), "pullpush" keeps MeshLab's smooth fill (a point cloud's
        bake has the mean there too)
    index : a k-d tree on a point cloud ``source``'s vertices, to bake from many levels (built here
        when not given)

    A point cloud is baked without MeshLab (:func:`_nearest_bake`: the same nearest point MeshLab's
    transfer takes, through the k-d tree on the cloud's own array), so a survey-size cloud is not
    copied into MeshLab for every level.

    Returns a :class:`Texture` with a (size, size, 3) uint8 image (``encoded`` None).
    """
    if target.uvs is None or target.n_faces == 0:
        raise StageError("the bake target needs wedge UVs (run unwrap first)")
    if source.is_point_cloud:
        source_attribute(source)  # a cloud without colour is the same error as for MeshLab's bake
        image, coloured = _nearest_bake(target, source, size, max_distance,
                                        index if index is not None else cKDTree(source.vertices, copy_data=False))
        fill = np.rint(image[coloured].mean(axis=0)).astype(np.uint8) if coloured.any() else None
        return Texture(dilate(image, coloured, padding, fill))
    args = (target, source, size, max_distance)
    if source.n_vertices + target.n_vertices >= ISOLATED_VERTICES:  # a long MeshLab call: interruptible
        image = run_in_child(_meshlab_bake, *args, what="texture bake")
    else:
        image = _meshlab_bake(*args)
    covered = coverage(target.uvs, size, size) > 0
    fill = None
    if background == "mean" and covered.any():
        fill = np.rint(image[covered].mean(axis=0)).astype(np.uint8)
    return Texture(dilate(image, covered, padding, fill))


ISOLATED_VERTICES = 1_000_000
"""Bakes whose source and target have at least this many vertices between them run in a child process
(:mod:`publisher.child`): an interrupt then stops the build at once, and MeshLab's copy of a survey-size
source is given back after each level."""


BAKE_CHUNK = 1_000_000
"""Texels looked up in the k-d tree at once by a point cloud's bake."""


def _nearest_bake(target: Mesh, source: Mesh, size: int, max_distance: float,
                  index: cKDTree) -> tuple[np.ndarray, np.ndarray]:
    """((size, size, 3) uint8 image, (size, size) bool coloured): each texel of ``target``'s charts gets
    the colour of the point of the cloud ``source`` (``index`` its k-d tree) nearest the texel's place on
    the target's surface, as MeshLab's transfer from a point cloud does; texels with no point within
    ``max_distance`` of the cloud's diagonal stay uncoloured (black), as do texels outside the charts."""
    texel, face, bary = rasterise(target.uvs, size)
    image = np.zeros((size * size, 3), np.uint8)
    coloured = np.zeros(size * size, bool)
    reach = max_distance * source.diagonal()
    for start in range(0, len(texel), BAKE_CHUNK):
        part = slice(start, start + BAKE_CHUNK)
        corners = target.vertices[target.faces[face[part]]]                        # (k, 3, 3)
        places = np.einsum("kc,kcd->kd", bary[part].astype(np.float64), corners)  # (k, 3)
        distance, nearest = index.query(places, k=1, distance_upper_bound=reach, workers=-1)
        found = np.isfinite(distance)
        image[texel[part][found]] = source.colors[nearest[found], :3]
        coloured[texel[part][found]] = True
    return image.reshape(size, size, 3), coloured.reshape(size, size)


def _meshlab_bake(target: Mesh, source: Mesh, size: int, max_distance: float) -> np.ndarray:
    """(size, size, 3) uint8: MeshLab's transfer of ``source``'s colour to the texels of ``target``'s UVs
    (texels farther than ``max_distance`` of the source's diagonal keep its pull-push fill)."""
    attribute = source_attribute(source)
    with tempfile.TemporaryDirectory(prefix="publisher-bake-") as tmp:
        folder = Path(tmp)
        ms = meshlab.new_meshset()
        if attribute == "Texture Color":
            ms.load_new_mesh(str(_write_textured_ply(folder, source)))
            if any("dummy" in name for name in ms.current_mesh().textures()):
                raise StageError("MeshLab could not load the source texture image")
        else:
            ms.add_mesh(meshlab.to_pymeshlab(source.with_(uvs=None, texture=None)))
        ms.add_mesh(meshlab.to_pymeshlab(target.with_(colors=None)))
        ms.transfer_attributes_to_texture_per_vertex(
            sourcemesh=0, targetmesh=1, attributeenum=attribute, textw=size, texth=size,
            textname="baked.png", upperbound=pymeshlab.PercentageValue(100 * max_distance),
            overwrite=False, pullpush=True)
        baked = ms.mesh(1)
        if baked.texture_number() < 1:
            raise StageError("MeshLab produced no texture")
        path = folder / "baked.bmp"
        baked.texture(0).save(str(path))
        with Image.open(path) as im:
            image = np.asarray(im.convert("RGB"))
    if image.shape[:2] != (size, size):
        raise StageError(f"MeshLab baked a {image.shape[1]} x {image.shape[0]} image, not {size} x {size}")
    return image


def sample_image(image: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Bilinear lookup of ``image`` (h, w, c) uint8 at ``uv`` (k, 2) -> (k, c) float64 (edges clamped)."""
    h, w = image.shape[:2]
    x = np.clip(np.asarray(uv[:, 0], np.float64) * w - 0.5, 0, w - 1)
    y = np.clip((1.0 - np.asarray(uv[:, 1], np.float64)) * h - 0.5, 0, h - 1)
    xi = np.minimum(np.floor(x).astype(np.int64), w - 2 if w > 1 else 0)
    yi = np.minimum(np.floor(y).astype(np.int64), h - 2 if h > 1 else 0)
    fx = (x - xi)[:, None]
    fy = (y - yi)[:, None]
    x1 = np.minimum(xi + 1, w - 1)
    y1 = np.minimum(yi + 1, h - 1)
    img = image.astype(np.float64) if image.dtype != np.float64 else image
    top = img[yi, xi] * (1 - fx) + img[yi, x1] * fx
    bottom = img[y1, xi] * (1 - fx) + img[y1, x1] * fx
    return top * (1 - fy) + bottom * fy


def sample_texture(mesh: Mesh) -> np.ndarray:
    """(n, 4) uint8 RGBA: the texture's colour at each vertex, averaged over the vertex's wedges.

    Bilinear lookups at every face corner's UV, averaged per vertex. Vertices used by no face get
    (0, 0, 0, 0); alpha is 255 for RGB textures.
    """
    if mesh.uvs is None or mesh.texture is None:
        raise StageError("the mesh has no texture to sample")
    image = mesh.texture.image
    if image.shape[2] == 3:
        image = np.concatenate([image, np.full(image.shape[:2] + (1,), 255, np.uint8)], axis=2)
    values = sample_image(image, mesh.uvs.reshape(-1, 2))  # (3m, 4)
    corner = mesh.faces.reshape(-1)
    n = mesh.n_vertices
    total = np.stack([np.bincount(corner, values[:, c], minlength=n) for c in range(4)], axis=1)
    count = np.bincount(corner, minlength=n)[:, None]
    mean = np.divide(total, count, out=np.zeros_like(total), where=count > 0)
    return np.clip(np.rint(mean), 0, 255).astype(np.uint8)
