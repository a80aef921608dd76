"""``publisher init``: a commented starter project file written from a scan's statistics.

The file is valid as written (``publisher build`` runs on it), every option is present with its
docstring as a comment, and the values that depend on the scan are suggested from it: the Poisson
depth from the point spacing, the units from the size, the levels from the face count.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

from pydantic import BaseModel

from .config import DEFAULT_RATIOS, HtmlSettings, Lods, Outputs, Reconstruction, TextureSettings
from .inspect import ScanFacts
from .stages.reconstruct import depth_for_density, trial_faces

__all__ = ["starter_toml", "suggest_depth", "guess_units", "guess_up_axis"]


def suggest_depth(extent: float, spacing: float) -> int:
    """The Poisson depth for a cloud's density: about two faces per point, between the paper's 8 and 14.

    extent : largest side of the bounding box; spacing : median nearest-neighbour distance
    (the rule of ``depth = "auto"``: :func:`publisher.stages.reconstruct.depth_for_density`).
    """
    return depth_for_density(extent, spacing)


def expected_faces(cloud_path: Path, depth: int) -> int:
    """Faces the reconstruction of the cloud at ``cloud_path`` will have at ``depth`` (a trial
    reconstruction of a subsample: :func:`publisher.stages.reconstruct.trial_faces`)."""
    from .ingest import read_scan

    return trial_faces(read_scan(cloud_path).mesh, Reconstruction(), depth)


def guess_units(diagonal: float) -> str:
    """A guess from the object's size: heritage objects are 0.1 m to 100 m across."""
    if diagonal > 300:
        return "mm"
    return "m" if diagonal < 100 else "unknown"


def guess_up_axis(format: str) -> str:
    """glTF mandates +Y up and OBJ exporters mostly follow it; survey formats and PLY are Z up."""
    return "y" if format in ("gltf", "obj") else "z"


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return json.dumps(str(value), ensure_ascii=False)


def _comment(text: str | None, indent: str = "") -> str:
    if not text:
        return ""
    return "".join(f"{indent}# {line.strip()}\n" for line in text.strip().splitlines())


def _section(name: str, model: BaseModel, overrides: dict | None = None, skip=()) -> str:
    overrides = overrides or {}
    doc = type(model).__doc__
    out = [f"\n{_comment(doc)}[{name}]\n"]
    for key, info in type(model).model_fields.items():
        if key in skip:
            continue
        value = overrides.get(key, getattr(model, key))
        out.append(_comment(info.description) + f"{key} = {_toml(value)}\n")
    return "".join(out)


def _identifier(stem: str) -> str:
    slug = re.sub(r"[^A-Za-z0-9._-]+", "-", stem).strip("-._")
    return slug or "object"


def starter_toml(facts: ScanFacts, scan_path: Path, project_path: Path) -> str:
    """The text of a starter project file for the scan at ``scan_path``, to be saved at ``project_path``."""
    rel = Path(os.path.relpath(Path(scan_path).resolve(), Path(project_path).resolve().parent))
    cloud = facts.kind == "point cloud"
    extent = max(hi - lo for lo, hi in zip(facts.bounds_min, facts.bounds_max))
    depth = suggest_depth(extent, facts.point_spacing)
    faces = facts.faces if not cloud else expected_faces(Path(scan_path), depth)
    stats = [
        f"Scan: {scan_path.name} ({facts.format}, {facts.kind}), {facts.vertices:,} vertices, "
        f"{facts.faces:,} faces",
        f"attributes: {', '.join(facts.attributes) or 'none'}",
        f"bounds: {', '.join(f'{v:.4g}' for v in facts.bounds_min)} .. "
        f"{', '.join(f'{v:.4g}' for v in facts.bounds_max)} (diagonal {facts.diagonal:.4g})",
        f"median point spacing: {facts.point_spacing:.4g}",
    ]
    if facts.topology is not None:
        t = facts.topology
        stats.append(f"topology: {t.components} component(s), {t.holes} hole(s), "
                     f"{'watertight' if t.watertight else 'open'}")
    if any(facts.origin):
        stats.append(f"georeferenced: recentred on {', '.join(f'{v:.10g}' for v in facts.origin)}")
    if cloud:
        stats.append(f"suggested Poisson depth {depth} (cells of about {extent / 2 ** depth:.3g}: about "
                     f"{faces:,} faces, {faces / max(facts.vertices, 1):.1f} per point)")
    levels = "".join(
        f"[[lods.levels]]\nratio = {r}\n# about {int(r * faces):,} faces\n\n" for r in DEFAULT_RATIOS)
    head = (
        "# heritage-publisher project file (TOML). Written by `publisher init`; edit, then run\n"
        "#   publisher build publisher.toml -o out\n#\n"
        + "".join(f"# {line}\n" for line in stats)
        + "\n# Units of the scan's coordinates: m, cm, mm, in, ft or unknown (guessed from the size).\n"
        f"units = {_toml(guess_units(facts.diagonal))}\n"
        "# The axis that points up in the scan: x, y, z, -x, -y, -z (glTF and most OBJ files: y).\n"
        f"up_axis = {_toml(guess_up_axis(facts.format))}\n"
        "\n# The heritage object: shown on the title page and stored in every deliverable's metadata.\n"
        "[object]\n"
        "# Title of the object.\n"
        f"title = {_toml(scan_path.stem.replace('_', ' '))}\n"
        "# Stable inventory identifier; also the base name of output files (letters, digits, . _ -).\n"
        f"identifier = {_toml(_identifier(scan_path.stem))}\n"
        "# Institution that holds the object or publishes the model.\ninstitution = \"\"\n"
        "# People or bodies who made the model.\ncreators = []\n"
        "# Date of the model (ISO 8601).\ndate = \"\"\n"
        "# A paragraph describing the object.\ndescription = \"\"\n"
        "# SPDX licence id (CC-BY-4.0, CC0-1.0, ...) or rights statement URI. Until you know, the\n"
        "# most restrictive statement: In Copyright.\n"
        "licence = \"https://rightsstatements.org/vocab/InC/1.0/\"\n"
        "# The credit line required by the licence.\nattribution = \"\"\n\n"
        "# How the scan was made.\n[object.acquisition]\n"
        "method = \"\"\ninstrument = \"\"\nsoftware = \"\"\ndate = \"\"\noperator = \"\"\nnotes = \"\"\n\n"
        "# The scan files, relative to this file.\n"
        f"[[inputs]]\npath = {_toml(rel.as_posix())}\n"
    )
    recon = Reconstruction()
    body = _section("reconstruct", recon, {"depth": depth, "threads": os.cpu_count() or 1})
    if not cloud:
        body = "\n# The input is a mesh: reconstruction is skipped unless points_from_mesh = true." + body
    body += _section("lods", Lods(), skip=("levels",))
    body += "\n# The levels of detail, largest first: ratio of the full mesh's faces, or faces = N;\n" \
            "# method = \"remesh\" resamples instead of decimating.\n" + levels
    body += _section("texture", TextureSettings()).lstrip("\n")
    body += _section("html", HtmlSettings())
    body += _section("outputs", Outputs())
    return head + body
