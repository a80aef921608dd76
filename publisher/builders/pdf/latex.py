"""The latex engine: media9 through lualatex or pdflatex, from the templates in templates/latex/.

The templates use their own delimiters (``<< value >>``, ``<% block %>``, ``<# comment #>``), so TeX's
braces and percent signs need no care, and the environment escapes every printed value (see
:mod:`.text`); a missing variable is an error (StrictUndefined). TeX runs in a temporary folder with
``-no-shell-escape -interaction=nonstopmode -halt-on-error`` and a timeout; its .log is quoted in the
error when it fails. Link targets never pass through TeX: each \\href gets a placeholder address that
:mod:`.finish` replaces by the real one in the PDF.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import jinja2
from jinja2.runtime import BlockReference, Context, Undefined

from ... import chapters as ch
from ...errors import StageError
from ...markup import ListBlock
from ...resources import resource_dir
from ...templating import render
from .babel import babel_setup
from .document import AnnotationRow, Document, annotation_anchor, drawing_fit
from .fonts import LATIN_1, PDFLATEX_COVERAGE, document_font, house_coverage
from .house import PdfStyle
from .latex_chapters import ChapterWriter, figure_file
from .text import FALLBACK_NOTE, Tex, displayable, latex_escape, tex_finalize

__all__ = ["tex_program", "latex_available", "render_latex", "compile_latex", "build_latex", "LINK_PLACEHOLDER",
           "check_report_template", "TEMPLATE"]

TEMPLATE = "report.tex"
"""The report's template; an office's folder ([style] templates) may hold its own, extending ours."""
_PAPER = {"A4": "a4paper", "Letter": "letterpaper", "A3": "a3paper"}

LINK_PLACEHOLDER = "https://link.invalid/"
"""Links are typeset with this address plus their index; :func:`.finish.finish_pdf` puts the real ones in."""

ANNOT_LABEL = "model3d"
_SAFE_TOKEN = re.compile(r"^[A-Za-z0-9._/ -]+$")
_VIEW_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]*$")
TEXT_CELL = 600
"""About how many characters of an annotation's text one table row holds (a page may break between rows)."""
_RERUN = re.compile(r"Rerun to get|Rerun LaTeX|may have changed\.\s+Rerun")
"""What a log says when the document needs another run (LaTeX, longtable, rerunfilecheck, media9); the
package list's "rerunfilecheck ... Rerun checks" line is no such request."""


def tex_program(preference: str = "auto") -> str | None:
    """The TeX program to run ("lualatex" or "pdflatex"), or None when none with media9 is installed."""
    if not shutil.which("kpsewhich"):
        return None
    try:
        found = subprocess.run(["kpsewhich", "media9.sty"], capture_output=True, text=True, timeout=30).stdout.strip()
    except (OSError, subprocess.TimeoutExpired):
        return None
    if not found:
        return None
    order = {"auto": ("lualatex", "pdflatex"), "lualatex": ("lualatex",), "pdflatex": ("pdflatex",)}[preference]
    for program in order:
        if shutil.which(program):
            return program
    return None


def latex_available() -> bool:
    return tex_program() is not None


def _safe(text: str, what: str) -> Tex:
    """A value built in Python that must contain only harmless characters (numbers, paths, ids)."""
    text = str(text)
    if not _SAFE_TOKEN.match(text):
        raise StageError(f"{what} {text!r} contains characters not allowed in TeX code", where="pdf")
    return Tex(text)


def _rgb(colour) -> Tex:
    return Tex(" ".join(f"{c / 255:.4f}" for c in colour))


class _Renderer:
    """Template helpers bound to one document: links are numbered as they are typeset."""

    placeholder = LINK_PLACEHOLDER

    def __init__(self, coverage: frozenset[int]):
        self.coverage = coverage
        self.links: list[str] = []

    def text(self, value: str) -> str:
        return latex_escape(displayable(value, self.coverage))

    def link(self, url: str, label: str) -> Tex:
        self.links.append(url)
        return Tex(rf"\href{{{LINK_PLACEHOLDER}{len(self.links) - 1}}}{{{self.text(label)}}}")

    def button(self, view: str, label: str) -> Tex:
        if not _VIEW_NAME.match(view):
            raise StageError(f"view name {view!r} is not an ASCII id", where="pdf")
        return Tex(rf"\mediabutton[3Dgotoview={ANNOT_LABEL}:({view})]{{\parbox[t]{{\linewidth}}{{\raggedright "
                   rf"\textcolor{{hplink}}{{{self.text(label)}}}\strut}}}}")

    def inline_button(self, view: str, label: str) -> Tex:
        """A GoTo3DView link on one line of text (no paragraph box)."""
        if not _VIEW_NAME.match(view):
            raise StageError(f"view name {view!r} is not an ASCII id", where="pdf")
        return Tex(rf"\mediabutton[3Dgotoview={ANNOT_LABEL}:({view})]{{\textcolor{{hplink}}"
                   rf"{{{self.text(label)}}}}}")

    @staticmethod
    def anchor(row: AnnotationRow) -> Tex:
        """The destination of the links to an annotation, at its row."""
        return Tex(rf"\hypertarget{{{annotation_anchor(row.number)}}}{{}}")

    def swatch(self, colour) -> Tex:
        r, g, b = (f"{c / 255:.4f}" for c in colour)
        return Tex(rf"\swatch{{{r}}}{{{g}}}{{{b}}}")

    def runs(self, runs) -> Tex:
        """Markup runs: each run's text escaped, then in \\emph / \\textbf, a link through a placeholder."""
        out = []
        for run in runs:
            text = self.text(run.text)
            if run.strong:
                text = rf"\textbf{{{text}}}"
            if run.emphasis:
                text = rf"\emph{{{text}}}"
            if run.href:
                self.links.append(run.href)
                text = rf"\href{{{LINK_PLACEHOLDER}{len(self.links) - 1}}}{{\textcolor{{hplink}}{{{text}}}}}"
            out.append(text)
        return Tex("".join(out))

    def text_cells(self, row: AnnotationRow) -> list[Tex]:
        """The text column of an annotation's rows: paragraphs, list items (bulleted or numbered
        lines), links and "date, author", split into cells of about :data:`TEXT_CELL` characters so
        that longtable can break a long text between pages (it never breaks inside a row)."""
        pieces: list[tuple[str, int]] = []
        for block in row.blocks:
            if isinstance(block, ListBlock):
                for i, item in enumerate(block.items, 1):
                    mark = f"{i}." if block.ordered else r"\textbullet"
                    pieces.append((rf"\hangindent=1em\hangafter=1 {mark}~{self.runs(item)}",
                                   sum(len(r.text) for r in item)))
            else:
                pieces.append((self.runs(block.runs), sum(len(r.text) for r in block.runs)))
        pieces += [(self.link(link.href, link.label), len(link.label)) for link in row.links]
        if row.dated:
            pieces.append((rf"\emph{{{self.text(row.dated)}}}", len(row.dated)))
        cells: list[list[str]] = [[]]
        size = 0
        for text, length in pieces:
            if cells[-1] and size + length > TEXT_CELL:
                cells.append([])
                size = 0
            cells[-1].append(text)
            size += length
        return [Tex(r"\par ".join(cell)) for cell in cells]


def drawing_file(index: int, row) -> str:
    """The file name of a drawing in TeX's folder: a one-page PDF of a section, an elevation's PNG."""
    return f"drawing-{index + 1}.{'pdf' if row.kind == 'section' else 'png'}"


def drawing_files(doc: Document) -> dict[str, bytes]:
    """Every drawing's file for TeX: sections drawn by the drawings' own reportlab function
    (:func:`~publisher.builders.drawings.pdf_drawing.section_pdf`, the native engine's fonts), elevations
    as their PNG."""
    from ..drawings.pdf_drawing import section_pdf
    from .native import _fonts

    regular, bold, native_coverage = _fonts()
    out = {}
    for i, row in enumerate(doc.drawings):
        if row.kind == "section":
            out[drawing_file(i, row)] = section_pdf(
                row.sheet, list(row.lines), title=displayable(row.title, native_coverage),
                object_title=displayable(doc.object_title, native_coverage), units=doc.units,
                plane_text=row.plane_text, line_width=row.line_width, font=regular, bold=bold, slab=row.slab)
        else:
            out[drawing_file(i, row)] = row.image
    return out


def photo_file(row: AnnotationRow) -> str:
    """The file name of an annotation's photo in TeX's folder."""
    return f"note-{row.number}.jpg"


class _TexBlock(BlockReference):
    """``super()`` in an override: our block's output is LaTeX already, printed as it is."""

    def __call__(self) -> Tex:
        return Tex(super().__call__())

    @property
    def super(self):
        if self._depth + 1 >= len(self._stack):
            return self._context.environment.undefined(f"there is no parent block called {self.name!r}.",
                                                        name="super")
        return _TexBlock(self.name, self._context, self._stack, self._depth + 1)


class _TexContext(Context):
    def super(self, name, current):
        found = super().super(name, current)
        return found if isinstance(found, Undefined) else _TexBlock(name, self, found._stack, found._depth)


def _environment(coverage: frozenset[int], office: Path | None = None) -> jinja2.Environment:
    """Our latex templates, and the office's overrides from ``office`` (see :mod:`publisher.templating`)."""

    env = _latex_environment(coverage, office)
    env.context_class = _TexContext
    return env


def _latex_environment(coverage: frozenset[int], office: Path | None) -> jinja2.Environment:
    from ...templating import environment

    return environment(resource_dir("templates") / "latex", office,
                       block_start_string="<%", block_end_string="%>", variable_start_string="<<",
                       variable_end_string=">>", comment_start_string="<#", comment_end_string="#>",
                       trim_blocks=True, lstrip_blocks=True, autoescape=False, undefined=jinja2.StrictUndefined,
                       finalize=tex_finalize(coverage), keep_trailing_newline=True)


def check_report_template(project) -> None:
    """Load the report's template (the office's override, when ``[style] templates`` has one) and check
    it: a syntax error, a missing template or a block ours does not have is a ConfigError naming the
    file and line, before any stage runs (an undefined variable shows only when the report is rendered)."""
    from ...templating import check_override

    office = project.base_dir / project.style.templates if project.style.templates else None
    check_override(_environment(LATIN_1, office), TEMPLATE)


def font_file(key: str, path: Path) -> str:
    """The name of one of the office's fonts in TeX's folder (house-body.ttf, house-heading.otf, ...)."""
    return f"house-{key}{path.suffix.lower() if path.suffix.lower() in ('.ttf', '.otf') else '.ttf'}"


def logo_file(style: PdfStyle) -> str:
    return f"logo.{'jpg' if style.logo_kind == 'jpeg' else 'png'}"


def _hex(colour: str) -> Tex:
    return _safe(colour.lstrip("#").upper(), "colour")


def _house(style: PdfStyle, own_fonts: bool) -> dict:
    """The template's ``house``: colours, running text, logo and the office's font files."""
    fonts = {key: Tex(font_file(key, path)) for key, path in style.font_files().items()} if own_fonts else {}
    logo_w, logo_h = style.logo_size_mm
    return dict(accent=_hex(style.accent), heading=_hex(style.heading_colour),
                link=None if style.link_colour is None else _hex(style.link_colour),
                header=style.header, footer=style.footer, running=bool(style.header or style.footer),
                logo=None if style.logo is None else Tex(logo_file(style)),
                logo_width=Tex(f"{logo_w:.2f}mm"), logo_height=Tex(f"{logo_h:.2f}mm"),
                body=fonts.get("body"), bold=fonts.get("bold"), heading_font=fonts.get("heading"))


def _num(v: float) -> Tex:
    return Tex(f"{v:.6g}" if abs(v) >= 1e-4 or v == 0 else f"{v:.9f}")


def render_latex(doc: Document, program: str) -> tuple[dict[str, str], list[str]]:
    """({file name: text} of report.tex and views.vws, [link targets in placeholder order])."""
    style = doc.style
    font = document_font() if program == "lualatex" else None
    coverage = font.coverage if font else PDFLATEX_COVERAGE
    own_fonts = style.own_fonts and program == "lualatex"  # pdflatex: the project file refuses them
    if own_fonts:
        office = house_coverage(style.body_font, style.body_bold, style.heading_font)
        coverage = office if style.body_font is not None else coverage & office
    env = _environment(coverage, style.templates)
    helpers = _Renderer(coverage)
    babel = babel_setup(doc.languages)
    writer = ChapterWriter(doc, helpers, babel)
    lights, bg = _safe(doc.lighting, "lighting"), _rgb(doc.background)
    views = []
    for v in doc.views:
        views.append(dict(name=Tex(v.name) if _VIEW_NAME.match(v.name) else _safe(v.name, "view"),
                          c2w=_safe(v.camera.c2w_text(), "C2W"), roo=_num(v.camera.orbit), aac=_num(v.camera.fov),
                          ortho=None if v.camera.ortho_scale is None else Tex(f"{v.camera.ortho_scale:.9g}"),
                          render_mode=_safe(v.render_mode, "render mode"), bg=bg, lights=lights))
    default = doc.views[0].camera
    w_px, h_px = doc.poster_size
    width_mm = 174.0
    height_mm = min(width_mm * h_px / w_px, 125.0)
    width_mm = height_mm * w_px / h_px
    fallback = FALLBACK_NOTE if any(ord(c) not in coverage and not c.isspace() for c in _all_text(doc)) else ""
    context = dict(
        doc=doc, titles=doc.labels, unicode_fonts=font is not None, annot=Tex(ANNOT_LABEL), babel=babel.preamble,
        font=None if font is None else dict(folder=_safe(font.folder, "font folder"),
                                            regular=_safe(font.regular.name, "font"),
                                            bold=_safe(font.bold.name, "font"), italic=_safe(font.italic.name, "font"),
                                            bolditalic=_safe(font.bolditalic.name, "font"),
                                            mono=None if font.mono is None else _safe(font.mono.name, "font")),
        parts=doc.written_parts(), chapters=[writer.chapter(c) for c in doc.chapters], tours=writer.tours(),
        anchor=helpers.anchor,
        width=Tex(f"{width_mm:.1f}mm"), height=Tex(f"{height_mm:.1f}mm"),
        camera=dict(lights=lights, bg=bg, c2w=_safe(default.c2w_text(), "C2W"), roo=_num(default.orbit),
                    aac=_num(default.fov)),
        views_file=Tex("views.vws"), poster_file=Tex("poster.jpg"), u3d_file=Tex("model.u3d"),
        link=helpers.link, button=helpers.button, inline_button=helpers.inline_button, swatch=helpers.swatch,
        text_cells=helpers.text_cells, photo_file=lambda row: _safe(photo_file(row), "photo file"),
        drawings=[dict(row=row, file=_safe(drawing_file(i, row), "drawing file"),
                       width=Tex(f"{drawing_fit(row, style.drawing_area)[0]:.3f}mm"),
                       height=Tex(f"{drawing_fit(row, style.drawing_area)[1]:.3f}mm"),
                       reduced=not drawing_fit(row, style.drawing_area)[2]) for i, row in enumerate(doc.drawings)],

        deviation_columns=Tex("".join(doc.deviation.align)), fallback_note=fallback,
        columns=lambda table: _safe("".join(table.align), "column alignment"),
        paper=Tex(_PAPER[style.page_size]), house=_house(style, own_fonts))
    files = {"views.vws": env.get_template("views.vws").render(doc=doc, views=views),
             TEMPLATE: render(env, TEMPLATE, context)}
    return files, helpers.links


def _all_text(doc: Document):
    parts = [doc.title, doc.description, doc.institution, doc.attribution, *doc.creators, *doc.rights]
    for f in (*doc.title_facts, *doc.acquisition, *doc.processing):
        parts += [f.label, f.value]
    for r in doc.segments:
        parts += [r.name, r.description, r.material, r.period, *(link.label for link in r.links)]
    for a in doc.annotations:
        parts += [a.title, a.category, a.segment, a.dated, *(link.label for link in a.links)]
        for block in a.blocks:
            for runs in block.items if isinstance(block, ListBlock) else (block.runs,):
                parts += [run.text for run in runs]
        parts += a.photo_lines
    for v in doc.named_views:
        parts += [v.title, v.shows]
    if doc.paradata is not None:
        parts += _paradata_text(doc.paradata)
    for chapter in doc.chapters:
        parts += [chapter.title, *(s.text for spans in _chapter_spans(chapter) for s in spans)]
    for tour in doc.tours:
        parts.append(tour.title)
        for step in tour.steps:
            parts.append(step.view_title)
            for block in step.blocks:
                for runs in block.items if isinstance(block, ListBlock) else (block.runs,):
                    parts += [run.text for run in runs]
    return "".join(parts)


def _paradata_text(page) -> list[str]:
    """Every string of the processing-and-evidence page."""
    out = [text for f in page.acquisition for text in (f.label, f.value)]
    for step in page.steps:
        out += [step.step, step.software, *(t for f in (*step.settings, *step.result) for t in (f.label, f.value))]
    for table in (page.deviation, page.decisions):
        out += [*table.headers, *(c for row in table.rows for c in row), table.note]
    for row in page.evidence:
        out += [row.name, row.kind, row.basis, row.share, row.decided, *row.unlinked,
                *(link.label for link in row.sources)]
    return out


def _chapter_spans(chapter: ch.Chapter):
    """Every tuple of spans of a chapter: its blocks' (nested ones too) and its footnotes'."""
    def walk(blocks):
        for b in blocks:
            if isinstance(b, (ch.Heading, ch.Paragraph)):
                yield b.spans
            elif isinstance(b, ch.Figure):
                yield b.caption
            elif isinstance(b, ch.Table):
                yield from b.header
                for row in b.rows:
                    yield from row
            elif isinstance(b, ch.Quote):
                yield from walk(b.blocks)
            elif isinstance(b, ch.ListBlock):
                for item in b.items:
                    yield from walk(item)
            elif isinstance(b, ch.Code):
                yield (ch.Span(b.text),)

    yield from walk(chapter.blocks)
    yield from chapter.footnotes


def compile_latex(files: dict[str, bytes | str], program: str, timeout: float) -> bytes:
    """Run ``program`` on report.tex among ``files`` in a fresh temporary folder; the PDF bytes.

    Runs again while the log asks for it (at most three runs). Raises StageError with the first
    error lines of the log when TeX fails or times out."""
    with tempfile.TemporaryDirectory(prefix="hp-latex-") as tmp:
        folder = Path(tmp)
        for name, data in files.items():
            (folder / name).write_bytes(data.encode("utf-8") if isinstance(data, str) else data)
        env = dict(os.environ, openout_any="p", openin_any="p", shell_escape="f", TEXMFOUTPUT=str(folder))
        if env.get("SOURCE_DATE_EPOCH"):  # reproducible builds: \today and the PDF's dates from it
            env["FORCE_SOURCE_DATE"] = "1"
        command = [program, "-no-shell-escape", "-interaction=nonstopmode", "-halt-on-error", "report.tex"]
        for _ in range(3):
            try:
                run = subprocess.run(command, cwd=folder, env=env, capture_output=True, timeout=timeout,
                                     stdin=subprocess.DEVNULL)
            except subprocess.TimeoutExpired:
                raise StageError(f"{program} did not finish within {timeout:g} s", where="pdf") from None
            report_log = folder / "report.log"
            log = report_log.read_text("utf-8", errors="replace") if report_log.exists() else ""
            if run.returncode != 0 or not (folder / "report.pdf").exists():
                lines = [ln for ln in log.splitlines() if ln.startswith("!")] or log.splitlines()[-5:]
                raise StageError(f"{program} failed: {' / '.join(lines[:3]) or run.returncode}", where="pdf")
            if not _RERUN.search(log):
                break
        return (folder / "report.pdf").read_bytes()


def build_latex(doc: Document, program: str, timeout: float) -> tuple[bytes, list[str]]:
    """(the PDF, its link targets in placeholder order)."""
    texts, links = render_latex(doc, program)
    files: dict[str, bytes | str] = dict(texts)
    files["model.u3d"] = doc.model.data
    files["poster.jpg"] = doc.poster
    for row in doc.annotations:
        if row.image is not None:
            files[photo_file(row)] = row.image.data
    files.update(drawing_files(doc))
    for figure in doc.figures:
        files[figure_file(figure)] = figure.data
    if doc.style.logo is not None:
        files[logo_file(doc.style)] = doc.style.logo
    if program == "lualatex":
        for key, path in doc.style.font_files().items():
            files[font_file(key, path)] = path.read_bytes()
    return compile_latex(files, program, timeout), links
