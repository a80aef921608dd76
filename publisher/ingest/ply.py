"""PLY (Stanford polygon file format): our own reader and its writer twin.

Format (Turk 1994, as documented by Paul Bourke): an ASCII header ``ply`` / ``format F 1.0`` /
``element NAME COUNT`` / ``property TYPE NAME`` or ``property list COUNT_TYPE ITEM_TYPE NAME`` /
``comment`` / ``obj_info`` / ``end_header``, then the elements' rows in header order, as text (one row per
line) or as packed binary records (little or big endian, no padding).

Reading maps the ``vertex`` element to positions (x, y, z, read as float64), colours (red/green/blue
[/alpha], also r/g/b/a and diffuse_*; uint8, 16-bit or float 0..1), normals (nx, ny, nz), per-vertex UVs
(s/t, u/v, texture_u/texture_v) and every other scalar property to ``vertex_scalars`` (CloudCompare's
``scalar_*`` fields, ``intensity``, ``quality``, a per-point ``label``...). The ``face`` element gives
``vertex_indices`` (fan-triangulated), an optional ``texcoord`` list (MeshLab's wedge UVs, image named by a
``comment TextureFile NAME`` line) and a per-face segment code when a property is named ``label``,
``labels``, ``segment``, ``segment_id``, ``scalar_label`` or ``scalar_segment`` (integral values); other
per-face properties are dropped with a warning (the model has no per-face scalars).
"""

from __future__ import annotations

import io
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model import Mesh
from ._common import MeshArrays, fan_triangulate, parse_text_table, to_rgba8, warn
from ._texture import texture_from_file

__all__ = ["Property", "Element", "Header", "parse_header", "read_ply", "write_ply", "READERS", "FORMAT"]

FORMAT = "ply"

# Property types of the header and their numpy codes (the spec's names and the later sized aliases).
TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip
FORMATS = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}

COLOR_NAMES = (("red", "green", "blue", "alpha"), ("r", "g", "b", "a"),
               ("diffuse_red", "diffuse_green", "diffuse_blue", "diffuse_alpha"))  # fmt: skip
NORMAL_NAMES = (("nx", "ny", "nz"), ("normal_x", "normal_y", "normal_z"))
UV_NAMES = (("s", "t"), ("u", "v"), ("texture_u", "texture_v"), ("texture_s", "texture_t"))
INDEX_NAMES = ("vertex_indices", "vertex_index")
LABEL_NAMES = ("label", "labels", "segment", "segment_id", "scalar_label", "scalar_segment")


@dataclass
class Property:
    """One ``property`` line: ``dtype`` is a numpy code ("f4"); ``count_dtype`` is set for lists."""

    name: str
    dtype: str
    count_dtype: str | None = None

    @property
    def is_list(self) -> bool:
        return self.count_dtype is not None


@dataclass
class Element:
    """One ``element`` line and its properties."""

    name: str
    count: int
    properties: list[Property] = field(default_factory=list)

    def property(self, name: str) -> Property | None:
        return next((p for p in self.properties if p.name == name), None)


@dataclass
class Header:
    """The parsed header: ``format`` is "ascii", "binary_little_endian" or "binary_big_endian";
    ``size`` is its length in bytes (where the body starts); ``lines`` how many lines it has."""

    format: str
    elements: list[Element]
    comments: list[str]
    size: int
    lines: int

    @property
    def byte_order(self) -> str | None:
        return FORMATS[self.format]


def parse_header(data: bytes, path: Path) -> Header:
    """Parse the header at the start of ``data``; errors name the header line."""
    if not data.startswith(b"ply") or data[3:4] not in (b"\n", b"\r"):
        raise InputError(f"not a PLY file (it starts with {data[:10]!r}, not 'ply')", path=path)
    end = data.find(b"end_header")
    if end < 0:
        raise InputError("bad header: no 'end_header' line", path=path)
    stop = data.find(b"\n", end)
    size = len(data) if stop < 0 else stop + 1
    text = data[:size].decode("ascii", "replace").splitlines()
    fmt = None
    elements: list[Element] = []
    comments: list[str] = []
    for number, line in enumerate(text[1:], start=2):
        words = line.split()
        where = f"header line {number}"
        if not words or words[0] in ("end_header",):
            continue
        key = words[0]
        if key in ("comment", "obj_info"):
            comments.append(line.split(None, 1)[1] if len(words) > 1 else "")
        elif key == "format":
            if len(words) != 3 or words[1] not in FORMATS:
                raise InputError(f"bad header: unknown format {line.strip()!r}", path=path, where=where)
            fmt = words[1]
        elif key == "element":
            if len(words) != 3 or not words[2].isdigit():
                raise InputError(f"bad header: {line.strip()!r} needs a name and a count", path=path, where=where)
            elements.append(Element(words[1], int(words[2])))
        elif key == "property":
            if not elements:
                raise InputError("bad header: property before any element", path=path, where=where)
            if len(words) == 5 and words[1] == "list":
                count_type, item_type, name = words[2:]
                if count_type not in TYPES or item_type not in TYPES:
                    raise InputError(f"bad header: unknown type in {line.strip()!r}", path=path, where=where)
                elements[-1].properties.append(Property(name, TYPES[item_type], TYPES[count_type]))
            elif len(words) == 3 and words[1] in TYPES:
                elements[-1].properties.append(Property(words[2], TYPES[words[1]]))
            else:
                raise InputError(f"bad header: cannot read {line.strip()!r}", path=path, where=where)
        else:
            raise InputError(f"bad header: unknown keyword {key!r}", path=path, where=where)
    if fmt is None:
        raise InputError("bad header: no 'format' line", path=path)
    return Header(fmt, elements, comments, size, len(text))


# -- the body -----------------------------------------------------------------------------------
# Each element is read into columns: name -> (count,) array for a scalar property, or, for a list,
# name -> (items (k,), lengths (count,)) with the lists' items back to back.

Columns = dict[str, "np.ndarray | tuple[np.ndarray, np.ndarray]"]


def _truncated(path: Path, element: Element, rows: int) -> InputError:
    return InputError(
        f"truncated: the file ends after {rows} of {element.count} rows", path=path, where=f"element {element.name}"
    )


def _read_ascii(data: bytes, header: Header, path: Path) -> dict[str, Columns]:
    table = parse_text_table(data[header.size :], path, first_line=header.lines + 1)
    out: dict[str, Columns] = {}
    row0 = 0
    for element in header.elements:
        n = element.count
        if row0 + n > len(table.counts):
            raise _truncated(path, element, len(table.counts) - row0)
        counts = table.counts[row0 : row0 + n]
        pos = table.starts[row0 : row0 + n].copy()
        end = pos + counts
        cols: Columns = {}
        for prop in element.properties:
            where = f"element {element.name}, property {prop.name}"
            short = np.flatnonzero(pos >= end)
            if len(short):
                r = int(short[0])
                raise InputError(
                    f"row {r} (line {table.lines[row0 + r]}) has only {counts[r]} values", path=path, where=where
                )
            if not prop.is_list:
                cols[prop.name] = table.values[pos].astype(prop.dtype)
                pos += 1
                continue
            lengths = table.values[pos]
            bad = np.flatnonzero((lengths != np.floor(lengths)) | (lengths < 0) | (pos + 1 + lengths > end))
            if len(bad):
                r = int(bad[0])
                raise InputError(
                    f"row {r} (line {table.lines[row0 + r]}): list length {lengths[r]:g} does not match the "
                    f"{counts[r]} values on the line",
                    path=path,
                    where=where,
                )
            lengths = lengths.astype(np.int64)
            first = pos + 1
            offsets = np.repeat(first - np.cumsum(lengths) + lengths, lengths) + np.arange(int(lengths.sum()))
            cols[prop.name] = (table.values[offsets].astype(prop.dtype), lengths)
            pos = first + lengths
        extra = np.flatnonzero(pos != end)
        if len(extra):
            r = int(extra[0])
            raise InputError(
                f"row {r} (line {table.lines[row0 + r]}) has {counts[r]} values,"
                f" expected {int(counts[r] - end[r] + pos[r])}",
                path=path,
                where=f"element {element.name}",
            )
        out[element.name] = cols
        row0 += n
    if row0 < len(table.counts):
        warn(f"{path}: {len(table.counts) - row0} lines after the last element ignored")
    return out


def _first_row_lengths(data: bytes, offset: int, element: Element, order: str) -> list[int] | None:
    """List lengths of the element's first row (None when the file ends inside it)."""
    lengths = []
    for prop in element.properties:
        if not prop.is_list:
            offset += np.dtype(prop.dtype).itemsize
            continue
        size = np.dtype(prop.count_dtype).itemsize
        if offset + size > len(data):
            return None
        k = int(np.frombuffer(data, order + prop.count_dtype, 1, offset)[0])
        lengths.append(k)
        offset += size + k * np.dtype(prop.dtype).itemsize
    return lengths


def _row_dtype(element: Element, order: str, lengths: list[int]) -> np.dtype:
    """The structured record of one row, with every list at the given fixed length."""
    fields, it = [], iter(lengths)
    for prop in element.properties:
        if prop.is_list:
            fields.append((f"{prop.name}#count", order + prop.count_dtype))
            fields.append((prop.name, order + prop.dtype, (next(it),)))
        else:
            fields.append((prop.name, order + prop.dtype))
    return np.dtype(fields)


def _read_binary(data: bytes, header: Header, path: Path) -> dict[str, Columns]:
    order = header.byte_order
    offset = header.size
    out: dict[str, Columns] = {}
    for element in header.elements:
        n = element.count
        has_lists = any(p.is_list for p in element.properties)
        if not n:
            lengths = [0] * sum(p.is_list for p in element.properties)
        else:
            lengths = _first_row_lengths(data, offset, element, order) if has_lists else []
        if lengths is None:
            raise _truncated(path, element, 0)
        dtype = _row_dtype(element, order, lengths)
        fits = min(n, (len(data) - offset) // dtype.itemsize) if dtype.itemsize else n
        records = np.frombuffer(data, dtype, fits, offset)
        uniform = all(
            (records[f"{p.name}#count"] == records[f"{p.name}#count"][:1]).all()
            for p in element.properties
            if p.is_list
        )
        if uniform and fits < n:
            raise _truncated(path, element, fits)
        if uniform:
            cols: Columns = {}
            for prop in element.properties:
                if prop.is_list:
                    col = records[prop.name]
                    cols[prop.name] = (col.reshape(-1), np.full(n, col.shape[1], np.int64))
                else:
                    cols[prop.name] = records[prop.name]
            offset += n * dtype.itemsize
        else:
            cols, offset = _read_binary_mixed(data, offset, element, order, path)
        out[element.name] = cols
    if offset < len(data):
        warn(f"{path}: {len(data) - offset} bytes after the last element ignored")
    return out


def _read_binary_mixed(data: bytes, offset: int, element: Element, order: str, path: Path) -> tuple[Columns, int]:
    """Rows whose lists differ in length (e.g. triangles and quads): one row at a time.

    Binary rows of varying size cannot be located without reading every count before them, so this path
    walks the rows in Python (about a second per million rows); files of one polygon size take the
    one-call path above.
    """
    scalars = {p.name: [] for p in element.properties if not p.is_list}
    lists = {p.name: ([], []) for p in element.properties if p.is_list}
    codes = {p.name: struct.Struct(order + np.dtype(p.dtype).char) for p in element.properties}
    counts = {p.name: struct.Struct(order + np.dtype(p.count_dtype).char) for p in element.properties if p.is_list}
    size = len(data)
    for row in range(element.count):
        for prop in element.properties:
            try:
                if prop.is_list:
                    (k,) = counts[prop.name].unpack_from(data, offset)
                    offset += counts[prop.name].size
                    step = codes[prop.name].size * k
                    if offset + step > size:
                        raise struct.error
                    lists[prop.name][0].append(data[offset : offset + step])
                    lists[prop.name][1].append(k)
                    offset += step
                else:
                    scalars[prop.name].append(codes[prop.name].unpack_from(data, offset)[0])
                    offset += codes[prop.name].size
            except struct.error:
                raise _truncated(path, element, row) from None
    cols: Columns = {}
    for prop in element.properties:
        if prop.is_list:
            chunks, ks = lists[prop.name]
            cols[prop.name] = (np.frombuffer(b"".join(chunks), order + prop.dtype), np.asarray(ks, np.int64))
        else:
            cols[prop.name] = np.asarray(scalars[prop.name], order + prop.dtype)
    return cols, offset


# -- from columns to mesh arrays ----------------------------------------------------------------


def _pick(cols: Columns, names: tuple[tuple[str, ...], ...], need: int) -> tuple[list[np.ndarray], list[str]]:
    """The first name set whose first ``need`` names are all scalar columns (plus any optional extras)."""
    for group in names:
        if all(isinstance(cols.get(g), np.ndarray) for g in group[:need]):
            used = [g for g in group if isinstance(cols.get(g), np.ndarray)]
            return [cols[g] for g in used], used
    return [], []


def read_ply(path: Path) -> MeshArrays:
    """Read a PLY file (ASCII or binary, point cloud or mesh) into plain arrays.

    Returns a :class:`MeshArrays` with vertices (n, 3) float64, faces (m, 3) int64 fan-triangulated
    (face_rows (m,) the face row each triangle came from), colours (n, 4) uint8, normals (n, 3) float32,
    wedge UVs and texture, labels (m,) int32, and the other vertex properties in ``vertex_scalars``.
    """
    data = path.read_bytes()
    header = parse_header(data, path)
    names = [e.name for e in header.elements]
    if "vertex" not in names:
        raise InputError("the file has no 'vertex' element", path=path)
    reader = _read_ascii if header.format == "ascii" else _read_binary
    elements = reader(data, header, path)
    for name in names:
        if name not in ("vertex", "face"):
            warn(f"{path}: element {name!r} ignored")

    vert = elements["vertex"]
    for axis in "xyz":
        if not isinstance(vert.get(axis), np.ndarray):
            raise InputError(f"no scalar property {axis!r}", path=path, where="element vertex")
    vertices = np.empty((len(vert["x"]), 3))  # filled column by column: no float32 (n, 3) copy on the way
    for axis, name in enumerate("xyz"):
        vertices[:, axis] = vert[name]
    vtype = next(e for e in header.elements if e.name == "vertex").property("x").dtype
    top = float(np.abs(vertices).max()) if len(vertices) else 0.0
    if vtype == "f4" and top > 1e5:
        warn(f"{path}: positions are stored as float32 with values up to {top:.3g}: the file itself keeps "
             f"only about {np.spacing(np.float32(top)):.3g} units of precision")  # fmt: skip
    used = {"x", "y", "z"}
    rgba, names_c = _pick(vert, COLOR_NAMES, 3)
    normals, names_n = _pick(vert, NORMAL_NAMES, 3)
    uv, names_uv = _pick(vert, UV_NAMES, 2)
    used.update(names_c, names_n, names_uv)
    colors = to_rgba8(rgba) if rgba else None
    normals = np.stack(normals, axis=1).astype(np.float32) if normals else None
    scalars = {}
    for name, col in vert.items():
        if name in used:
            continue
        if isinstance(col, tuple):
            warn(f"{path}: list property {name!r} of element vertex ignored")
        else:
            scalars[name] = np.ascontiguousarray(col, col.dtype.newbyteorder("="))  # not a view of the file
    out = MeshArrays(vertices=vertices, colors=colors, normals=normals, vertex_scalars=scalars)

    face = elements.get("face")
    if face is None or not next(e.count for e in header.elements if e.name == "face"):
        if uv:
            warn(f"{path}: per-vertex texture coordinates of a point cloud ignored")
        return out
    index_name = next((n for n in INDEX_NAMES if isinstance(face.get(n), tuple)), None)
    if index_name is None:
        raise InputError("no list property 'vertex_indices'", path=path, where="element face")
    items, lengths = face[index_name]
    if (lengths < 3).any():
        warn(f"{path}: {int((lengths < 3).sum())} faces with fewer than 3 vertices skipped")
    tris, rows = fan_triangulate(items.astype(np.int64), lengths)
    out.faces, out.face_rows = tris, rows
    dropped = []
    for name, col in face.items():
        if name == index_name:
            continue
        if name == "texcoord" and isinstance(col, tuple):
            values, k = col
            bad = np.flatnonzero(k != 2 * lengths)
            if len(bad):
                raise InputError(
                    f"row {int(bad[0])}: {int(k[bad[0]])} texture coordinates for {int(lengths[bad[0]])} corners",
                    path=path,
                    where="element face, property texcoord",
                )
            out.uvs = fan_triangulate(values.astype(np.float32).reshape(-1, 2), lengths)[0]
        elif name.lower() in LABEL_NAMES and isinstance(col, np.ndarray):
            if not np.array_equal(col, np.rint(col)):
                raise InputError("segment labels must be whole numbers", path=path,
                                 where=f"element face, property {name}")
            out.labels = col.astype(np.int32)[rows]
        else:
            dropped.append(name)
    if dropped:
        warn(f"{path}: per-face properties {', '.join(dropped)} ignored (the model keeps only a face label)")
    if out.uvs is None and uv:
        out.uvs = np.stack(uv, axis=1).astype(np.float32)[tris]
    if out.uvs is not None:
        texture_file = next((c.split(None, 1)[1] for c in header.comments if c.startswith("TextureFile ")), None)
        if texture_file is None:
            warn(f"{path}: texture coordinates ignored: no 'comment TextureFile' names the image")
            out.uvs = None
        else:
            file = path.parent / texture_file.strip()
            out.texture = texture_from_file(file, path=path, where="comment TextureFile")
            out.sources = (file,)
    return out


# -- the writer twin ----------------------------------------------------------------------------


def write_ply(
    mesh: Mesh, *, origin: np.ndarray | None = None, binary: bool = True, texture_file: str | None = None
) -> bytes:
    """Encode ``mesh`` as a PLY file (binary little-endian by default) and return its bytes.

    Positions: with no origin (or an all-zero one) ``float x y z`` (float32), the mesh's own coordinates;
    with a nonzero origin ``double x y z`` of ``mesh.vertices + origin``, so a georeferenced scan's
    absolute coordinates survive the file and reading it back recentres to the same origin.
    Then ``float nx ny nz`` when the mesh has normals, ``uchar red green blue alpha`` when it has colours,
    the 1-D ``vertex_scalars`` in their own types, and for faces ``list uchar int vertex_indices``,
    ``list uchar float texcoord`` when it has wedge UVs (``texture_file`` becomes a
    ``comment TextureFile`` line; the image itself is the caller's to write) and ``int label`` when any
    face label is nonzero. Sizes are computed first and every element is one packed record array.
    """
    o = np.zeros(3) if origin is None else np.asarray(origin, np.float64).reshape(3)
    georef = bool(np.any(o != 0))
    order = "<" if binary else "="
    n, m = mesh.n_vertices, mesh.n_faces
    vfields: list[tuple[str, str]] = [(a, "f8" if georef else "f4") for a in "xyz"]
    if mesh.normals is not None:
        vfields += [("nx", "f4"), ("ny", "f4"), ("nz", "f4")]
    if mesh.colors is not None:
        vfields += [("red", "u1"), ("green", "u1"), ("blue", "u1"), ("alpha", "u1")]
    inverse = {v: k for k, v in TYPES.items() if not k[-1].isdigit()}
    scalars = {
        k: v for k, v in mesh.vertex_scalars.items()
        if v.ndim == 1 and v.dtype.str[1:] in inverse and k not in dict(vfields)
    }
    vfields += [(k, v.dtype.str[1:]) for k, v in scalars.items()]
    vrec = np.zeros(n, [(k, order + t) for k, t in vfields])
    xyz = mesh.vertices + o if georef else mesh.vertices
    for i, a in enumerate("xyz"):
        vrec[a] = xyz[:, i]
    if mesh.normals is not None:
        for i, a in enumerate(("nx", "ny", "nz")):
            vrec[a] = mesh.normals[:, i]
    if mesh.colors is not None:
        for i, a in enumerate(("red", "green", "blue", "alpha")):
            vrec[a] = mesh.colors[:, i]
    for k, v in scalars.items():
        vrec[k] = v

    ffields = [("n", "u1"), ("vertex_indices", "i4", (3,))]
    if mesh.uvs is not None:
        ffields += [("nt", "u1"), ("texcoord", "f4", (6,))]
    labelled = mesh.labels is not None and bool(mesh.labels.any())
    if labelled:
        ffields += [("label", "i4")]
    frec = np.zeros(m, [(f[0], order + f[1], *f[2:]) for f in ffields])
    if m:
        frec["n"] = 3
        frec["vertex_indices"] = mesh.faces
        if mesh.uvs is not None:
            frec["nt"] = 6
            frec["texcoord"] = mesh.uvs.reshape(m, 6)
        if labelled:
            frec["label"] = mesh.labels

    lines = ["ply", f"format {'binary_little_endian' if binary else 'ascii'} 1.0", "comment heritage-publisher"]
    if georef:
        lines.append("comment absolute coordinates (origin {:.17g} {:.17g} {:.17g})".format(*o))
    if mesh.uvs is not None and texture_file:
        lines.append(f"comment TextureFile {texture_file}")
    lines.append(f"element vertex {n}")
    lines += [f"property {inverse[t]} {k}" for k, t in vfields]
    lines.append(f"element face {m}")
    lines.append("property list uchar int vertex_indices")
    if mesh.uvs is not None:
        lines.append("property list uchar float texcoord")
    if labelled:
        lines.append("property int label")
    head = ("\n".join(lines) + "\nend_header\n").encode("ascii")
    if binary:
        return head + vrec.tobytes() + frec.tobytes()
    return head + _ascii_rows(vrec) + _ascii_rows(frec)


def _ascii_rows(records: np.ndarray) -> bytes:
    """One text line per record: floats with enough digits to read back exactly, integers as is."""
    if not len(records):
        return b""
    columns, formats = [], []
    for name in records.dtype.names:
        base = records.dtype[name].base
        col = records[name].reshape(len(records), -1)
        columns.append(col.astype(np.float64))
        code = ("%.9g" if base.itemsize == 4 else "%.17g") if base.kind == "f" else "%d"
        formats += [code] * col.shape[1]
    buf = io.BytesIO()
    np.savetxt(buf, np.hstack(columns), fmt=formats)
    return buf.getvalue()


READERS = {"ply": read_ply}
