"""The build, readable as one function: :func:`build`.

ingest -> reconstruct (point clouds) -> levels of detail -> texture -> deviation -> files -> budget
-> pdf, html -> sizes table, manifest -> (bag) -> write. Each stage is a function from frozen values to
new frozen values; only :func:`publisher.output.write_outputs` touches the output folder, once, at the end.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

from . import __version__
from .archival_glb import encode_archival_glb
from .bag import bag_files
from .budget import fit_budget
from .config import Project, TextureSettings
from .errors import PublisherWarning, StageError
from .ingest import read_scan, write_ply
from .ingest.fuse import fuse_scans
from .manifest import MANIFEST, build_time, make_manifest
from .model import Lod, Mesh, Scan, Segment
from .orientation import resolve_up_axis
from .output import write_outputs
from .progress import Display, StageTiming
from .publication import Publication
from .segmentation.assign import segment_model
from .views import standard_views
from .report import (DeviationRow, deviation_csv, deviation_json, deviation_markdown, deviation_rows)
from .sizes import sizes_files
from .stages.lods import make_lods
from .stages.qa import measure_lods
from .stages.reconstruct import ReconstructionReport, reconstruct

__all__ = ["BuildResult", "build", "surface_of", "colour_source", "texture_lods", "texture_files", "lod_files", "encode_png",
           "delivered_meshes", "meshes_withheld"]


@dataclass(frozen=True)
class BuildResult:
    """What a build did: the command's result object (``--json`` prints it)."""

    project: str
    output: str
    input_format: str
    input_points: int
    input_faces: int
    origin: list[float]
    reconstruction: dict | None
    levels: list[DeviationRow]
    files: list[str]
    timings: list[StageTiming] = field(default_factory=list)
    budget: dict | None = None
    """What the e-mail budget chose (levels, texture size, zip bytes, reason), or None."""
    lods_withheld: str | None = None
    """Why lods/ was left out (the licence), or None when it was written."""
    bag: bool = False

    def to_json(self) -> dict:
        return asdict(self)


def surface_of(scan: Scan, project: Project) -> tuple[Mesh, Mesh | None, ReconstructionReport | None]:
    """The full-resolution surface: the input mesh itself, or the reconstruction of a point cloud.

    Returns (surface, the cloud it was reconstructed from or None, the reconstruction report or None).
    """
    settings = project.reconstruct
    if scan.mesh.is_point_cloud or settings.points_from_mesh:
        cloud = Mesh(vertices=scan.mesh.vertices, colors=scan.mesh.colors, normals=scan.mesh.normals,
                     vertex_scalars=scan.mesh.vertex_scalars)
        surface, report = reconstruct(cloud, settings)
        return surface, cloud, report
    return scan.mesh, None, None


def colour_source(scan: Scan, full: Mesh) -> Mesh | None:
    """The full-resolution colour to bake textures from: the input's own (the cloud's points, the
    original mesh's vertex colour or texture), else the full surface's; None when there is no colour."""
    for mesh in (scan.mesh, full):
        if mesh.colors is not None or mesh.texture is not None:
            return mesh
    return None


def texture_lods(lods: list[Lod], source: Mesh, settings: TextureSettings, progress=None) -> list[Lod]:
    """Each reduced level up to ``settings.max_faces`` faces gets a UV atlas and a texture baked from
    ``source`` (the full-resolution colour). The full level keeps the input's own colour or texture;
    larger levels, and levels whose atlas does not fit the texture size, keep per-vertex colour (with
    a warning for the latter)."""
    from .stages.texture import texture_mesh

    out = []
    for lod in lods:
        if lod.method != "original" and lod.mesh.n_faces <= settings.max_faces:
            try:
                mesh = texture_mesh(lod.mesh, source, size=settings.size, padding=settings.padding,
                                    max_chart_area_fraction=settings.max_chart_area_fraction)
            except StageError as exc:
                warnings.warn(f"level {lod.name}: kept per-vertex colour: {exc.message}", PublisherWarning,
                              stacklevel=2)
            else:
                lod = Lod(lod.name, mesh, lod.method, {**lod.parameters, "texture_size": settings.size},
                          lod.deviation)
        out.append(lod)
        if progress is not None:
            progress()
    return out


def texture_files(lods: list[Lod]) -> dict[str, tuple[str, bytes, str]]:
    """Level name -> (file name under lods/, bytes, mime) of its texture, for the textured levels.

    A texture read from a file and never changed (the levels of a textured mesh share it) is written
    once, as its own bytes, named after the first level using it (``full.jpg``): re-encoding a JPEG
    as PNG made a 2 MB photograph 13 MB, once per level. A baked texture is a PNG per level
    (encoded in threads: zlib releases the GIL)."""
    from concurrent.futures import ThreadPoolExecutor

    out: dict[str, tuple[str, bytes, str]] = {}
    passed: dict[int, tuple[str, bytes, str]] = {}  # id(texture) -> its file
    baked = []
    for lod in lods:
        texture = lod.mesh.texture
        if texture is None:
            continue
        if texture.encoded is not None and texture.mime in ("image/jpeg", "image/png"):
            if id(texture) not in passed:
                suffix = ".jpg" if texture.mime == "image/jpeg" else ".png"
                passed[id(texture)] = (f"{lod.name}{suffix}", texture.encoded, texture.mime)
            out[lod.name] = passed[id(texture)]
        else:
            baked.append(lod)
    with ThreadPoolExecutor(max_workers=2) as pool:
        pngs = pool.map(lambda lod: encode_png(lod.mesh.texture.image), baked)
        for lod, png in zip(baked, pngs):
            out[lod.name] = (f"{lod.name}.png", png, "image/png")
    return out


def lod_files(lods: list[Lod], scan: Scan, segments: tuple[Segment, ...] = (), glb: bool = False) -> dict[str, bytes]:
    """``lods/<name>.ply`` for every level (binary PLY; absolute coordinates when georeferenced), the
    textures they name (see :func:`texture_files`) and, with ``glb``, ``lods/<name>.glb`` (glTF binary,
    one node per segment, texture embedded) for every level with faces."""
    textures = texture_files(lods)
    files: dict[str, bytes] = {}
    for lod in lods:
        texture = textures.get(lod.name)
        if texture:
            files[f"lods/{texture[0]}"] = texture[1]
        files[f"lods/{lod.name}.ply"] = write_ply(lod.mesh, origin=scan.origin,
                                                  texture_file=texture[0] if texture else None)
        if glb and segments and not lod.mesh.is_point_cloud:
            files[f"lods/{lod.name}.glb"] = encode_archival_glb(lod, segments, scan.origin,
                                                                texture[1:] if texture else None)
    return files


_WITHHELD_PREFIXES = ("https://rightsstatements.org/vocab/InC", "http://rightsstatements.org/vocab/InC",
                      "LicenseRef-", "NOASSERTION")


def meshes_withheld(project: Project) -> str | None:
    """Why the level meshes must not be handed on (outputs.redistribution, or with "auto" the
    licence: an In Copyright statement, a LicenseRef- or NOASSERTION), or None when they may be."""
    setting, licence = project.outputs.redistribution, project.object.licence
    if setting == "forbidden":
        return "outputs.redistribution is \"forbidden\""
    if setting == "auto" and licence.startswith(_WITHHELD_PREFIXES):
        return (f"the licence {licence} does not allow redistribution (set outputs.redistribution = "
                "\"allowed\" if the rights holder agrees)")
    return None


def delivered_meshes(meshes: dict[str, bytes], project: Project) -> dict[str, bytes]:
    """The level files the deliverable carries: the formats of ``outputs.lod_meshes`` (a PLY's PNG
    goes with it), none when :func:`meshes_withheld`."""
    if meshes_withheld(project):
        return {}
    formats = set(project.outputs.lod_meshes)
    keep = {"ply": (".ply", ".png", ".jpg"), "glb": (".glb",)}
    suffixes = tuple(s for f in formats for s in keep[f])
    return {name: data for name, data in meshes.items() if name.endswith(suffixes)}


def encode_png(image) -> bytes:
    """PNG bytes of an (h, w, 3|4) uint8 image (deterministic: no timestamps; zlib level 3 is half
    the time of level 6 for 15 % more bytes on baked scan textures)."""
    import io

    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(image).save(buffer, format="PNG", optimize=False, compress_level=3)
    return buffer.getvalue()


def report_files(publication: Publication) -> dict[str, bytes]:
    """``report/``: the deviation table as JSON, CSV and Markdown; the reconstruction facts."""
    project, rows = publication.project, list(publication.deviation)
    diagonal = publication.lods[0].mesh.diagonal()
    files = {"report/deviation.json": deviation_json(rows, project.units, diagonal),
             "report/deviation.csv": deviation_csv(rows),
             "report/deviation.md": deviation_markdown(rows, project.units, project.object.title)}
    if publication.reconstruction is not None:
        files["report/reconstruction.json"] = (json.dumps(publication.reconstruction, indent=2) + "\n").encode()
    return files


def deliverable_builders(project: Project) -> list[tuple[str, Callable[[Publication], dict[str, bytes]]]]:
    """The enabled deliverable builders, in the order they run (each Publication -> files)."""
    builders: list[tuple[str, Callable[[Publication], dict[str, bytes]]]] = []
    if project.html.enabled:
        from .builders.html import build_html

        builders.append(("html", build_html))
    if project.pdf.enabled:
        from .builders.pdf import pdf_builder

        builders.append(("pdf", pdf_builder))
    return builders


def software_versions() -> dict[str, str]:
    """Versions of this package and of the libraries that shape the outputs."""
    from importlib.metadata import PackageNotFoundError, version

    out = {"heritage-publisher": __version__}
    for name in ("pymeshlab", "numpy", "xatlas"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            pass
    return out


def build(project: Project, out: Path, display: Display | None = None, project_path: str = "") -> BuildResult:
    """Run every stage on ``project`` and write the deliverable folder ``out``."""
    display = display or Display()
    inputs = project.input_paths()
    project_file = Path(project_path) if project_path else None
    with display.stage("ingest"):
        per_segment = bool(project.segments) and project.segments[0].input is not None
        scan = fuse_scans([read_scan(path) for path in inputs], project_file=project_file, label_inputs=per_segment)
    with display.stage("reconstruct"):
        full, cloud, recon = surface_of(scan, project)
        project = resolve_up_axis(project, full, scan)   # "auto" -> the estimated axis, for every later stage
    with display.stage("segment"):
        full, segments = segment_model(full, project, scan.origin, cloud, project_file)
    with display.stage("lods", total=len(project.lods.levels)) as step:
        lods = make_lods(full, project.lods, progress=step,
                         exact_borders=project.segmentation.borders == "exact")
    source = colour_source(scan, full)
    if project.texture.enabled and source is not None:
        with display.stage("texture", total=len(lods)) as step:
            lods = texture_lods(lods, source, project.texture, progress=step)
    with display.stage("deviation", total=len(lods) - 1) as step:
        lods = measure_lods(lods, progress=step)
    with display.stage("files"):
        meshes = lod_files(lods, scan, segments, glb="glb" in project.outputs.lod_meshes)
        ply_sizes = {lod.name: len(meshes[f"lods/{lod.name}.ply"]) for lod in lods}
        rows = deviation_rows(lods, ply_sizes)
        publication = Publication(
            project=project, origin=scan.origin, segments=segments,
            views=standard_views(full, project.up_axis), lods=tuple(lods), deviation=tuple(rows),
            reconstruction=None if recon is None else asdict(recon), software=software_versions())
        files = delivered_meshes(meshes, project)
        withheld = meshes_withheld(project)
        if withheld:
            warnings.warn(f"lods/ is left out of the deliverable: {withheld}", PublisherWarning, stacklevel=2)
        if project.outputs.report:
            files.update(report_files(publication))
    budget = None
    if project.budget.email is not None:
        with display.stage("budget"):
            publication, budget = fit_budget(publication, project.budget.email)
    for name, builder in deliverable_builders(project):
        with display.stage(name):
            files.update(builder(publication))
    with display.stage("manifest"):
        if project.outputs.report:
            files.update(sizes_files(publication, {**meshes, **files}, ply_sizes))
        choices = {"budget": None if budget is None else asdict(budget), "lods_withheld": withheld}
        files[MANIFEST] = make_manifest(publication.project, project_file, scan.sources, files, choices)
    if project.outputs.bag:
        with display.stage("bag"):
            files = bag_files(files, project.object, build_time())
    with display.stage("write"):
        written = write_outputs(out, files)
    return BuildResult(
        project=project_path, output=str(out), input_format=scan.format,
        input_points=scan.mesh.n_vertices, input_faces=scan.mesh.n_faces,
        origin=[float(v) for v in scan.origin], reconstruction=None if recon is None else asdict(recon),
        levels=rows, files=[str(p.relative_to(out)) for p in written], timings=list(display.timings),
        budget=None if budget is None else asdict(budget), lods_withheld=withheld, bag=project.outputs.bag)
