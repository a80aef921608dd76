"""``publisher init``: a commented starter project file written from a scan's statistics.

The file is valid as written (``publisher build`` runs on it), every section of the schema is there
and every option is present with its docstring as a comment (``[budget] email``, which has no value
by default, and ``[[segments]]``, ``[[views]]`` and ``[[annotations]]`` examples with every option of
theirs are commented out), and the values that depend on the scan are suggested from it: the Poisson
depth from the point spacing, the units from the format, the levels from the face count, title and
identifier from the file name.
"""

from __future__ import annotations

import json
import os
import re
import textwrap
import typing
import warnings
from pathlib import Path

from pydantic import BaseModel

from .config import (
    DEFAULT_RATIOS,
    AcquisitionMetadata,
    AnnotationImageSpec,
    AnnotationSpec,
    BudgetSettings,
    DrawingSettings,
    ElevationSpec,
    HtmlSettings,
    LimitsSettings,
    LodLevel,
    LodSettings,
    NamedViewSpec,
    ObjectMetadata,
    OutputSettings,
    ParadataSettings,
    PdfSettings,
    ReconstructionSettings,
    RecordsSettings,
    ReportSettings,
    Rule,
    SectionSpec,
    SegmentationSettings,
    SegmentSpec,
    StyleSettings,
    TextureSettings,
    TourSpec,
    TourStepSpec,
)
from .errors import PublisherWarning
from .ingest import READERS
from .inspect import ScanFacts
from .model import Mesh, Scan
from .progress import human_bytes
from .stages.reconstruct import depth_for_density, trial_faces

__all__ = ["starter_toml", "suggest_depth", "guess_units", "guess_up_axis", "scan_name"]


def suggest_depth(extent: float, spacing: float) -> int:
    """The Poisson depth for a cloud's density: about two faces per point, between the paper's 8 and 14.

    extent : largest side of the bounding box; spacing : median nearest-neighbour distance
    (the rule of ``depth = "auto"``: :func:`publisher.stages.reconstruct.depth_for_density`).
    """
    return depth_for_density(extent, spacing)


def expected_faces(cloud: Mesh, depth: int) -> int:
    """Faces the reconstruction of ``cloud`` will have at ``depth`` (a trial reconstruction of a
    subsample: :func:`publisher.stages.reconstruct.trial_faces`)."""
    return trial_faces(cloud, ReconstructionSettings(), depth)


def planned_depth(scan: Scan, depth: int, faces: int) -> tuple[int, int, list[str]]:
    """(depth, faces, comment lines): the plan of reconstructing ``scan``'s cloud at the density's
    ``depth`` on this machine under the default memory limit, and, when it does not fit, the largest
    smaller depth that does (:mod:`publisher.plan`). A cloud that the default ``tiles = "auto"`` cuts
    into tiles is planned in tiles, as the build will plan it."""
    from .plan import cloud_workload, estimate, held_bytes, machine_cores, machine_memory, tiled_share
    from .stages.tiles import tile_size_for

    machine = machine_memory()
    limit = LimitsSettings().memory_bytes(machine)
    held = held_bytes(scan.mesh)
    settings = ReconstructionSettings()
    points = scan.mesh.vertices
    tiled = tiled_share(points, tile_size_for(points, settings), settings.threads)
    plan = estimate(cloud_workload(points, held, depth, faces, tiled), limit)
    where = (f"plan on this machine ({machine_cores()} cores, {human_bytes(machine)}; the build may use "
             f"{LimitsSettings().memory} of it, [limits] memory):")
    if plan.fits:
        return depth, faces, [where, f"  depth {depth}: {plan.summary()}"]
    lines = [where, f"  depth {depth} (the density's) needs about {human_bytes(plan.peak_bytes)}: it does not fit"]
    for smaller in range(depth - 1, 7, -1):
        fewer = faces // 4 ** (depth - smaller)
        candidate = estimate(cloud_workload(points, held, smaller, fewer, tiled), limit)
        if candidate.fits:
            warnings.warn(f"{scan.sources[0]}: Poisson depth {depth} would need about "
                          f"{human_bytes(plan.peak_bytes)}, more than the {human_bytes(limit)} a build may use "
                          f"here; the project file asks for depth {smaller}", PublisherWarning, stacklevel=2)
            return smaller, fewer, lines + [f"  depth {smaller}, suggested: {candidate.summary()}"]
    warnings.warn(f"{scan.sources[0]}: even Poisson depth 8 would need more than the {human_bytes(limit)} a "
                  "build may use here; set [limits] memory or [reconstruct] tiles", PublisherWarning, stacklevel=2)
    return depth, faces, lines + ["  no depth from 8 fits: raise [limits] memory, or use [reconstruct] tiles"]


UNITS_BY_FORMAT = {"gltf": "m", "e57": "m"}
"""Formats whose standard fixes the unit: glTF 2.0 (metres) and ASTM E57 (metres). PLY, OBJ, XYZ/PTS
and LAS (its coordinate system's unit) do not say."""


def guess_units(format: str) -> str:
    """The units of a scan's coordinates when its format says them, else "unknown": a photogrammetric
    reconstruction has an arbitrary scale, and the object's size cannot tell metres from anything else."""
    return UNITS_BY_FORMAT.get(format, "unknown")


def guess_up_axis(scan_path: Path, scan: Scan | None = None) -> tuple[str, str]:
    """The starter's up axis and its ``up_axis`` line with a comment: the axis estimated from the scan's
    geometry and its file's hints, how sure the estimate is and why (unsure: the format's convention,
    and a warning). ``scan``: the file as read, when it has been (else it is read here)."""
    from .ingest import read_scan
    from .orientation import estimate_up_axis, read_header_hints

    scan = scan or read_scan(scan_path)
    estimate = estimate_up_axis(scan.mesh, scan.format, read_header_hints(scan_path),
                                georeferenced=bool(scan.origin.any()))
    why = "; ".join(estimate.cues) or "no cue"
    if estimate.fallback:
        warnings.warn(f"{scan_path}: {estimate.summary()}; check up_axis in the project file",
                      PublisherWarning, stacklevel=2)
        convention = "glTF" if scan.format == "gltf" else scan.format.upper()
        said = (f"# Unsure (confidence {estimate.confidence:.2f}; the geometry suggests {estimate.estimated}: "
                f"{why}),\n# so this is the {convention} convention. Check it in the page's \"Which way is "
                "up\" panel.\n")
    else:
        said = f"# Estimated from the scan: {estimate.axis}, confidence {estimate.confidence:.2f} ({why}).\n"
    line = ("# The axis that points up in the scan: x, y, z, -x, -y, -z, or \"auto\" (estimated at each "
            "build).\n" + said + f"up_axis = {_toml(estimate.axis)}\n")
    return estimate.axis, line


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
    return "".join(f"{indent}# {line.strip()}".rstrip() + "\n" for line in text.strip().splitlines())


def _wrapped(text: str, indent: str = "") -> str:
    """``text`` as comment lines of at most 100 characters, continuation lines indented by two more."""
    words = " ".join(text.split()).replace(" = ", "\0")  # "key = value" stays on one line
    lines = textwrap.wrap(words, width=100 - len(indent) - 2, subsequent_indent="  ", break_long_words=False)
    return "".join(f"# {indent}{line}".replace("\0", " = ") + "\n" for line in lines)


_UNSET_EXAMPLES = {"email": "10MB"}
"""Values shown, commented out, for options that are unset by default."""


def _option(key: str, info, value) -> str:
    """One option as its docstring in comments, then ``key = value`` (commented out when unset)."""
    if value is None:
        return _comment(info.description) + f"# {key} = {_toml(_UNSET_EXAMPLES.get(key, ''))}\n"
    return _comment(info.description) + f"{key} = {_toml(value)}\n"


def _section(name: str, model: BaseModel, overrides: dict | None = None, skip=(),
             doc: str | None = None) -> str:
    """``[name]`` with the model's docstring as a comment, then every option but the nested sections
    and ``skip``."""
    overrides = overrides or {}
    out = [f"\n{_comment(doc or type(model).__doc__)}[{name}]\n"]
    for key, info in type(model).model_fields.items():
        value = overrides.get(key, getattr(model, key))
        if key in skip or isinstance(value, BaseModel):
            continue
        out.append(_option(key, info, value))
    return "".join(out)


SCAN_SUFFIXES = frozenset(READERS) | {".copc", ".gz", ".bz2", ".xz", ".zst", ".zip", ".tar", ".drc"}
"""What :func:`scan_name` strips off a file name: the readers' extensions, COPC's ``.copc`` and archive
or compression suffixes (``statue.copc.laz``, ``scan.ply.gz``)."""


def scan_name(path: Path) -> str:
    """The file name without its scan suffixes: ``statue_scan.copc.laz`` -> ``statue_scan``."""
    name = Path(path).name
    while True:
        stem, dot, suffix = name.rpartition(".")
        if not dot or not stem or f".{suffix.lower()}" not in SCAN_SUFFIXES:
            return name
        name = stem


def _title(name: str) -> str:
    return re.sub(r"\s+", " ", name.replace("_", " ")).strip() or "object"


def _identifier(name: str) -> str:
    slug = re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-._")
    return slug or "object"


def _syntax(annotation) -> str:
    """How a value of a rule option is written: [x, y, z], a number or the allowed strings."""
    if annotation == tuple[float, float, float]:
        return "[x, y, z]"
    if typing.get_origin(annotation) is typing.Literal:
        return " | ".join(_toml(v) for v in typing.get_args(annotation))
    return "<number>"


def _rules_help() -> str:
    """Every rule kind of the schema: its options' syntax and its docstring, as comment lines."""
    out = [("# Rules: rule = { kind = ..., <options> } (lengths in scan units, in the file's coordinates; "
            "options\n# with a default may be left out):\n")]
    for model in typing.get_args(typing.get_args(Rule)[0]):
        fields = model.model_fields
        options = ", ".join(f"{key} = {_syntax(info.annotation)}" for key, info in fields.items())
        out.append(f"#   {{ {options} }}\n")
        out.append(_wrapped(model.__doc__, "    "))
    return "".join(out)


def _segments_example(facts: ScanFacts, up_axis: str) -> str:
    """A commented ``[[segments]]`` example: two parts split half-way up the model, with every option
    of a segment and the rule syntax."""
    axis = up_axis.lstrip("-")
    index = "xyz".index(axis)
    middle = (facts.bounds_min[index] + facts.bounds_max[index]) / 2
    out = [("\n# The object's named parts (none: the whole model is one segment). Each segment takes\n"
            "# the faces of a rule, of values of the input's label attribute (labels = [...]) or of an\n"
            "# input file of its own; one segment with none of these takes the faces no other takes.\n"
            "# Earlier segments win. Options of a segment:\n")]
    for key, info in SegmentSpec.model_fields.items():
        out.append(_wrapped(f"{key}: {info.description}", "  "))
    out.append(_rules_help())
    out.append("# Example: the lower and upper halves along the up axis (remove the leading # to use it).\n")
    out.append(f'#[[segments]]\n#id = "lower"\n#name = "Lower part"\n#description = ""\n'
               f'#rule = {{ kind = "band", axis = "{axis}", max = {middle:.6g} }}\n#\n'
               f'#[[segments]]\n#id = "upper"\n#name = "Upper part"\n'
               f'#rule = {{ kind = "band", axis = "{axis}", min = {middle:.6g} }}\n')
    return "".join(out)


def _options_help(model, prefix: str = "") -> str:
    """Every option of ``model`` with its docstring, as wrapped comment lines."""
    return "".join(_wrapped(f"{prefix}{key}: {info.description}", "  ") for key, info in model.model_fields.items())


def _views_example() -> str:
    """A commented ``[[views]]`` example: a named three-quarter camera, with every option of a view."""
    return ("\n# Named cameras (none: the build's own views default, front, back, left, right and top).\n"
            + _wrapped(NamedViewSpec.__doc__) + "# Options of a view:\n" + _options_help(NamedViewSpec)
            + "# Example (remove the leading # to use it):\n"
            '#[[views]]\n#id = "three-quarter"\n#title = "Three-quarter view from the right"\n#azimuth = 45\n'
            '#elevation = 20\n#projection = "perspective"\n#fov = 30.0\n')


def _annotations_example(facts: ScanFacts, up_axis: str) -> str:
    """A commented ``[[annotations]]`` example at the middle of the bounding box's top, with every option
    of an annotation and of its photo, pointing to ``publisher annotate``."""
    index = "xyz".index(up_axis.lstrip("-"))
    point = [(lo + hi) / 2 for lo, hi in zip(facts.bounds_min, facts.bounds_max)]
    point[index] = (facts.bounds_min if up_axis.startswith("-") else facts.bounds_max)[index]
    return ("\n# Observations at places on the object (none by default), numbered in this order.\n"
            + _wrapped(AnnotationSpec.__doc__)
            + "# `publisher annotate publisher.toml --at X Y Z` (or --segment ID, or --view ID) prints an entry\n"
            "# with the point put on the surface and its normal, ready to paste here.\n"
            "# Options of an annotation:\n" + _options_help(AnnotationSpec)
            + "# Options of its image = { ... }:\n" + _options_help(AnnotationImageSpec, "image.")
            + "# Example (remove the leading # to use it; the point, the middle of the bounding box's top,\n"
            "# is moved onto the surface with a warning):\n"
            '#[[annotations]]\n#id = "crack-1"\n#title = "Hairline crack"\n#category = "damage"\n'
            f"#position = [{', '.join(f'{v:.6g}' for v in point)}]\n"
            '#text = "A *hairline* crack, about 12 cm long; see [the survey](https://example.org/survey)."\n'
            '#date = "2026-03-12"\n#author = "A. Surveyor"\n'
            '#links = [{ label = "Survey report", url = "https://example.org/survey" }]\n'
            '#view = "three-quarter"\n'
            '# image = { path = "photos/crack-1.jpg", alt = "The crack, a 5 cm scale beside it", credit = "" }\n')


def _drawings_example(facts: ScanFacts, up_axis: str) -> str:
    """Commented ``[[sections]]`` and ``[[elevations]]`` examples: a section across the up axis half-way
    up the model and the front elevation, with every option of each."""
    axis = up_axis.lstrip("-")
    index = "xyz".index(axis)
    middle = (facts.bounds_min[index] + facts.bounds_max[index]) / 2
    return ("\n# Measured drawings (none by default); they need the scan's units (not \"unknown\").\n"
            + _wrapped(SectionSpec.__doc__) + "# Options of a section:\n" + _options_help(SectionSpec)
            + _wrapped(ElevationSpec.__doc__) + "# Options of an elevation:\n" + _options_help(ElevationSpec)
            + "# Example: a section across the up axis half-way up, and the front elevation (remove the\n"
            "# leading # to use them):\n"
            f'#[[sections]]\n#id = "mid-height"\n#title = "Section at mid-height"\n#axis = "{axis}"\n'
            f"#offset = {middle:.6g}\n#\n"
            '#[[elevations]]\n#id = "front"\n#title = "Front elevation"\n#side = "front"\n')


def _tours_example() -> str:
    """A commented ``[[tours]]`` example: two steps through the build's own views, with every option."""
    return ("\n# Guided tours (none by default).\n" + _wrapped(TourSpec.__doc__) + "# Options of a tour:\n"
            + _options_help(TourSpec) + "# Options of a step:\n" + _options_help(TourStepSpec)
            + "# Example (remove the leading # to use it):\n"
            '#[[tours]]\n#id = "overview"\n#title = "Around the object"\n'
            '#steps = [\n#  { view = "front", caption = "The front." },\n'
            '#  { view = "back", caption = "The back." },\n#]\n')


def starter_toml(facts: ScanFacts, scan_path: Path, project_path: Path, scan: Scan | None = None) -> str:
    """The text of a starter project file for the scan at ``scan_path``, to be saved at ``project_path``;
    ``scan`` the file as read, when it has been (a survey-size file is read once)."""
    from .ingest import read_scan

    scan = scan or read_scan(scan_path)
    rel = Path(os.path.relpath(Path(scan_path).resolve(), Path(project_path).resolve().parent))
    cloud = facts.kind == "point cloud"
    extent = max(hi - lo for lo, hi in zip(facts.bounds_min, facts.bounds_max))
    depth = suggest_depth(extent, facts.point_spacing)
    faces = facts.faces if not cloud else expected_faces(scan.mesh, depth)
    plan_lines: list[str] = []
    if cloud:
        depth, faces, plan_lines = planned_depth(scan, depth, faces)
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
        stats.extend(plan_lines)
    levels = "".join(
        f"[[lods.levels]]\nratio = {r}\n# about {int(r * faces):,} faces\n\n" for r in DEFAULT_RATIOS)
    units = guess_units(facts.format)
    if units != "unknown":
        why_units = f"{facts.format} coordinates are in {units} by the format's standard"
    else:
        why_units = (f"{facts.format} files do not say, and a scan's scale may be arbitrary; lengths are "
                     "then given in \"units\": set m, cm or mm if you know")
    up_axis, up_line = guess_up_axis(Path(scan_path), scan)
    name = scan_name(scan_path)
    obj = ObjectMetadata(title=_title(name), identifier=_identifier(name),
                         licence="https://rightsstatements.org/vocab/InC/1.0/")
    head = (
        "# heritage-publisher project file (TOML). Written by `publisher init`; edit, then run\n"
        "#   publisher build publisher.toml -o out\n#\n"
        + "".join(f"# {line}\n" for line in stats)
        + "\n# Units of the scan's coordinates: m, cm, mm, in, ft or unknown.\n"
        + _wrapped(f"({why_units}.)")
        + f"units = {_toml(units)}\n"
        + up_line
        + _section("object", obj, doc=f"{ObjectMetadata.__doc__}\nThe licence is the most restrictive "
                   "statement, In Copyright, until you state the real one.")
        + _section("object.acquisition", AcquisitionMetadata())
        + "\n# The scan files, relative to this file.\n"
        f"[[inputs]]\npath = {_toml(rel.as_posix())}\n"
    )
    recon = ReconstructionSettings()
    body = _section("reconstruct", recon, {"depth": depth, "threads": os.cpu_count() or 1})
    if not cloud:
        body = "\n# The input is a mesh: reconstruction is skipped unless points_from_mesh = true." + body
    body += _section("lods", LodSettings(), skip=("levels",))
    level_options = "".join(_wrapped(f"{key}: {info.description}", "  ")
                            for key, info in LodLevel.model_fields.items())
    body += ("\n" + _comment(LodSettings.model_fields["levels"].description) + "# Options of a level:\n"
             + level_options + levels)
    body += _section("texture", TextureSettings()).lstrip("\n")
    body += _section("html", HtmlSettings())
    body += _section("pdf", PdfSettings())
    body += _section("outputs", OutputSettings())
    body += _section("budget", BudgetSettings())
    body += _section("limits", LimitsSettings())
    body += _section("records", RecordsSettings())
    body += _section("paradata", ParadataSettings())
    body += _section("drawings", DrawingSettings())
    body += _section("report", ReportSettings())
    body += _section("style", StyleSettings())
    body += _section("segmentation", SegmentationSettings())
    body += _section("segmentation.auto", SegmentationSettings().auto)
    body += _segments_example(facts, up_axis)
    body += _views_example()
    body += _annotations_example(facts, up_axis)
    body += _drawings_example(facts, up_axis)
    body += _tours_example()
    return head + body
