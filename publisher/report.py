"""The deviation report (the paper's Table 1 for any object) as JSON, CSV and Markdown, and its reader.

One row per level: faces, vertices, binary PLY size, and the deviation to the full-resolution mesh
(mean, RMS, max, standard deviation) in scan units and relative to the bounding-box diagonal.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import asdict, dataclass, fields
from pathlib import Path

from .errors import InputError
from .model import Lod

__all__ = ["unit_name", "DeviationRow", "deviation_rows", "deviation_json", "deviation_csv", "deviation_markdown",
           "read_deviation_json", "format_table"]


@dataclass(frozen=True)
class DeviationRow:
    """One level in the deviation table (lengths in scan units; *_rel divided by the diagonal)."""

    name: str
    method: str
    faces: int
    vertices: int
    ply_bytes: int
    mean: float
    rms: float
    max: float
    std: float
    mean_rel: float
    rms_rel: float
    max_rel: float
    std_rel: float
    textured: bool


def deviation_rows(lods: list[Lod], ply_sizes: dict[str, int]) -> list[DeviationRow]:
    """Rows for levels whose deviation has been measured; ``ply_sizes`` maps level name to bytes."""
    rows = []
    for lod in lods:
        d = lod.deviation
        rows.append(DeviationRow(
            name=lod.name, method=lod.method, faces=lod.mesh.n_faces, vertices=lod.mesh.n_vertices,
            ply_bytes=int(ply_sizes[lod.name]), mean=d.mean, rms=d.rms, max=d.max, std=d.std,
            mean_rel=d.mean_rel, rms_rel=d.rms_rel, max_rel=d.max_rel, std_rel=d.std_rel,
            textured=lod.mesh.texture is not None))
    return rows


def deviation_json(rows: list[DeviationRow], units: str, diagonal: float) -> bytes:
    doc = {"units": units, "diagonal": diagonal, "levels": [asdict(r) for r in rows]}
    return (json.dumps(doc, indent=2, ensure_ascii=False) + "\n").encode()


def read_deviation_json(path: Path) -> list[DeviationRow]:
    """The reader twin of :func:`deviation_json`."""
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
        names = {f.name for f in fields(DeviationRow)}
        return [DeviationRow(**{k: v for k, v in row.items() if k in names}) for row in doc["levels"]]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(f"not a deviation report: {exc}", path=path) from None


def deviation_csv(rows: list[DeviationRow]) -> bytes:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    names = [f.name for f in fields(DeviationRow)]
    writer.writerow(names)
    for row in rows:
        writer.writerow([repr(v) if isinstance(v, float) else v for v in (getattr(row, n) for n in names)])
    return buffer.getvalue().encode()


def _size(n: int) -> str:
    for unit, scale in (("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.1f} {unit}"
    return f"{n} B"


def unit_name(units: str) -> str:
    """How lengths in ``units`` are labelled: the unit, or "units" when the scale is unknown."""
    return "units" if units == "unknown" else units


def format_table(rows: list[DeviationRow], units: str) -> list[list[str]]:
    """Header and rows as strings, numbers formatted once for every text output."""
    u = f" ({unit_name(units)})"
    head = ["level", "method", "faces", "vertices", "PLY", f"mean{u}", f"RMS{u}", f"max{u}", f"std{u}",
            "mean/diag", "max/diag"]
    body = [[r.name, r.method, f"{r.faces:,}", f"{r.vertices:,}", _size(r.ply_bytes), f"{r.mean:.4g}",
             f"{r.rms:.4g}", f"{r.max:.4g}", f"{r.std:.4g}", f"{r.mean_rel:.2e}", f"{r.max_rel:.2e}"]
            for r in rows]
    return [head, *body]


def deviation_markdown(rows: list[DeviationRow], units: str, title: str) -> bytes:
    table = format_table(rows, units)
    lines = [f"# Deviation of the levels of detail: {title}", "",
             "Distance from each level's surface to the full-resolution mesh.", "",
             "| " + " | ".join(table[0]) + " |", "|" + "---|" * len(table[0])]
    lines += ["| " + " | ".join(cells) + " |" for cells in table[1:]]
    return ("\n".join(lines) + "\n").encode()
