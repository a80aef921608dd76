"""``report/sizes.json``, ``.csv``, ``.md``: the paper's Table 2 for one object.

One row per level: its faces, the PLY and glTF files, the U3D stream (raw and Flate-compressed, as the
PDF embeds it), and, in the row of the level each deliverable carries, the PDF, the single-file HTML,
the ``html/`` folder and the e-mail zip. Every figure is measured on bytes the build made; the level
of the PDF is found by matching its embedded 3D stream against each level's U3D.
"""

from __future__ import annotations

import csv
import io
import json
import zlib
from dataclasses import asdict, dataclass
from typing import Mapping

from .publication import Publication

__all__ = ["SizeRow", "size_rows", "sizes_files", "format_sizes", "human_size"]


@dataclass(frozen=True)
class SizeRow:
    """Bytes of one level in each format (None: not made); pdf, html, html_folder and zip only in
    the row of the level that deliverable carries."""

    level: str
    faces: int
    ply: int | None
    glb: int | None
    u3d: int | None
    u3d_flate: int | None
    pdf: int | None = None
    html: int | None = None
    html_folder: int | None = None
    zip: int | None = None


def human_size(n: int | None) -> str:
    if n is None:
        return ""
    for unit, scale in (("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.2f} {unit}"
    return f"{n} B"


def _embedded_u3d(pdf: bytes) -> list[bytes]:
    """The U3D streams of a PDF, decoded (3D annotations of the native engine, RichMedia assets of
    media9's): every stream whose data starts with the U3D file header block type."""
    import pikepdf

    found = []
    with pikepdf.open(io.BytesIO(pdf)) as doc:
        for obj in doc.objects:
            if isinstance(obj, pikepdf.Stream) and obj.get("/Subtype") != "/Image":
                try:
                    data = obj.read_bytes()
                except pikepdf.PdfError:
                    continue
                if data[:4] == b"U3D\0":
                    found.append(data)
    return found


def _u3d_sizes(publication: Publication) -> dict[str, bytes]:
    """Level name -> U3D bytes, encoded with the project's PDF settings (surfaces only)."""
    from .builders.pdf.model3d import build_model3d
    from .errors import StageError

    out = {}
    for lod in publication.lods:
        if lod.mesh.is_point_cloud:
            continue
        try:
            out[lod.name] = build_model3d(lod, publication.segments, publication.project.pdf).data
        except StageError:
            continue
    return out


def size_rows(publication: Publication, files: Mapping[str, bytes], ply_sizes: Mapping[str, int]) -> list[SizeRow]:
    """The table for ``publication`` whose deliverables are ``files`` (relative path -> bytes)."""
    ident = publication.identifier
    u3d = _u3d_sizes(publication)
    pdf = files.get(f"{ident}.pdf")
    pdf_level = None
    if pdf is not None:
        embedded = _embedded_u3d(pdf)
        pdf_level = next((name for name, data in u3d.items() if data in embedded), None)
    html_level = None
    if f"{ident}.html" in files:
        from .builders.html.models import choose_lods

        html_level = choose_lods(publication.lods, publication.project.html)[0].name
    folder = sum(len(data) for name, data in files.items() if name.startswith("html/")) or None
    rows = []
    for lod in publication.lods:
        name = lod.name
        data = u3d.get(name)
        row = SizeRow(name, lod.mesh.n_faces, ply_sizes.get(name),
                      len(files[f"lods/{name}.glb"]) if f"lods/{name}.glb" in files else None,
                      None if data is None else len(data), None if data is None else len(zlib.compress(data, 6)))
        if name == pdf_level:
            row = SizeRow(**{**asdict(row), "pdf": len(pdf)})
        if name == html_level:
            row = SizeRow(**{**asdict(row), "html": len(files[f"{ident}.html"]), "html_folder": folder,
                             "zip": len(files[f"{ident}-email.zip"]) if f"{ident}-email.zip" in files else None})
        rows.append(row)
    return rows


COLUMNS = ("level", "faces", "PLY", "glTF", "U3D", "U3D (Flate)", "PDF", "HTML", "html/", "zip")


def format_sizes(rows: list[SizeRow]) -> list[list[str]]:
    """The table as text cells, header first (sizes in kB/MB)."""
    table = [list(COLUMNS)]
    for r in rows:
        table.append([r.level, f"{r.faces:,}", *(human_size(v) for v in (r.ply, r.glb, r.u3d, r.u3d_flate, r.pdf,
                                                                     r.html, r.html_folder, r.zip))])
    return table


def _markdown(rows: list[SizeRow], title: str, notes: list[str]) -> bytes:
    table = format_sizes(rows)
    lines = [f"# Sizes: {title}", "", "| " + " | ".join(table[0]) + " |",
             "|" + "|".join(["---"] + ["---:"] * (len(table[0]) - 1)) + "|"]
    lines += ["| " + " | ".join(cells) + " |" for cells in table[1:]]
    lines += ["", *notes]
    return ("\n".join(lines) + "\n").encode("utf-8")


def sizes_files(publication: Publication, files: Mapping[str, bytes], ply_sizes: Mapping[str, int]) -> dict[str, bytes]:
    """``report/sizes.json``, ``.csv`` and ``.md``."""
    rows = size_rows(publication, files, ply_sizes)
    notes = ["PLY and glTF: the level files under lods/ (PLY sizes are measured even when the licence keeps "
             "lods/ out of the deliverable). U3D: the level encoded as the PDF embeds it; Flate: zlib level 6.",
             "PDF, HTML (single file), html/ (folder) and zip (the e-mail package) are in the row of the level "
             "they carry (the HTML's largest level; it also carries smaller ones)."]
    doc = {"object": publication.identifier, "levels": [asdict(r) for r in rows]}
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(list(asdict(rows[0]).keys()) if rows else [])
    for r in rows:
        writer.writerow(["" if v is None else v for v in asdict(r).values()])
    return {"report/sizes.json": (json.dumps(doc, indent=2) + "\n").encode(),
            "report/sizes.csv": out.getvalue().encode(),
            "report/sizes.md": _markdown(rows, publication.project.object.title, notes)}
