"""The document both engines lay out: every string, number and link of the report, decided once.

:func:`make_document` turns a :class:`~publisher.publication.Publication` into a :class:`Document`
of plain (unescaped) text, formatted numbers, links and the encoded model with its views and poster.
The engines only place it on pages: the latex engine through templates that escape every value,
the native engine with reportlab. Numbers are formatted here, never in a template.
"""

from __future__ import annotations

import io
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ...chapters import Chapter, chapter_figures
from ...config import REPORT_PARTS, PdfSettings
from ...errors import StageError
from ...headings import headings
from ...licences import licence_url
from ...model import AnnotationImage, Link
from ...object_facts import LICENCE, object_facts
from ...publication import Publication
from ...report import unit_name
from .house import PdfStyle, figure_area, pdf_style
from .model3d import Model3D
from .views3d import ALL_VIEW, SECTION_VIEW, ViewSpec, pdf_view_name, tour_view_name

if TYPE_CHECKING:
    from .paradata_page import ParadataPage

__all__ = ["Fact", "SegmentRow", "AnnotationRow", "ViewRow", "DrawingRow", "Table", "FigureImage", "TourStepRow",
           "TourRow", "Document", "make_document", "drawing_rows", "drawing_fit", "figure_images", "tour_rows",
           "annotation_anchor", "DRAWING_AREA_MM", "FIGURE_AREA_MM", "licence_url", "PAGE_TITLES", "VIEW_LINK",
           "FLOWS_ON"]

PAGE_TITLES = {key: headings("en")[key] for key in REPORT_PARTS}
"""The parts' English headings (a document's own, in its language, are :attr:`Document.labels`)."""

VIEW_LINK = "https://view.invalid/"
"""A link typeset to this address plus a 3D view's name is made a GoTo3DView to that view by
:func:`.finish.finish_pdf`, in both engines (after a GoTo to the model's page when it is elsewhere)."""

FLOWS_ON = frozenset({("model", "segments"), ("annotations", "views"), ("annotations", "tours"), ("views", "tours"),
                      ("deviation", "provenance")})
"""(part, next part) pairs that share a page when they come one after the other; every other part
starts on a new page."""


@dataclass(frozen=True)
class Fact:
    """A labelled value; ``url`` makes the value a link (http(s), mailto or doi only)."""

    label: str
    value: str
    url: str | None = None


@dataclass(frozen=True)
class SegmentRow:
    """A row of the segment table. only_view / ghost_view : names of its 3D views (None when the
    embedded level has no faces of it); colour : (r, g, b) 0-255; faces : faces in the PDF's level."""

    id: str
    name: str
    description: str
    material: str
    period: str
    colour: tuple[int, int, int]
    links: tuple[Link, ...]
    only_view: str | None
    ghost_view: str | None
    faces: int


@dataclass(frozen=True)
class AnnotationRow:
    """A row of the annotations table, numbered and coloured as the page and the 3D markers are.

    view : its 3D view's name (``note-<id>``); segment : the human name of its segment ("" if none);
    blocks : the text as :mod:`publisher.markup` paragraphs and lists of runs (escaped by each engine);
    colour : (r, g, b) 0-255 of its category"""

    number: int
    id: str
    view: str
    title: str
    category: str
    segment: str
    colour: tuple[int, int, int]
    blocks: tuple
    links: tuple[Link, ...]
    date: str
    author: str
    image: AnnotationImage | None

    @property
    def photo_lines(self) -> tuple[str, ...]:
        """What is printed under the photo: its alternative text (neither reportlab nor TeX can tag an
        image with one, so it is shown) and its credit."""
        if self.image is None:
            return ()
        lines = [f"Photo: {self.image.alt}"]
        if self.image.credit:
            lines.append(f"Credit: {self.image.credit}")
        return tuple(lines)

    @property
    def dated(self) -> str:
        """"date, author" as far as given."""
        return ", ".join(x for x in (self.date, self.author) if x)


@dataclass(frozen=True)
class ViewRow:
    """A row of the views table: view (its 3D view's name), title, how it shows the model."""

    view: str
    title: str
    shows: str


@dataclass(frozen=True, eq=False)
class DrawingRow:
    """A page of the "Sections and elevations" part: ``kind`` "section" (drawn from ``sheet`` and
    ``lines`` by :func:`publisher.builders.drawings.pdf_drawing.draw_section`) or "elevation" (the PNG
    ``image``); ``size_mm`` (w, h) its size on paper at its scale; ``view`` the section's 3D view;
    ``caption`` what the page says under it; ``slab`` a thick section's picture beyond the cut."""

    kind: str
    id: str
    title: str
    caption: str
    size_mm: tuple[float, float]
    view: str | None = None
    sheet: object = None
    lines: tuple = ()
    plane_text: str = ""
    image: bytes | None = None
    line_width: float = 0.35
    slab: object = None


@dataclass(frozen=True, eq=False)
class FigureImage:
    """The picture of a chapter's figure ``number``: ``data`` PNG or JPEG bytes (``kind`` "png" or
    "jpeg") of ``pixels`` (w, h), printed at ``size_mm`` (w, h), its own size reduced only to fit
    :data:`FIGURE_AREA_MM`; ``view`` the 3D view it opens (None for a photograph)."""

    number: int
    data: bytes
    kind: str
    pixels: tuple[int, int]
    size_mm: tuple[float, float]
    view: str | None = None


@dataclass(frozen=True)
class TourStepRow:
    """A step of a tour in the PDF: ``number`` from 1, ``view`` the 3D view it shows (its own when the
    step sets its segments), ``view_title``, ``blocks`` the caption (:mod:`publisher.markup` blocks)."""

    number: int
    view: str
    view_title: str
    blocks: tuple


@dataclass(frozen=True)
class TourRow:
    id: str
    title: str
    steps: tuple[TourStepRow, ...]


@dataclass(frozen=True)
class Table:
    """headers and rows of formatted strings; align : one of "l"/"r" per column."""

    headers: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    align: str
    note: str = ""


@dataclass(frozen=True)
class Document:
    """Everything on the pages and in the metadata. Text is plain Unicode, not yet escaped."""

    identifier: str
    title: str
    description: str
    institution: str
    creators: tuple[str, ...]
    date: str
    licence: str
    licence_url: str
    attribution: str
    title_facts: tuple[Fact, ...]
    model: Model3D
    poster: bytes
    poster_size: tuple[int, int]
    views: tuple[ViewSpec, ...]
    all_view: str
    segments: tuple[SegmentRow, ...]
    deviation: Table
    acquisition: tuple[Fact, ...]
    processing: tuple[Fact, ...]
    rights: tuple[str, ...]
    help: tuple[str, ...]
    help_steps: tuple[str, ...]
    html_location: str
    background: tuple[int, int, int]
    lighting: str
    keywords: tuple[str, ...]
    annotations: tuple[AnnotationRow, ...] = ()
    named_views: tuple[ViewRow, ...] = ()
    poster_legend: str = ""
    units: str = "unknown"
    """The scan's units ("m", "mm", ... or "unknown"), which the 3D annotation declares."""
    drawings: tuple[DrawingRow, ...] = ()
    object_title: str = ""
    chapters: tuple[Chapter, ...] = ()
    """The office's chapters (:mod:`publisher.chapters` blocks, plain text, escaped by each engine)."""
    figures: tuple[FigureImage, ...] = ()
    """The chapters' figures' pictures, in figure order."""
    tours: tuple[TourRow, ...] = ()
    parts: tuple[str, ...] = REPORT_PARTS
    """The parts written after the cover, in order ([report] parts)."""
    language: str = "en"
    """The document's language (BCP 47); a chapter may have its own."""
    labels: Mapping[str, str] = field(default_factory=lambda: headings("en"))
    """The generated headings and labels in the document's language (:func:`publisher.headings.headings`)."""
    cover_note: str = ""
    """What the cover says about the 3D model and where to read how to view it."""
    model_caption: str = ""
    """What the model's page says under the model."""
    style: PdfStyle = PdfStyle()
    """The office's house style ([style]): page size, accent, logo, running text, fonts."""
    paradata: ParadataPage | None = None
    """The "Processing and evidence" page (from the paradata document), or None when ``[paradata]`` is
    disabled or the part is left out."""

    @property
    def view_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.views)

    def figure(self, number: int) -> FigureImage:
        return self.figures[number - 1]

    def view_title(self, name: str) -> str:
        return next(v.title for v in self.views if v.name == name)

    def annotation_number(self, annotation_id: str) -> int:
        return next(r.number for r in self.annotations if r.id == annotation_id)

    @property
    def annotation_rows_shown(self) -> bool:
        """Whether the annotations table is written (links to an annotation then go to its row)."""
        return bool(self.annotations) and "annotations" in self.parts

    def written_parts(self) -> tuple[tuple[str, bool], ...]:
        """(part, starts a new page) of every part that has something to show, in order; "model"
        always. A part starts a new page unless it flows on after the one before (:data:`FLOWS_ON`)."""
        has = {"chapters": bool(self.chapters), "annotations": bool(self.annotations),
               "views": bool(self.named_views), "tours": bool(self.tours), "drawings": bool(self.drawings),
               "paradata": self.paradata is not None}
        shown = [p for p in self.parts if has.get(p, True)]
        return tuple((p, i == 0 or (shown[i - 1], p) not in FLOWS_ON) for i, p in enumerate(shown))

    @property
    def languages(self) -> tuple[str, ...]:
        """The document's language, then each other language a chapter is written in."""
        return tuple(dict.fromkeys((self.language, *(c.language for c in self.chapters if c.language))))


def annotation_anchor(number: int) -> str:
    """The name of the destination at an annotation's row in the annotations table."""
    return f"hp-note-{number}"


def _length(value: float, units: str) -> str:
    return f"{value:.3g} {unit_name(units)}"


def _bytes(n: int) -> str:
    for unit, size in (("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n} B"


def _deviation_table(publication: Publication, model: Model3D) -> Table:
    units = publication.project.units
    unit = f" ({unit_name(units)})"
    rows = []
    for r in publication.deviation:
        mark = " *" if r.name == model.lod.name else ""
        rows.append((r.name + mark, r.method, f"{r.faces:,}", f"{r.vertices:,}", _bytes(r.ply_bytes),
                     f"{r.mean:.3g}", f"{r.rms:.3g}", f"{r.max:.3g}", f"{100 * r.max_rel:.3g} %",
                     "yes" if r.textured else "no"))
    return Table(("Level", "Method", "Faces", "Vertices", "PLY", f"Mean{unit}", f"RMS{unit}", f"Max{unit}",
                  "Max / diagonal", "Texture"), tuple(rows), "llrrrrrrrl",
                 f"* the level embedded in this PDF. Distances from each level's surface to the full-resolution "
                 f"mesh (bounding-box diagonal {_length(publication.lods[0].mesh.diagonal(), units)}).")


def _processing(publication: Publication, model: Model3D, software: Mapping[str, str]) -> tuple[Fact, ...]:
    project, units = publication.project, publication.project.units
    facts = [Fact("Input files", ", ".join(path.name for path in project.input_paths()))]
    r = publication.reconstruction
    if r:
        facts.append(Fact("Reconstruction", f"screened Poisson at octree depth {r.depth} from {r.points:,} points "
                          f"(normals: {r.normals}); {r.poisson_faces:,} faces, {r.trimmed_faces:,} after "
                          f"trimming at {_length(r.trim_distance, units)}"))
        if r.poisson_sample:
            facts.append(Fact("Points given to Poisson", f"{r.poisson_sample}; the refinement, the trim and the "
                              "colour used every point"))
    levels = "; ".join(f"{lod.name}: {lod.method}, {lod.mesh.n_faces:,} faces" for lod in publication.lods)
    facts.append(Fact("Levels of detail", levels))
    lod = model.lod
    parts = f"{len(model.parts)} segment{'s' if len(model.parts) != 1 else ''}"
    subs = sum(len(p.models) for p in model.parts)
    if subs > len(model.parts):
        parts += f" in {subs} sub-models"
    if model.markers:
        n = len(model.markers)
        parts += f", {n} annotation marker{'s' if n != 1 else ''}"
    colour = ("texture (JPEG)" if model.textured else f"vertex colours, {model.colour_bits} bits per channel"
              if model.colour_bits else "none")
    grid = "float32" if model.step is None else f"snapped to {_length(model.step, units)}"
    coding = ("progressive mesh (base mesh and vertex splits)" if model.progressive == len(model.parts)
              else "base mesh" if not model.progressive else "progressive and base meshes")
    facts.append(Fact("Embedded model", f"level {lod.name}: {lod.mesh.n_faces:,} faces, {parts}; U3D (ECMA-363) "
                      f"{coding}, {_bytes(len(model.data))} ({_bytes(model.flate_size)} compressed); colour: {colour}; "
                      f"positions {grid}; normals {'stored' if model.normals else 'computed by the viewer'}"))
    if publication.origin.any():
        facts.append(Fact("Coordinate origin", "model coordinates are relative to ("
                          + ", ".join(f"{v:.3f}" for v in publication.origin) + ")"))
    listed = ", ".join(f"{k} {v}" for k, v in sorted(software.items()))
    if listed:
        facts.append(Fact("Software", listed))
    return tuple(facts)


def _segment_rows(publication: Publication, model: Model3D) -> tuple[SegmentRow, ...]:
    parts = {p.segment.id: p for p in model.parts}
    rows = []
    for s in publication.segments:
        part = parts.get(s.id)
        rows.append(SegmentRow(s.id, s.name, s.description, s.material, s.period, tuple(s.colour), tuple(s.links),
                               f"only-{s.id}" if part else None, f"ghost-{s.id}" if part else None,
                               part.faces if part else 0))
    return tuple(rows)


def _annotation_rows(publication: Publication) -> tuple[AnnotationRow, ...]:
    names = {s.id: s.name for s in publication.segments}
    return tuple(AnnotationRow(a.number, a.id, a.view_name, a.title, a.category, names.get(a.segment, a.segment),
                               tuple(a.colour), tuple(a.blocks), tuple(a.links), a.date, a.author, a.image)
                 for a in publication.annotations)


_RENDER = {"solid": "", "transparent": "transparent", "wireframe": "wireframe", "solid-wireframe": "solid with edges"}


DRAWING_AREA_MM = PdfStyle().drawing_area
"""The room a drawing has on an A4 page of the report, under its heading and above its caption
(another page size: :attr:`.house.PdfStyle.drawing_area`)."""


def drawing_fit(row: DrawingRow, area: tuple[float, float] = DRAWING_AREA_MM) -> tuple[float, float, bool]:
    """(width, height) in millimetres the page prints ``row`` at, and whether that is its scale (True) or
    it is reduced to fit ``area`` (w, h mm; the page's :attr:`.house.PdfStyle.drawing_area`)."""
    w, h = row.size_mm
    k = min(1.0, area[0] / w, area[1] / h)
    return w * k, h * k, k == 1.0


def drawing_rows(drawings) -> tuple[DrawingRow, ...]:
    """The pages of the drawings builder's sections and elevations (``drawings`` its Built, or None)."""
    if drawings is None:
        return ()
    rows = []
    for s in drawings.facts.sections:
        rows.append(DrawingRow("section", s.id, s.title, f"Section at 1:{s.scale}: {s.plane_text}. The drawing "
                               f"files: drawings/{s.id}.svg (to scale) and .dxf (real units).",
                               (s.sheet.width, s.sheet.height), SECTION_VIEW.format(s.id), s.sheet, s.lines,
                               s.plane_text, line_width=s.line_width, slab=s.slab))
    for e in drawings.facts.elevations:
        size = (e.pixels[0] / e.dpi * 25.4, e.pixels[1] / e.dpi * 25.4)
        rows.append(DrawingRow("elevation", e.id, e.title, f"Elevation at 1:{e.scale}, rendered at {e.dpi} dpi "
                               f"(the file: {e.file}).", size, image=drawings.files[e.file]))
    return tuple(rows)


def _view_rows(publication: Publication) -> tuple[ViewRow, ...]:
    names = {s.id: s.name for s in publication.segments}
    rows = []
    for v in publication.views:
        if not v.named:
            continue
        facts = [v.projection, _RENDER[v.render_mode]]
        if v.visible is not None:
            facts.append("showing " + ", ".join(names.get(s, s) for s in v.visible))
        if v.ghosted:
            facts.append("see-through: " + ", ".join(names.get(s, s) for s in v.ghosted))
        rows.append(ViewRow(v.id, v.title, "; ".join(f for f in facts if f)))
    for section in publication.sections:
        rows.append(ViewRow(SECTION_VIEW.format(section.id), section.title,
                            "the whole model cut by the section's plane (its drawing: drawings/"
                            f"{section.id}.svg)"))
    return tuple(rows)


FIGURE_AREA_MM = figure_area("A4")
"""The most room a chapter's figure takes on an A4 page of the report (the text width, and a height
that leaves its caption on the page; another page size: :func:`.house.figure_area`)."""


def _fit(size_mm: tuple[float, float], area: tuple[float, float] = FIGURE_AREA_MM) -> tuple[float, float]:
    w, h = size_mm
    k = min(1.0, area[0] / w, area[1] / h)
    return w * k, h * k


def _photo(figure, width_mm: float, area: tuple[float, float]) -> FigureImage:
    """A figure of a local JPEG or PNG: printed at its own resolution when the file says it (else
    ``width_mm`` wide), fitted to the page."""
    from PIL import Image

    data = figure.image.read_bytes()
    with Image.open(io.BytesIO(data)) as image:
        kind = "jpeg" if image.format == "JPEG" else "png"
        pixels = image.size
        dpi = image.info.get("dpi")
        if kind == "png" and image.mode not in ("RGB", "L", "P"):  # TeX and reportlab: no alpha, no 16 bits
            out = io.BytesIO()
            image.convert("RGB").save(out, format="PNG", dpi=dpi or (72, 72))
            data = out.getvalue()
    if dpi and float(dpi[0]) >= 10:
        size = (pixels[0] * 25.4 / float(dpi[0]), pixels[1] * 25.4 / float(dpi[1] or dpi[0]))
    else:
        size = (width_mm, width_mm * pixels[1] / pixels[0])
    return FigureImage(figure.number, data, kind, pixels, _fit(size, area))


def figure_images(publication: Publication) -> tuple[FigureImage, ...]:
    """The picture of every figure of the chapters: a view's still (rendered by the figures stage)
    with the 3D view it opens, or the local image."""
    out = []
    area = figure_area(publication.project.style.page_size)
    for figure in chapter_figures(publication.chapters):
        if figure.view is None:
            out.append(_photo(figure, publication.project.report.figure_width, area))
            continue
        try:
            still = publication.still(figure.view)
        except KeyError:
            raise StageError(f"no still of view {figure.view!r} for figure {figure.number} (the figures stage "
                             "renders them)", where="pdf") from None
        out.append(FigureImage(figure.number, still.png, "png", tuple(still.size), _fit(still.size_mm, area),
                               pdf_view_name(figure.view)))
    return tuple(out)


def tour_rows(publication: Publication, views: tuple[ViewSpec, ...]) -> tuple[TourRow, ...]:
    """The tours with each step's 3D view: its own (:func:`.views3d.tour_view_name`) when the step sets
    its segments, else the view's."""
    titles = {v.name: v.title for v in views}
    titles[ALL_VIEW] = publication.views[0].title
    rows = []
    for tour in publication.tours:
        steps = []
        for n, step in enumerate(tour.steps, 1):
            name = pdf_view_name(step.view) if step.visible is None else tour_view_name(tour.id, n)
            steps.append(TourStepRow(n, name, titles.get(pdf_view_name(step.view), step.view), tuple(step.blocks)))
        rows.append(TourRow(tour.id, tour.title, tuple(steps)))
    return tuple(rows)


_FORMATS = {"ply": "binary PLY", "glb": "glTF binary"}


def _delivered(publication: Publication) -> str:
    """What this build delivered beside the PDF, as the levels builder decided: the level files in
    their formats, or that they are withheld and why; and the deviation report when written."""
    facts, report = publication.level_files, publication.project.outputs.report
    formats = tuple(publication.project.outputs.lod_meshes) if facts is None else facts.formats
    report_beside = " The deviation report (report/) is delivered beside this file." if report else ""
    if facts is not None and facts.withheld is not None:
        names = ", ".join(lod.name for lod in publication.lods)
        return (f"The level meshes ({names}) are withheld from this deliverable: {facts.withheld.reason}; "
                f"lods/ is not delivered.{report_beside}")
    if not formats:
        return f"The level meshes are not part of this deliverable.{report_beside}"
    kinds = " and ".join(_FORMATS[f] for f in formats)
    with_report = ", with the deviation report (report/)" if report else ""
    return (f"The levels of detail are delivered beside this file as {kinds} (lods/){with_report}; deposit "
            "those with their checksums.")


def _archival(publication: Publication, level: str) -> str:
    """Whether this PDF is PDF/A (``pdf.profile``) and, when it is, what it carries as associated files."""
    from ..levels import meshes_withheld

    settings = publication.project.pdf
    if settings.profile != "pdf/a-4e":
        return ("This PDF is a presentation copy and does not conform to PDF/A; archives list 3D PDF as a "
                "non-preferred format for 3D data.")
    carried = []
    if settings.associated_level != "none" and meshes_withheld(publication.project) is None:
        carried.append(f"the embedded level as {_FORMATS[settings.associated_level]} ({level}."
                       f"{settings.associated_level})")
    carried.append("manifest.json, the build's record as it stood when this PDF was made (inputs, settings, "
                   "software and the files built before it; this PDF and the files built after it are listed "
                   "only in the deliverable's own manifest.json)")
    return ("This PDF conforms to PDF/A-4e (ISO 19005-4, the archival PDF that allows 3D annotations). It "
            "carries as associated files " + " and ".join(carried) + ".")


def _rights(publication: Publication, url: str, level: str = "") -> tuple[str, ...]:
    o = publication.project.object
    paras = [f"This report and the 3D model it contains are published under {o.licence} ({url})."]
    if o.attribution:
        paras.append(f"Credit line required wherever the model or images of it are shown: {o.attribution}")
    if o.institution:
        paras.append(f"Publisher: {o.institution}.")
    paras.append(_archival(publication, level) + " " + _delivered(publication))
    if publication.project.pdf.owner_password:
        allowed = [w for w, ok in (("printing", publication.project.pdf.allow_printing),
                                   ("copying", publication.project.pdf.allow_copying),
                                   ("changes", publication.project.pdf.allow_changes)) if ok]
        paras.append("Document permissions: " + (", ".join(allowed) if allowed else "none") + " allowed.")
    return tuple(paras)


def _help(publication: Publication, settings: PdfSettings) -> tuple[tuple[str, ...], tuple[str, ...], str]:
    ident = publication.identifier
    where = settings.html_location or (f"html/index.html, {ident}.html (a single file) and {ident}-email.zip"
                                       " beside this PDF")
    steps = ("Open this file in Adobe Acrobat or Acrobat Reader on Windows or macOS.",
             "If a yellow bar says that 3D content has been disabled, choose Options > Trust this document "
             "always; or enable it for all files: Edit (macOS: Acrobat) > Preferences > 3D & Multimedia > "
             "Enable playing of 3D content.",
             "Click the picture of the model. Drag to rotate, right-drag or scroll to zoom; the toolbar "
             "above the model offers views, lighting and measurement; the model tree lists the segments.",
             "In the segment table, click a segment's name to show it alone, \"ghost\" to show it among the "
             "others made transparent, and \"All\" to see the whole object again.")
    if publication.annotations:
        steps += ("In the table of annotations, click a number or a title to see that annotation in its view; "
                  "the small coloured balls on the model are the annotations, and the model tree's part "
                  "\"Annotations\" hides or shows them.",)
    paras = ("Only Adobe Acrobat and Acrobat Reader on Windows and macOS display 3D content in a PDF. Browsers' "
             "built-in viewers, macOS Preview, Evince, Okular, SumatraPDF and mobile viewers show the picture "
             "of the model instead, and printouts print it.",
             f"The same model, with its segments, metadata and links, opens in any web browser without "
             f"installing anything and without a network connection: {where}.")
    return paras, steps, where


def _model_notes(parts: tuple[str, ...], labels: Mapping[str, str], model: Model3D) -> tuple[str, str]:
    """(the cover's note, the model's caption), naming the parts they send the reader to."""
    help_part = f"\u201c{labels['help']}\u201d" if "help" in parts else ""
    see = f"; see {help_part}" if help_part else ""
    how = f": {help_part} explains how to see it in 3D" if help_part else ""
    cover = (f"This report contains a 3D model{how}; every other viewer, and every printout, shows its picture "
             f"in \u201c{labels['model']}\u201d.")
    caption = (f"Click the picture to activate the 3D model (Adobe Acrobat or Reader{see}). "
               f"Level {model.lod.name}, {model.lod.mesh.n_faces:,} faces.")
    return cover, caption


def make_document(publication: Publication, model: Model3D, views: tuple[ViewSpec, ...], poster: bytes,
                  poster_size: tuple[int, int], software: Mapping[str, str] | None = None,
                  poster_legend: str = "", drawings=None) -> Document:
    """The document of ``publication`` with ``model`` embedded, its ``views`` ("all" first) and the
    ``poster`` JPEG of ``poster_size`` (w, h) pixels; ``software`` (name -> version) is what made it,
    for the provenance page (default: the publication's); ``poster_legend`` explains the poster's marks;
    ``drawings`` the drawings builder's Built (its sections and elevations get pages), or None."""
    o, settings = publication.project.object, publication.project.pdf
    url = licence_url(o.licence)
    facts = object_facts(o)
    help_paras, steps, where = _help(publication, settings)
    labels = headings(o.language)
    parts = tuple(publication.project.report.parts)
    cover_note, model_caption = _model_notes(parts, labels, model)
    return Document(
        identifier=o.identifier, title=o.title, description=o.description, institution=o.institution,
        creators=tuple(o.creators), date=o.date, licence=o.licence, licence_url=url, attribution=o.attribution,
        title_facts=tuple(Fact(label, value, url if label == LICENCE else None)
                          for label, value in facts.object), model=model, poster=poster, poster_size=poster_size,
        views=views, all_view=ALL_VIEW, segments=_segment_rows(publication, model),
        deviation=_deviation_table(publication, model),
        acquisition=tuple(Fact(label, value) for label, value in facts.acquisition),
        processing=_processing(publication, model, publication.software if software is None else software),
        rights=_rights(publication, url, model.lod.name), help=help_paras,
        help_steps=steps, html_location=where, background=tuple(settings.background), lighting=settings.lighting,
        keywords=("3D", "cultural heritage", o.identifier), annotations=_annotation_rows(publication),
        units=publication.project.units, drawings=drawing_rows(drawings), object_title=o.title,
        named_views=_view_rows(publication), poster_legend=poster_legend, chapters=tuple(publication.chapters),
        figures=figure_images(publication), tours=tour_rows(publication, views),
        parts=parts, language=o.language, labels=labels, cover_note=cover_note, model_caption=model_caption,
        style=pdf_style(publication.project), paradata=_paradata(publication, parts, labels))


def _paradata(publication: Publication, parts: tuple[str, ...], labels: Mapping[str, str]):
    """The processing-and-evidence page, from the same document as records/paradata.json."""
    if not publication.project.paradata.enabled or "paradata" not in parts:
        return None
    from ...records.paradata import paradata
    from .paradata_page import paradata_page

    return paradata_page(paradata(publication), labels["deviation"] if "deviation" in parts else None)
