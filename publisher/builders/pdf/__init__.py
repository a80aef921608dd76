"""The 3D PDF report, ``<id>.pdf``: one document model, two engines (media9 via TeX, or reportlab + pikepdf).

    built = build(publication)              # Built: {"<id>.pdf": bytes}, PdfFacts (level, engine, U3D sizes)

Steps: choose and encode the level with the annotations' markers (:mod:`.model3d`, :mod:`.markers`),
the views (:mod:`.views3d`, cameras from :mod:`.camera`; the tours' steps that show their own segments
get their own), the poster with the annotations' numbers (:mod:`.poster`), the document with the
office's chapters, figures and tours in the order of ``[report] parts`` and the house style of
``[style]`` (:mod:`.document`, :mod:`.house`; the processing-and-evidence page read off the paradata
document, :mod:`.paradata_page`), lay it out
with the engine (:mod:`.latex` with :mod:`.latex_chapters` and :mod:`.babel`, or :mod:`.native` with
:mod:`.native_chapters` and :mod:`.images`), then the views' titles and node states (latex), the links
to 3D views, the languages, metadata and permissions (:mod:`.finish`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ...config import PdfSettings
from ...errors import StageError
from ...publication import Publication
from ...software import program_version, versions
from ..built import Built
from .document import Document, make_document
from .finish import finish_pdf
from .house import check_native_fonts
from .model3d import Model3D, build_model3d, choose_lod
from .pdfa import PROFILE, ManifestSources, associated_files
from .poster import POSTER_LEGEND, poster_image, poster_jpeg
from .views3d import TourStepView, document_views, tour_view_name

__all__ = ["NAME", "MAKES", "build", "build_pdf", "prepare_document", "choose_engine", "pdf_software", "PdfResult",
           "PdfFacts", "U3DSize", "check_style", "ManifestSources"]

NAME = "pdf"
MAKES = ("<id>.pdf",)


@dataclass(frozen=True)
class U3DSize:
    """One level's U3D stream as the PDF embeds it: raw bytes and zlib level 6 (Flate) bytes."""

    level: str
    raw: int
    flate: int


@dataclass(frozen=True)
class PdfFacts:
    """level : the level embedded; engine : "latex" or "native", program : the TeX program that ran (or
    None); pdf : the file's bytes; u3d : the U3D sizes of every surface level (all of them when the
    report is on, else only the embedded one)."""

    level: str
    engine: str
    program: str | None
    pdf: int
    u3d: tuple[U3DSize, ...]


@dataclass(frozen=True)
class PdfResult:
    """data : the PDF; engine : "latex" or "native"; program : the TeX program, or None; document."""

    data: bytes
    engine: str
    program: str | None
    document: Document


def choose_engine(settings: PdfSettings) -> tuple[str, str | None]:
    """("latex", program) or ("native", None) for ``settings.engine``; StageError when "latex" is asked
    for and no TeX program with media9 is installed."""
    from .latex import tex_program

    if settings.engine == "native":
        return "native", None
    program = tex_program(settings.tex_engine)
    if program is None:
        if settings.engine == "latex":
            wanted = "TeX program" if settings.tex_engine == "auto" else settings.tex_engine
            raise StageError(f"pdf.engine is \"latex\" but no {wanted}"
                             " with media9 is installed (kpsewhich media9.sty); use engine = \"native\" or \"auto\"",
                             where="pdf.engine")
        return "native", None
    return "latex", program


def check_style(project) -> None:
    """What ``[style]`` asks of the engine that will run, checked before any stage: the office's
    report.tex (latex; a ConfigError naming its file and line) or TrueType fonts only (native)."""
    chosen, _ = choose_engine(project.pdf)
    if chosen == "latex":
        if project.style.templates:
            from .latex import check_report_template

            check_report_template(project)
    else:
        check_native_fonts(project)


def pdf_software(engine: str, program: str | None) -> dict[str, str]:
    """What shapes the PDF besides the stages: the libraries of ``engine``, the engine and the TeX program."""
    out = versions(("pillow", "pikepdf", "jinja2") if engine == "latex" else ("pillow", "pikepdf", "reportlab"))
    out["pdf engine"] = engine if program is None else f"{engine} ({program})"
    if program:
        out["tex"] = program_version(program) or program
    return out


def every_level_u3d(publication: Publication, settings: PdfSettings) -> dict[str, Model3D]:
    """Level name -> its U3D model, for every surface level that encodes (for the sizes table)."""
    out = {}
    for lod in publication.lods:
        if lod.mesh.is_point_cloud:
            continue
        try:
            out[lod.name] = build_model3d(lod, publication.segments, settings, publication.annotations)
        except StageError:
            continue
    return out


def tour_step_views(publication: Publication) -> tuple[TourStepView, ...]:
    """The 3D views of the tours' steps that show their own segments: the step's view (camera,
    projection, render mode) with those segments solid and every other one hidden."""
    out = []
    for tour in publication.tours:
        for n, step in enumerate(tour.steps, 1):
            if step.visible is not None:
                view = dataclasses.replace(publication.view(step.view), visible=tuple(step.visible), ghosted=())
                out.append(TourStepView(tour_view_name(tour.id, n), f"{tour.title}: {n}", view))
    return tuple(out)


def prepare_document(publication: Publication, software: dict[str, str] | None = None,
                     encoded: dict[str, Model3D] | None = None, drawings: Built | None = None) -> Document:
    """The document model shared by both engines: level encoded (taken from ``encoded`` when there),
    views, poster, text; ``software`` for the provenance page (default: the publication's)."""
    settings = publication.project.pdf
    if not publication.views:
        raise StageError("the publication has no views", where="pdf")
    notes = publication.annotations
    model = choose_lod(publication.lods, publication.segments, settings, encoded, notes)
    try:
        views = document_views(model, publication.views, settings.ghost_opacity, notes, publication.sections,
                               tour_step_views(publication))
    except ValueError as exc:
        raise StageError(str(exc), where="tours") from None
    image = poster_image(model.lod.mesh, publication.views[0], settings.poster_size, settings.background, notes)
    return make_document(publication, model, views, poster_jpeg(image), tuple(settings.poster_size),
                         software=software, poster_legend=POSTER_LEGEND if notes else "", drawings=drawings)


def build_pdf(publication: Publication, engine: str | None = None,
              encoded: dict[str, Model3D] | None = None, drawings: Built | None = None,
              before: ManifestSources | None = None) -> PdfResult:
    """The finished PDF; ``engine`` ("latex", "native" or "auto") overrides the project's setting;
    ``encoded`` levels already encoded with the project's settings are not encoded again; ``drawings``
    the drawings builder's Built (its sections and elevations get pages); ``before``: what the
    pipeline built so far, for the manifest a PDF/A-4e file carries."""
    settings = publication.project.pdf
    if engine is not None:
        settings = settings.model_copy(update={"engine": engine})
    chosen, program = choose_engine(settings)
    if chosen == "native":
        check_native_fonts(publication.project)
    software = {**publication.software, **pdf_software(chosen, program)}
    doc = prepare_document(publication, software, encoded, drawings)
    attachments = (associated_files(publication, doc, pdf_software(chosen, program), before)
                   if settings.profile == PROFILE else ())
    if chosen == "latex":
        from .latex import LINK_PLACEHOLDER, build_latex

        raw, links = build_latex(doc, program, settings.tex_timeout)
        data = finish_pdf(raw, doc, settings, links, LINK_PLACEHOLDER, attachments)
    else:
        from .native import build_native

        data = finish_pdf(build_native(doc), doc, settings, attachments=attachments)
    return PdfResult(data, chosen, program, doc)


def build(publication: Publication, drawings: Built | None = None,
          before: ManifestSources | None = None) -> Built[PdfFacts]:
    """The pipeline's builder: ``<id>.pdf`` and what it carries. With ``outputs.report`` every level is
    encoded (once) so the sizes table has every level's U3D; the embedded one is taken from those.
    ``drawings`` (the drawings builder's Built) gives the sections and elevations their pages; ``before``
    what the pipeline built so far (the manifest inside a PDF/A-4e file)."""
    settings = publication.project.pdf
    encoded = every_level_u3d(publication, settings) if publication.project.outputs.report else {}
    result = build_pdf(publication, encoded=encoded, drawings=drawings, before=before)
    model = result.document.model
    sizes = encoded or {model.lod.name: model}
    u3d = tuple(U3DSize(name, len(m.data), m.flate_size) for name, m in sizes.items())
    facts = PdfFacts(model.lod.name, result.engine, result.program, len(result.data), u3d)
    return Built(NAME, {f"{publication.identifier}.pdf": result.data}, facts,
                 pdf_software(result.engine, result.program))
