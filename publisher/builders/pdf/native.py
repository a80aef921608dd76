"""The native engine: reportlab draws the pages, pikepdf adds the 3D objects. No TeX needed.

Flowables that must become 3D objects (the model box, the segment names and "ghost" links)
record where they were drawn (page, rectangle); :func:`build_native` then adds the /3D annotation
there and a /GoTo3DView link over every recorded name (see :mod:`.objects3d`).
"""

from __future__ import annotations

import io
from contextlib import contextmanager
from dataclasses import dataclass, field
from xml.sax.saxutils import escape

import pikepdf
from reportlab.lib import colors
from reportlab.lib.enums import TA_LEFT
from reportlab.lib.styles import ParagraphStyle
from reportlab.lib.units import mm
from reportlab.platypus import (
    Flowable,
    Image,
    LongTable,
    PageBreak,
    Paragraph,
    SimpleDocTemplate,
    Spacer,
    Table,
    TableStyle,
)

from ...markup import ListBlock
from .document import AnnotationRow, Document, annotation_anchor, drawing_fit
from .fonts import LATIN_1, document_font, house_coverage, true_type
from .house import MARGINS_MM, PdfStyle
from .images import compact_images
from .native_chapters import ChapterFlowables
from .objects3d import add_3d_annotation, add_view_link, poster_form
from .text import FALLBACK_NOTE, displayable

__all__ = ["build_native"]

_FAMILY = "HPSans"
_MONO = "HPMono"


def _mono() -> str:
    """The font of code: DejaVu Sans Mono embedded when installed, else Courier."""
    font = document_font()
    if font is None or font.mono is None:
        return "Courier"
    from reportlab.pdfbase import pdfmetrics

    if _MONO not in pdfmetrics.getRegisteredFontNames():
        pdfmetrics.registerFont(true_type(_MONO, font.mono))
    return _MONO


def _fonts() -> tuple[str, str, frozenset[int]]:
    """(regular, bold, coverage): DejaVu Sans embedded when installed, else Helvetica."""
    font = document_font()
    if font is None:
        return "Helvetica", "Helvetica-Bold", LATIN_1
    from reportlab.lib.fonts import addMapping
    from reportlab.pdfbase import pdfmetrics

    if _FAMILY not in pdfmetrics.getRegisteredFontNames():
        for suffix, path in (("", font.regular), ("-Bold", font.bold), ("-Italic", font.italic),
                             ("-BoldItalic", font.bolditalic)):
            pdfmetrics.registerFont(true_type(_FAMILY + suffix, path))
        for bold, italic, suffix in ((0, 0, ""), (1, 0, "-Bold"), (0, 1, "-Italic"), (1, 1, "-BoldItalic")):
            addMapping(_FAMILY, bold, italic, _FAMILY + suffix)
    return _FAMILY, _FAMILY + "-Bold", font.coverage


_LINK_BLUE = "#1f3f8f"
"""Link text when the accent is too light to read."""


def _house_font(path) -> str:
    """The reportlab name of one of the office's TrueType files, registered (embedded, subset) once."""
    import hashlib

    from reportlab.pdfbase import pdfmetrics
    name = "HPHouse-" + hashlib.sha1(str(path).encode() + path.read_bytes()[:4096]).hexdigest()[:10]
    if name not in pdfmetrics.getRegisteredFontNames():
        pdfmetrics.registerFont(true_type(name, path))
    return name


def house_fonts(style: PdfStyle) -> tuple[str, str, str, frozenset[int]]:
    """(regular, bold, heading, coverage) of the text: the office's fonts where ``style`` gives them
    (the regular file also for bold and italic when it has no bold; the body's bold for headings), else
    :func:`_fonts`. Coverage: what every font in use draws."""
    regular, bold, coverage = _fonts()
    if style.body_font is not None:
        from reportlab.lib.fonts import addMapping

        regular = _house_font(style.body_font)
        bold = _house_font(style.body_bold) if style.body_bold is not None else regular
        for b, i, face in ((1, 1, bold), (0, 1, regular), (1, 0, bold), (0, 0, regular)):  # (0, 0) last: the
            addMapping(regular, b, i, face)  # regular file's own name maps back to the upright face
        coverage = house_coverage(style.body_font, style.body_bold, style.heading_font)
    heading = bold
    if style.heading_font is not None:
        heading = _house_font(style.heading_font)
        if style.body_font is None:
            coverage = coverage & house_coverage(style.heading_font)
    return regular, bold, heading, coverage


class RuledHeading(Paragraph):
    """A heading with a rule in the accent colour under it."""

    rule_colour = "#1f4e79"

    def draw(self):
        super().draw()
        self.canv.saveState()
        self.canv.setStrokeColor(colors.HexColor(self.rule_colour))
        self.canv.setLineWidth(0.8)
        self.canv.line(0, -3, self.width, -3)
        self.canv.restoreState()


@dataclass
class _Marks:
    """Where the 3D box and the view links were drawn: (page index, (x0, y0, x1, y1), view name)."""

    box: tuple[int, tuple[float, float, float, float]] | None = None
    links: list[tuple[int, tuple[float, float, float, float], str]] = field(default_factory=list)


class _ModelBox(Flowable):
    """The place of the 3D annotation: a thin frame; the annotation's poster covers it."""

    def __init__(self, width: float, height: float, marks: _Marks):
        super().__init__()
        self.width, self.height, self.marks = width, height, marks

    def wrap(self, aw, ah):
        return self.width, self.height

    def draw(self):
        self.canv.setStrokeColor(colors.lightgrey)
        self.canv.rect(0, 0, self.width, self.height)
        x, y = self.canv.absolutePosition(0, 0)
        self.marks.box = (self.canv.getPageNumber() - 1, (x, y, x + self.width, y + self.height))


class _ViewLink(Flowable):
    """A paragraph that becomes a /GoTo3DView link to ``view``."""

    def __init__(self, paragraph: Paragraph, view: str, marks: _Marks):
        super().__init__()
        self.paragraph, self.view, self.marks = paragraph, view, marks

    def wrap(self, aw, ah):
        self.width, self.height = self.paragraph.wrap(aw, ah)
        return self.width, self.height

    def draw(self):
        self.paragraph.drawOn(self.canv, 0, 0)
        x, y = self.canv.absolutePosition(0, 0)
        self.marks.links.append((self.canv.getPageNumber() - 1, (x, y, x + self.width, y + self.height), self.view))


class _SectionDrawing(Flowable):
    """A section drawn at its scale (or reduced to ``size`` millimetres) by the drawings' own
    :func:`~publisher.builders.drawings.pdf_drawing.draw_section`."""

    def __init__(self, row, size: tuple[float, float], fonts: tuple[str, str], coverage, object_title: str,
                 units: str):
        super().__init__()
        self.row, self.fonts, self.coverage = row, fonts, coverage
        self.object_title, self.units = object_title, units
        self.width, self.height = size[0] * mm, size[1] * mm

    def wrap(self, aw, ah):
        return self.width, self.height

    def draw(self):
        from ..drawings.pdf_drawing import MM, draw_section

        row = self.row
        self.canv.saveState()
        self.canv.scale(self.width / (row.size_mm[0] * MM), self.height / (row.size_mm[1] * MM))
        draw_section(self.canv, row.sheet, list(row.lines), title=displayable(row.title, self.coverage),
                     object_title=displayable(self.object_title, self.coverage), units=self.units,
                     plane_text=row.plane_text, line_width=row.line_width, font=self.fonts[0], bold=self.fonts[1],
                     slab=row.slab)
        self.canv.restoreState()


class _Swatch(Flowable):
    def __init__(self, colour):
        super().__init__()
        self.colour = colour

    def wrap(self, aw, ah):
        return 3.2 * mm, 3.2 * mm

    def draw(self):
        r, g, b = (c / 255 for c in self.colour)
        self.canv.setFillColorRGB(r, g, b)
        self.canv.setStrokeColor(colors.grey)
        self.canv.rect(0, 0, 3.2 * mm, 3.2 * mm, fill=1)


class _Writer:
    def __init__(self, doc: Document):
        self.doc = doc
        style = self.style = doc.style
        self.regular, self.bold, self.heading_font, self.coverage = house_fonts(style)
        self.link_hex = style.link_colour or _LINK_BLUE
        self.rule = colors.HexColor(style.accent)
        ink = colors.HexColor(style.heading_colour)
        self.width = style.text_area[0] * mm
        base = dict(fontName=self.regular, bulletFontName=self.regular, fontSize=10, leading=13, alignment=TA_LEFT)
        self.body = ParagraphStyle("body", spaceAfter=5, **base)
        self.small = ParagraphStyle("small", **{**base, "fontSize": 8.5, "leading": 10.5})
        self.small_bold = ParagraphStyle("smallb", **{**base, "fontSize": 8.5, "leading": 10.5, "fontName": self.bold})
        self.link_style = ParagraphStyle("link", **{**base, "fontSize": 8.5, "leading": 10.5,
                                                     "textColor": colors.HexColor(self.link_hex)})
        head = dict(base, fontName=self.heading_font, textColor=ink)
        self.h1 = ParagraphStyle("h1", **{**head, "fontSize": 22, "leading": 27, "spaceAfter": 8})
        self.h3 = ParagraphStyle("h3", **{**head, "fontSize": 11.5, "leading": 15, "spaceAfter": 4})
        self.h2 = ParagraphStyle("h2", **{**head, "fontSize": 14, "leading": 18, "spaceAfter": 8, "spaceBefore": 4})
        self.marks = _Marks()
        self.used_fallback = False
        self.chapters = ChapterFlowables(doc, self, _mono())

    def table_style(self, commands: list) -> TableStyle:
        """A table's style in the text's font (an empty cell would otherwise name Helvetica)."""
        return TableStyle([("FONTNAME", (0, 0), (-1, -1), self.regular), *commands])

    def t(self, text: str) -> str:
        """User text as reportlab paragraph markup: characters the font lacks replaced, XML escaped."""
        shown = displayable(text, self.coverage)
        if shown != text and "not shown]" in shown:
            self.used_fallback = True
        return escape(shown)

    def p(self, text: str, style=None) -> Paragraph:
        return Paragraph(self.t(text), style or self.body)

    def a(self, url: str, label: str, style=None) -> Paragraph:
        return Paragraph(self.a_markup(url, self.t(label)), style or self.link_style)

    def a_markup(self, url: str, markup: str) -> str:
        return f'<a href="{escape(url, {chr(34): "&quot;"})}" color="{self.link_hex}">{markup}</a>'

    def runs(self, runs) -> str:
        """Markup runs as reportlab paragraph markup: each run's text escaped, then styled."""
        out = []
        for run in runs:
            text = self.t(run.text)
            if run.strong:
                text = f"<b>{text}</b>"
            if run.emphasis:
                text = f"<i>{text}</i>"
            out.append(self.a_markup(run.href, text) if run.href else text)
        return "".join(out)

    def blocks(self, blocks, style) -> list[Paragraph]:
        """Paragraphs and lists (bulleted or numbered items, indented) of annotation text."""
        out = []
        item_style = ParagraphStyle("item", parent=style, leftIndent=9, bulletIndent=1)
        for block in blocks:
            if isinstance(block, ListBlock):
                for i, item in enumerate(block.items, 1):
                    bullet = f"{i}." if block.ordered else "\u2022"
                    out.append(Paragraph(self.runs(item), item_style, bulletText=bullet))
            else:
                out.append(Paragraph(self.runs(block.runs), style))
        return out

    def facts(self, facts) -> Table:
        rows = [[Paragraph(self.t(f.label), self.small_bold),
                 self.a(f.url, f.value, self.small) if f.url else Paragraph(self.t(f.value), self.small)]
                for f in facts]
        table = Table(rows, colWidths=[34 * mm, 138 * mm])
        table.setStyle(self.table_style([("VALIGN", (0, 0), (-1, -1), "TOP"), ("LEFTPADDING", (0, 0), (-1, -1), 0)]))
        return table

    def story(self) -> list:
        """The cover, then each written part in the document's order (:meth:`.Document.written_parts`)."""
        s = self.cover()
        parts = {"chapters": self.chapter_pages, "model": self.model_page, "segments": self.segments_part,
                 "annotations": self.annotations_part, "views": self.views_part, "tours": self.tours_part,
                 "drawings": self.drawing_pages, "deviation": self.deviation_part,
                 "provenance": self.provenance_part, "paradata": self.paradata_part, "rights": self.rights_part,
                 "help": self.help_part}
        for i, (part, new_page) in enumerate(self.doc.written_parts()):
            if new_page and i:
                s.append(PageBreak())
            s += parts[part]()
        return s

    def running_text(self, canvas, _template) -> None:
        """Every page after the cover: the header at the top, the footer at the foot beside the page
        number (only when [style] gives a header or a footer)."""
        style = self.style
        if not (style.header or style.footer):
            return
        width, height = (v * mm for v in style.page_mm)
        left, right, top, bottom = (m * mm for m in MARGINS_MM)
        canvas.saveState()
        canvas.setFont(self.regular, 8)
        canvas.setFillColor(colors.HexColor("#404040"))
        if style.header:
            canvas.drawString(left, height - top + 4 * mm, displayable(style.header, self.coverage))
        if style.footer:
            canvas.drawString(left, bottom - 9 * mm, displayable(style.footer, self.coverage))
        canvas.drawRightString(width - right, bottom - 9 * mm, str(canvas.getPageNumber()))
        canvas.restoreState()

    def cover(self) -> list:
        d = self.doc
        s: list = [Spacer(1, 14 * mm)]
        if d.style.logo is not None:
            w, h = d.style.logo_size_mm
            s += [Image(io.BytesIO(d.style.logo), width=w * mm, height=h * mm, hAlign="LEFT"), Spacer(1, 6 * mm)]
        s.append(self.p(d.title, self.h1))
        if d.institution:
            s.append(self.p(d.institution, ParagraphStyle("inst", parent=self.body, fontSize=13, leading=17)))
        s.append(Spacer(1, 6 * mm))
        if d.description:
            s.append(self.p(d.description))
        return s + [Spacer(1, 4 * mm), self.facts(d.title_facts), Spacer(1, 30 * mm), self.p(d.cover_note, self.small),
                    PageBreak()]

    def ruled(self, markup: str) -> Paragraph:
        """A part's heading (paragraph markup) with the accent's rule under it."""
        heading = RuledHeading(markup, self.h2)
        heading.rule_colour = self.style.accent
        return heading

    def heading(self, part: str) -> Paragraph:
        return self.ruled(self.t(self.doc.labels[part]))

    def chapter_pages(self) -> list:
        out: list = []
        for i, chapter in enumerate(self.doc.chapters):
            if i:
                out.append(PageBreak())
            out += self.chapters.chapter(chapter)
        return out

    def model_page(self) -> list:
        d = self.doc
        w_px, h_px = d.poster_size
        height = min(174 * mm * h_px / w_px, 125 * mm)
        return [self.heading("model"), _ModelBox(height * w_px / h_px, height, self.marks), Spacer(1, 2 * mm),
                self.p(d.model_caption, self.small),
                *([self.p(d.poster_legend, self.small)] if d.poster_legend else [])]

    def segments_part(self) -> list:
        return [self.heading("segments"), self.segment_table()]

    def annotations_part(self) -> list:
        return [self.heading("annotations"), self.annotation_table(), Spacer(1, 6 * mm)]

    def views_part(self) -> list:
        return [self.heading("views"), self.views_table(), Spacer(1, 6 * mm)]

    def tours_part(self) -> list:
        return [self.heading("tours"), *self.chapters.tours()]

    def deviation_part(self) -> list:
        d = self.doc
        return [self.heading("deviation"), self.deviation_table(), Spacer(1, 2 * mm),
                self.p(d.deviation.note, self.small), Spacer(1, 6 * mm)]

    def provenance_part(self) -> list:
        d = self.doc
        s = [self.heading("provenance")]
        if d.acquisition:
            s += [self.p("Acquisition", self.small_bold), self.facts(d.acquisition), Spacer(1, 3 * mm)]
        return s + [self.p("Processing", self.small_bold), self.facts(d.processing)]

    def paradata_part(self) -> list:
        """The processing-and-evidence page: acquisition, each step (software, settings, result), the
        short deviation table, each segment's evidence (its kind as a word) and who decided what."""
        d, labels = self.doc.paradata, self.doc.labels
        sub = ParagraphStyle("sub", parent=self.h3, spaceBefore=6, keepWithNext=1)
        s: list = [self.heading("paradata"), self.p(labels["acquisition"], sub)]
        s.append(self.facts(d.acquisition) if d.acquisition
                 else self.p("Not recorded (object.acquisition gives nothing).", self.small))
        s.append(self.p(labels["steps"], sub))
        step_style = ParagraphStyle("step", parent=self.small_bold, spaceBefore=4, spaceAfter=1, keepWithNext=1)
        for step in d.steps:
            s += [self.p(f"{labels['step']} {step.number}: {step.step}", step_style), self.step_table(step)]
        s.append(self.p(labels["deviation_figures"], sub))
        if d.deviation.rows:
            s += [self.small_table(d.deviation, [18, 18, 22, 24, 24, 24, 22]), Spacer(1, 1 * mm)]
        s.append(self.p(d.deviation.note, self.small))
        s += [self.p(labels["evidence"], sub), self.evidence_table()]
        s += [self.p(labels["decisions"], sub), self.small_table(d.decisions, [96, 56, 20])]
        return s

    def step_table(self, step) -> LongTable:
        """A step's software, then its settings and its result, one key per row (the group's name on its
        first row)."""
        labels = self.doc.labels
        rows = [[Paragraph(self.t(labels["software"]), self.small_bold), Paragraph(self.t(step.software), self.small),
                 ""]]
        for key, facts in (("settings", step.settings), ("result", step.result)):
            for i, fact in enumerate(facts):
                rows.append([Paragraph(self.t(labels[key]), self.small_bold) if i == 0 else "",
                             Paragraph(self.t(fact.label), self.small), Paragraph(self.t(fact.value), self.small)])
        table = LongTable(rows, colWidths=[28 * mm, 42 * mm, 102 * mm], repeatRows=0, splitInRow=1)
        table.setStyle(self.table_style([("VALIGN", (0, 0), (-1, -1), "TOP"), ("SPAN", (1, 0), (2, 0)),
                                         ("LINEBELOW", (0, -1), (-1, -1), 0.3, colors.lightgrey),
                                         ("LEFTPADDING", (0, 0), (-1, -1), 2), ("TOPPADDING", (0, 0), (-1, -1), 1),
                                         ("BOTTOMPADDING", (0, 0), (-1, -1), 1)]))
        return table

    def small_table(self, t, widths_mm: list[float]) -> LongTable:
        """A :class:`.document.Table` in small type, its header repeated on each page."""
        right = ParagraphStyle("smallr", parent=self.small, alignment=2)
        bold_right = ParagraphStyle("smallbr", parent=self.small_bold, alignment=2)
        rows = [[Paragraph(self.t(h), bold_right if a == "r" else self.small_bold) for h, a in zip(t.headers, t.align)]]
        rows += [[Paragraph(self.t(c), right if a == "r" else self.small) for c, a in zip(r, t.align)] for r in t.rows]
        table = LongTable(rows, colWidths=[w * mm for w in widths_mm], repeatRows=1, splitInRow=1, hAlign="LEFT")
        table.setStyle(self.table_style([("VALIGN", (0, 0), (-1, -1), "TOP"),
                                         ("LINEBELOW", (0, 0), (-1, 0), 0.5, self.rule),
                                         ("LEFTPADDING", (0, 0), (-1, -1), 2), ("RIGHTPADDING", (0, 0), (-1, -1), 2)]))
        return table

    def evidence_table(self) -> LongTable:
        """Segment, evidence kind (the word, never a colour alone), basis, sources (links), share of the
        area, who decided and when."""
        head = [Paragraph(self.t(h), self.small_bold)
                for h in ("Segment", "Evidence", "Basis", "Sources", "Share of area", "Decided by")]
        right = ParagraphStyle("smallr", parent=self.small, alignment=2)
        rows = [head]
        for r in self.doc.paradata.evidence:
            sources = [self.a(link.href, link.label) for link in r.sources]
            sources += [Paragraph(self.t(label), self.small) for label in r.unlinked]
            rows.append([Paragraph(self.t(r.name), self.small), Paragraph(f"<b>{self.t(r.kind)}</b>", self.small),
                         Paragraph(self.t(r.basis), self.small), sources or "", Paragraph(self.t(r.share), right),
                         Paragraph(self.t(r.decided), self.small)])
        table = LongTable(rows, colWidths=[24 * mm, 22 * mm, 46 * mm, 28 * mm, 14 * mm, 38 * mm], repeatRows=1,
                          splitInRow=1)
        table.setStyle(self.table_style([("VALIGN", (0, 0), (-1, -1), "TOP"),
                                         ("LINEBELOW", (0, 0), (-1, 0), 0.5, self.rule),
                                         ("LINEBELOW", (0, 1), (-1, -1), 0.3, colors.lightgrey),
                                         ("LEFTPADDING", (0, 0), (-1, -1), 2), ("RIGHTPADDING", (0, 0), (-1, -1), 2)]))
        return table

    def rights_part(self) -> list:
        return [self.heading("rights")] + [self.p(t) for t in self.doc.rights]

    def help_part(self) -> list:
        d = self.doc
        return ([self.heading("help")] + [self.p(t) for t in d.help]
                + [self.p(f"{i}. {step}") for i, step in enumerate(d.help_steps, 1)])

    def drawing_pages(self) -> list:
        """The "Sections and elevations" part: each drawing on a page of its own at its scale (reduced,
        and said so, when it does not fit), its caption, and a section's link to its 3D view."""
        from reportlab.platypus import Image

        d = self.doc
        if not d.drawings:
            return []
        out: list = [self.heading("drawings")]
        for i, row in enumerate(d.drawings):
            width, height, to_scale = drawing_fit(row, self.style.drawing_area)
            if i:
                out.append(PageBreak())
            out.append(self.p(row.title, self.h3))
            if row.kind == "section":
                drawing = _SectionDrawing(row, (width, height), (self.regular, self.bold), self.coverage,
                                          d.object_title, d.units)
            else:
                drawing = Image(io.BytesIO(row.image), width=width * mm, height=height * mm)
            out += [drawing, Spacer(1, 2 * mm), self.p(row.caption + ("" if to_scale else
                    " Reduced here to fit the page: not to scale on this page."), self.small)]
            if row.view:
                out.append(_ViewLink(Paragraph(self.t("Show this section in the 3D model"), self.link_style),
                                     row.view, self.marks))
        return out

    def segment_table(self) -> LongTable:
        d = self.doc
        head = [Paragraph(self.t(h), self.small_bold)
                for h in ("", "Name", "Description", "Material, period", "Links", "View")]
        rows = [head, ["", _ViewLink(Paragraph(self.t("All"), self.link_style), d.all_view, self.marks),
                       Paragraph(self.t("The whole object"), self.small), "", "", ""]]
        for r in d.segments:
            name = (_ViewLink(Paragraph(self.t(r.name), self.link_style), r.only_view, self.marks) if r.only_view
                    else Paragraph(self.t(r.name), self.small))
            ghost = (_ViewLink(Paragraph(self.t("ghost"), self.link_style), r.ghost_view, self.marks) if r.ghost_view
                     else "")
            material = "; ".join(x for x in (r.material, r.period) if x)
            links = [self.a(link.href, link.label) for link in r.links]
            rows.append([_Swatch(r.colour), name, Paragraph(self.t(r.description), self.small),
                         Paragraph(self.t(material), self.small), links or "", ghost])
        table = LongTable(rows, colWidths=[6 * mm, 34 * mm, 54 * mm, 32 * mm, 30 * mm, 16 * mm], repeatRows=1)
        table.setStyle(self.table_style([("VALIGN", (0, 0), (-1, -1), "TOP"),
                                   ("LINEBELOW", (0, 0), (-1, 0), 0.5, self.rule),
                                   ("LEFTPADDING", (0, 0), (-1, -1), 2), ("TOPPADDING", (0, 0), (-1, -1), 3)]))
        return table

    def _photo(self, row: AnnotationRow) -> list:
        image = row.image
        if image is None:
            return []
        w, h = image.size
        width = 28 * mm
        tiny = ParagraphStyle("tiny", parent=self.small, fontSize=7, leading=8.5)
        return [Image(io.BytesIO(image.data), width=width, height=width * h / w),
                *(Paragraph(self.t(line), tiny) for line in row.photo_lines)]

    def annotation_table(self) -> LongTable:
        """Number (colour swatch and number), title with category, segment, text with links and
        date, photo; the number and the title are /GoTo3DView links to the annotation's view."""
        head = [Paragraph(self.t(h), self.small_bold) for h in ("No.", "Title", "Segment", "Text", "Photo")]
        rows = [head]
        for r in self.doc.annotations:
            anchor = f'<a name="{annotation_anchor(r.number)}"/>'
            number = Table([[_Swatch(r.colour), _ViewLink(Paragraph(anchor + self.t(str(r.number)), self.link_style),
                                                          r.view, self.marks)]], colWidths=[4.4 * mm, 6 * mm])
            number.setStyle(self.table_style([("LEFTPADDING", (0, 0), (-1, -1), 0),
                                              ("RIGHTPADDING", (0, 0), (-1, -1), 0),
                                              ("TOPPADDING", (0, 0), (-1, -1), 0),
                                              ("VALIGN", (0, 0), (-1, -1), "TOP")]))
            title = [_ViewLink(Paragraph(self.t(r.title), self.link_style), r.view, self.marks)]
            if r.category:
                title.append(Paragraph(self.t(r.category), self.small))
            text = self.blocks(r.blocks, self.small)
            text += [self.a(link.href, link.label) for link in r.links]
            if r.dated:
                text.append(Paragraph(f"<i>{self.t(r.dated)}</i>", self.small))
            rows.append([number, title, Paragraph(self.t(r.segment), self.small), text or "", self._photo(r) or ""])
        table = LongTable(rows, colWidths=[12 * mm, 36 * mm, 22 * mm, 72 * mm, 30 * mm], repeatRows=1,
                          splitInRow=1)  # a text longer than a page goes on over the next
        table.setStyle(self.table_style([("VALIGN", (0, 0), (-1, -1), "TOP"),
                                   ("LINEBELOW", (0, 0), (-1, -1), 0.3, colors.lightgrey),
                                   ("LINEBELOW", (0, 0), (-1, 0), 0.5, self.rule),
                                   ("LEFTPADDING", (0, 0), (-1, -1), 2), ("TOPPADDING", (0, 0), (-1, -1), 3)]))
        return table

    def views_table(self) -> LongTable:
        """The project's named views (each title a /GoTo3DView link) and how each shows the model."""
        rows = [[Paragraph(self.t(h), self.small_bold) for h in ("View", "Shows")]]
        rows.append([_ViewLink(Paragraph(self.t("All"), self.link_style), self.doc.all_view, self.marks),
                     Paragraph(self.t("The whole object, the default view"), self.small)])
        for v in self.doc.named_views:
            rows.append([_ViewLink(Paragraph(self.t(v.title), self.link_style), v.view, self.marks),
                         Paragraph(self.t(v.shows), self.small)])
        table = LongTable(rows, colWidths=[70 * mm, 102 * mm], repeatRows=1)
        table.setStyle(self.table_style([("VALIGN", (0, 0), (-1, -1), "TOP"),
                                   ("LINEBELOW", (0, 0), (-1, 0), 0.5, self.rule),
                                   ("LEFTPADDING", (0, 0), (-1, -1), 2)]))
        return table

    def deviation_table(self) -> LongTable:
        t = self.doc.deviation
        tiny = ParagraphStyle("tiny", parent=self.small, fontSize=7.5, leading=9)
        tiny_r = ParagraphStyle("tinyr", parent=tiny, alignment=2)
        tiny_b = ParagraphStyle("tinyb", parent=tiny, fontName=self.bold)
        rows = [[Paragraph(self.t(h), tiny_b) for h in t.headers]]
        rows += [[Paragraph(self.t(c), tiny_r if a == "r" else tiny) for c, a in zip(r, t.align)] for r in t.rows]
        table = LongTable(rows, repeatRows=1, colWidths=[18 * mm, 16 * mm, 18 * mm, 18 * mm, 16 * mm, 16 * mm, 16 * mm,
                                                         16 * mm, 20 * mm, 14 * mm])
        table.setStyle(self.table_style([("LINEBELOW", (0, 0), (-1, 0), 0.5, self.rule),
                                   ("LEFTPADDING", (0, 0), (-1, -1), 2), ("RIGHTPADDING", (0, 0), (-1, -1), 2)]))
        return table


@contextmanager
def _cell_font(name: str):
    """Tables' default cell font set to the document's while they are drawn: reportlab's default is
    Helvetica, which would be selected (though it draws nothing) in every table, unembedded."""
    from reportlab.platypus import tables

    default, tables.CellStyle.fontname = tables.CellStyle.fontname, name
    try:
        yield
    finally:
        tables.CellStyle.fontname = default


def build_native(doc: Document) -> bytes:
    """The PDF of ``doc`` (before :func:`.finish.finish_pdf`): reportlab pages with a /3D annotation."""
    writer = _Writer(doc)
    out = io.BytesIO()
    left, right, top, bottom = (m * mm for m in MARGINS_MM)
    page = tuple(v * mm for v in doc.style.page_mm)
    template = SimpleDocTemplate(out, pagesize=page, leftMargin=left, rightMargin=right, topMargin=top,
                                 bottomMargin=bottom, creator="heritage-publisher", invariant=1,
                                 initialFontName=writer.regular)  # no unused Helvetica in the pages' fonts
    story = writer.story()
    if writer.used_fallback:  # known once every paragraph's text has been made
        story.append(writer.p(FALLBACK_NOTE, writer.small))
    with _cell_font(writer.regular):
        template.build(story, onLaterPages=writer.running_text)
    marks = writer.marks
    with pikepdf.open(io.BytesIO(out.getvalue())) as pdf:
        page_index, rect = marks.box
        page = pdf.pages[page_index]
        size = (rect[2] - rect[0], rect[3] - rect[1])
        poster = poster_form(pdf, doc.poster, doc.poster_size, size)
        annot = add_3d_annotation(pdf, page, rect, doc.model.data, doc.views, doc.background, doc.lighting, poster,
                                  f"3D model of {doc.title}")
        for index, link_rect, view in marks.links:
            add_view_link(pdf, pdf.pages[index], link_rect, annot, view)
        compact_images(pdf)
        buffer = io.BytesIO()
        pdf.save(buffer)
        return buffer.getvalue()
