"""The build, readable as one function: :func:`build`. Stages make frozen values; builders make files.

Stages (each a function from frozen values to new frozen values):

    preflight (chapters, tours, templates, style) -> ingest -> plan (time and memory; stops when the
    memory limit would be passed) -> reconstruct (point clouds) -> segment
    -> annotate -> lods -> texture -> deviation -> figures (stills of the chapters' view figures) -> (budget)

Builders (each returns a :class:`~publisher.builders.built.Built`: its files and the facts it decided;
later builders read earlier builders' facts, never re-derive them):

    ========  ==========================  ==================================================  ===================
    builder   module                      files                                               reads the facts of
    ========  ==========================  ==================================================  ===================
    levels    publisher.builders.levels   lods/<level>.ply, .glb, .png, full.jpg (none when   -
                                          the licence withholds them)
    html      publisher.builders.html     html/, <id>.html, <id>-email.zip                    levels (rights)
    drawings  publisher.builders.drawings drawings/<id>.svg, .dxf, .png; report/sections.json, -
                                          report/elevations.json
    pdf       publisher.builders.pdf      <id>.pdf                                            levels (rights),
                                                                                              drawings
    reports   publisher.builders.reports  report/deviation.*, reconstruction.json, sizes.*,   levels, html, pdf
                                          annotations.json, annotations.csv
    records   publisher.records           records/dc.xml, edm.xml, iiif/manifest.json,        levels (rights), html
                                          voyager/scene.svx.json and its model, preview.jpg,
                                          paradata.json
    manifest  publisher.manifest          manifest.json                                       every builder above
    bag       publisher.bag               data/..., bagit.txt, bag-info.txt, *manifest-*.txt  -
    ========  ==========================  ==================================================  ===================

With ``[budget] email`` the budget stage measures candidate pages with the html builder and hands the
chosen one on; the html builder does not run again.

Only :func:`publisher.output.write_outputs` touches the output folder, once, at the end.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from . import bag as bag_builder
from . import manifest as manifest_builder
from . import records as records_builder
from .annotation_records import annotation_records
from .budget import fit_budget
from .builders import levels as levels_builder
from .builders import reports as reports_builder
from .builders.built import Built
from .chapters import chapter_figures
from .config import Project, TextureSettings
from .errors import PublisherWarning, StageError
from .ingest import read_scan
from .ingest.fuse import fuse_scans
from .manifest import build_time
from .model import Lod, Mesh, Scan
from .orientation import resolve_up_axis
from .output import write_outputs
from .plan import check_plan, check_reading, machine_memory, plan_build
from .preflight import preflight
from .progress import Display, StageTiming
from .publication import Publication
from .render import up_vector
from .report import DeviationRow, deviation_rows
from .sections import section_of
from .segmentation.assign import segment_model
from .software import stage_software
from .stages.annotate import resolve_annotations
from .stages.figures import render_figures
from .stages.lods import make_lods
from .stages.qa import measure_lods
from .stages.reconstruct import CloudIndex, ReconstructionReport, index_cloud, reconstruct
from .views import project_views

__all__ = ["BuildResult", "Surface", "build", "prepare_surface", "surface_of", "colour_source", "texture_lods"]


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


@dataclass(frozen=True)
class Surface:
    """The project's inputs read and made a surface: ``project`` with its up axis resolved (``"auto"``
    replaced by the estimate), ``scan`` as read (fused), ``full`` the
    full-resolution surface, ``cloud`` the points it was reconstructed from (None for meshes) and
    ``reconstruction`` what the reconstruction did (None for meshes)."""

    project: Project
    scan: Scan
    full: Mesh
    cloud: Mesh | None
    reconstruction: ReconstructionReport | None


def cloud_of(scan: Scan, project: Project) -> Mesh | None:
    """The points to reconstruct: the scan's, when it is a point cloud or ``points_from_mesh`` is set;
    else None (the scan's mesh is the surface)."""
    if scan.mesh.is_point_cloud or project.reconstruct.points_from_mesh:
        return Mesh(vertices=scan.mesh.vertices, colors=scan.mesh.colors, normals=scan.mesh.normals,
                    vertex_scalars=scan.mesh.vertex_scalars)
    return None


def surface_of(scan: Scan, project: Project, index: CloudIndex | None = None, scheduler: str | None = None,
               progress=None) -> tuple[Mesh, Mesh | None, ReconstructionReport | None]:
    """The full-resolution surface: the input mesh itself, or the reconstruction of a point cloud (its
    tiles on the Dask cluster at ``scheduler`` when given).

    index : the cloud's spatial index, when the plan has made it; progress : a step per tile done
    Returns (surface, the cloud it was reconstructed from or None, the reconstruction report or None).
    """
    cloud = cloud_of(scan, project)
    if cloud is not None:
        surface, report = reconstruct(cloud, project.reconstruct, index, scheduler=scheduler, progress=progress)
        return surface, cloud, report
    return scan.mesh, None, None


def plan_surface(scan: Scan, project: Project, display: Display) -> CloudIndex | None:
    """The plan of the build (:mod:`publisher.plan`), shown on the display; a one-line
    :class:`~publisher.errors.ConfigError` naming what would fit when it needs more memory than
    ``[limits] memory`` allows. Returns the cloud's spatial index for the reconstruction (None for a mesh)."""
    cloud = cloud_of(scan, project)
    index = None if cloud is None else index_cloud(cloud, project.reconstruct)
    limit = project.limits.memory_bytes(machine_memory())
    plan, smaller = plan_build(scan.mesh, project.reconstruct, limit, index, threads=project.reconstruct.threads)
    display.note(f"plan: {plan.summary()}", {"plan": plan.to_json()})
    check_plan(plan, smaller)
    return index


def prepare_surface(project: Project, project_file: Path | None, display: Display,
                    scheduler: str | None = None) -> Surface:
    """The stages ``publisher build`` and ``publisher segment`` share: ingest (each file's faces
    labelled by its segment when segments have inputs), the plan, reconstruct (tiles on ``scheduler``,
    a Dask address, when given), and the up axis resolved."""
    check_reading(project.input_paths(), project.limits.memory_bytes(machine_memory()))  # before reading
    with display.stage("ingest"):
        per_segment = bool(project.segments) and project.segments[0].input is not None
        scan = fuse_scans([read_scan(path) for path in project.input_paths()], project_file=project_file,
                          label_inputs=per_segment)
    with display.stage("plan"):
        index = plan_surface(scan, project, display)
    with display.stage("reconstruct", total=index.tiles if index is not None and index.tiles else None) as step:
        full, cloud, report = surface_of(scan, project, index, scheduler, progress=step)
    project = resolve_up_axis(project, full, scan)  # "auto" -> the estimated axis, for every later stage
    return Surface(project, scan, full, cloud, report)


def colour_source(scan: Scan, full: Mesh) -> Mesh | None:
    """The full-resolution colour to bake textures from: the input's own (the cloud's points, the
    original mesh's vertex colour or texture), else the full surface's; None when there is no colour."""
    for mesh in (scan.mesh, full):
        if mesh.colors is not None or mesh.texture is not None:
            return mesh
    return None


def texture_lods(lods: list[Lod], source: Mesh, settings: TextureSettings, progress=None) -> list[Lod]:
    """Each reduced level up to ``settings.max_faces`` faces gets a UV atlas and a texture baked from
    ``source`` (the full-resolution colour), sized to the level (:func:`.stages.texture.texture_size`)
    and never larger than the texture of the level before it. The full level keeps the input's own
    colour or texture; larger levels, levels whose vertices hold ``settings.vertex_colour_share`` of the
    source's colour values, and levels whose atlas fits no allowed size keep per-vertex colour (with a
    warning for the latter)."""
    from scipy.spatial import cKDTree

    from .stages.texture import colour_samples, keeps_vertex_colour, texture_mesh, texture_size

    samples = colour_samples(source)
    index = None  # a point cloud's k-d tree, built for the first level baked from it
    band = (settings.min_texels_per_face, settings.max_texels_per_face)
    largest = settings.size
    out = []
    for lod in lods:  # largest first
        if lod.mesh.texture is not None:
            largest = min(largest, max(lod.mesh.texture.size))
        if (lod.method != "original" and lod.mesh.n_faces <= settings.max_faces
                and not (lod.mesh.colors is not None
                         and keeps_vertex_colour(lod.mesh.n_vertices, samples, settings.vertex_colour_share))):
            size = texture_size(lod.mesh.n_faces, samples, texels_per_sample=settings.texels_per_sample,
                                texels_per_face=band, smallest=min(settings.min_size, largest), largest=largest)
            if index is None and source.is_point_cloud:
                index = cKDTree(source.vertices, copy_data=False)
            while True:  # an atlas of many charts may need more room than the rule gives
                try:
                    mesh = texture_mesh(lod.mesh, source, size=size, padding=settings.padding,
                                        max_chart_area_fraction=settings.max_chart_area_fraction, index=index)
                except StageError as exc:
                    if size < largest:
                        size *= 2
                        continue
                    warnings.warn(f"level {lod.name}: kept per-vertex colour: {exc.message}", PublisherWarning,
                                  stacklevel=2)
                else:
                    lod = Lod(lod.name, mesh, lod.method, {**lod.parameters, "texture_size": size},
                              lod.deviation)
                    largest = size
                break
        out.append(lod)
        if progress is not None:
            progress()
    return out




def build(project: Project, out: Path, display: Display | None = None, project_path: str = "",
          scheduler: str | None = None) -> BuildResult:
    """Run every stage on ``project``, then every builder, and write the deliverable folder ``out``;
    ``scheduler``: a Dask distributed address that reconstructs the tiles (``publisher build --scheduler``)."""
    display = display or Display()
    project_file = Path(project_path) if project_path else None
    chapters, tours = preflight(project)  # first: a mistake in the project's other files, at once

    # -- stages ------------------------------------------------------------------------------------
    surface = prepare_surface(project, project_file, display, scheduler)
    project, scan = surface.project, surface.scan
    with display.stage("segment"):
        full, segments = segment_model(surface.full, project, scan.origin, surface.cloud, project_file)
    views = project_views(full, project.views, project.up_axis, scan.origin)
    sections = tuple(section_of(spec, scan.origin, up_vector(project.up_axis)) for spec in project.sections)
    with display.stage("annotate"):
        annotations = resolve_annotations(project, full, segments, scan.origin, views)
    with display.stage("lods", total=len(project.lods.levels)) as step:
        lods = make_lods(full, project.lods, progress=step, exact_borders=project.segmentation.borders == "exact")
    source = colour_source(scan, full)
    if project.texture.enabled and source is not None:
        with display.stage("texture", total=len(lods)) as step:
            lods = texture_lods(lods, source, project.texture, progress=step)
    with display.stage("deviation", total=len(lods) - 1) as step:
        lods = measure_lods(lods, progress=step)

    # -- builders ----------------------------------------------------------------------------------
    built: list[Built] = []
    with display.stage("levels"):
        levels = levels_builder.build(lods, scan.origin, segments, project)
        built.append(levels)
    if levels.facts.withheld:
        warnings.warn(f"lods/ is left out of the deliverable: {levels.facts.withheld}", PublisherWarning,
                      stacklevel=2)
    publication = Publication(
        project=project, origin=scan.origin, segments=segments, views=views, annotations=annotations, sections=sections,
        lods=tuple(lods), deviation=tuple(deviation_rows(lods, levels.facts.ply_sizes)),
        reconstruction=surface.reconstruction,
        software=stage_software(baked=any(lod.mesh.texture is not None and lod.mesh.texture is not scan.mesh.texture
                                          for lod in lods)),
        level_files=levels.facts, chapters=chapters, tours=tours)
    if chapter_figures(chapters):
        with display.stage("figures", total=len({f.view for f in chapter_figures(chapters) if f.view})) as step:
            publication = replace(publication, stills=render_figures(publication, progress=step))
    budget, html = None, None
    if project.budget.email is not None:
        with display.stage("budget"):  # measures every candidate page with the html builder
            publication, budget, html = fit_budget(publication, project.budget.email)
    if project.html.enabled:
        from .builders import html as html_builder  # imported when used: jinja2, meshopt

        with display.stage("html"):
            html = html or html_builder.build(publication)  # the budget's page is not built again
            built.append(html)
    drawings = None
    if sections or project.elevations or project.drawings.default_elevations:
        from .builders import drawings as drawings_builder  # imported when used: ezdxf

        with display.stage("drawings"):
            drawings = drawings_builder.build(publication)
            built.append(drawings)
    r = surface.reconstruction
    choices = {"budget": None if budget is None else asdict(budget),
               "lods_withheld": None if levels.facts.withheld is None else str(levels.facts.withheld),
               "poisson_sample": None if r is None else {"points": r.poisson_points, "of": r.points,
                                                         "reason": r.poisson_sample}}
    pdf = None
    if project.pdf.enabled:
        from .builders import pdf as pdf_builder  # imported when used: u3d and numba

        with display.stage("pdf"):  # a PDF/A-4e file carries the manifest of what was built before it
            before = pdf_builder.ManifestSources(project_file, tuple(scan.sources), tuple(built), dict(choices))
            pdf = pdf_builder.build(publication, drawings, before)
            built.append(pdf)
    if project.outputs.report:
        with display.stage("reports"):
            built.append(reports_builder.build(publication, levels.facts, html and html.facts,
                                               pdf and pdf.facts))
    records = None
    if project.records.enabled or project.paradata.enabled:
        with display.stage("records"):
            records = records_builder.build(publication, html.facts.levels if html is not None else (), levels.files)
            built.append(records)
    with display.stage("manifest"):
        if records is not None and project.records.enabled:
            choices["records"] = {"level": records.facts.level, "rights": records.facts.rights,
                                  "left_out": {name: why for name, why in records.facts.left_out}}
        packaging = bag_builder.software() if project.outputs.bag else {}
        # publication.project: the settings in effect, the budget's choice included
        built.append(manifest_builder.build(publication.project, project_file, scan.sources, built,
                                            {**publication.software, **packaging}, choices,
                                            annotation_records(publication.annotations, scan.origin)))
    files = {name: data for b in built for name, data in b.files.items()}
    if project.outputs.bag:
        with display.stage("bag"):
            files = dict(bag_builder.build(files, project.object, build_time()).files)
    with display.stage("write"):
        written = write_outputs(out, files)
    return BuildResult(
        project=project_path, output=str(out), input_format=scan.format,
        input_points=scan.mesh.n_vertices, input_faces=scan.mesh.n_faces,
        origin=[float(v) for v in scan.origin],
        reconstruction=None if surface.reconstruction is None else asdict(surface.reconstruction),
        levels=list(publication.deviation), files=[str(p.relative_to(out)) for p in written],
        timings=list(display.timings), budget=None if budget is None else asdict(budget),
        lods_withheld=choices["lods_withheld"], bag=project.outputs.bag)
