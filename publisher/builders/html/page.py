"""The page: what the template is given, and the two variants (one self-contained file; a folder with
classic scripts beside the page). Jinja2 with autoescape on and StrictUndefined.

The folder's page is UTF-8. The single file is windows-1252 with raw binary blocks (:mod:`.octets`):
the template renders each block as a marker, and :func:`.octets.page_bytes` writes the rest as ASCII
(character references) and puts the blocks' bytes in."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from urllib.parse import quote

import jinja2
from markupsafe import Markup

from ... import __version__
from ...framing import bounding_sphere
from ...headings import headings
from ...model import Lod, Segment
from ...object_facts import ACQUISITION, object_facts
from ...publication import Publication
from ...render import up_vector
from ...resources import resource_dir
from ...templating import environment, render
from .annotations import annotation_config, annotation_panel, annotation_views, css_colour, view_config
from .bundle import boot_script, page_style
from .draco_decoder import DracoDecoder
from .escape import csp_hash, payload_text, script_json, script_text
from .evidence import evidence_config, evidence_panel
from .house import house_css, house_logo
from .octets import CHARSET, marker, page_bytes
from .report import report_panel
from .rights import licence_url, rights_lines, withheld_note
from .sections import section_views
from .tours import tour_config

__all__ = ["Payload", "page_config", "render_page", "csp", "check_page_template"]

TEMPLATE = "page.html.j2"
"""The page's template in ``templates/html``; a ``page.html.j2`` in ``[style] templates`` overrides it
(``{% extends "base/page.html.j2" %}``: see the blocks in README.md)."""


@dataclass(frozen=True)
class Payload:
    """One level's model data in the page: ``data`` (page bytes) in ``encoding``, "gzip+raw" (the single
    file's blocks, :mod:`.octets`) or "[gzip+]base64" (model.js; the single file without compression);
    ``glb_bytes`` the size of the GLB itself."""

    name: str
    data: bytes
    encoding: str
    glb_bytes: int


def _environment_of(project) -> jinja2.Environment:
    """Our templates, under the office's overrides when ``[style] templates`` names a folder; autoescape
    on and undefined variables an error, in overrides too."""
    style = project.style
    office = (project.base_dir / style.templates).resolve() if style.templates else None
    return environment(Path(resource_dir("templates")) / "html", office, autoescape=True,
                       undefined=jinja2.StrictUndefined, keep_trailing_newline=True)


def check_page_template(project) -> None:
    """Load the page's template (the office's override, when ``[style] templates`` has one) and check it:
    a syntax error, a missing template or a block ours does not have is a ConfigError naming the file
    and line, before any stage runs (an undefined variable shows only when the page is rendered)."""
    from ...templating import check_override

    check_override(_environment_of(project), TEMPLATE)


def csp(inline_scripts: list[str], external: bool, blob_scripts: bool = False) -> str:
    """The Content-Security-Policy: nothing may be fetched from anywhere. Scripts: the inline ones by
    hash, the page's own files (folder variant) or blob: scripts (the single file's unpacked viewer);
    WebAssembly for the meshopt decoder; images and fetches only from blob:/data: (the texture is
    unpacked in memory); fonts (the office's, ``[style]``) only from data:."""
    scripts = [csp_hash(code) for code in inline_scripts] + (["'self'"] if external else [])
    scripts += ["blob:"] if blob_scripts else []
    return "; ".join([
        "default-src 'none'", f"script-src {' '.join(scripts)} 'wasm-unsafe-eval'",
        "style-src 'unsafe-inline'", "img-src data: blob:", "font-src data:", "connect-src data: blob:",
        "base-uri 'none'", "form-action 'none'",
    ])


def _lod_label(lod: Lod) -> str:
    return "Full resolution" if lod.name == "full" else lod.name


def _lod_entry(lod: Lod, payload: Payload) -> dict:
    return {"name": lod.name, "label": _lod_label(lod), "faces": int(lod.mesh.n_faces),
            "vertices": int(lod.mesh.n_vertices), "encoding": payload.encoding, "bytes": payload.glb_bytes}


def page_config(publication: Publication, lods: list[Lod], payloads: list[Payload],
                evidence: list[dict] | None) -> dict:
    """What the viewer script reads from the page (JSON): ids, names, colours, views (those of the View
    menu, then one per section with its plane, then the ones fitted around annotations), levels, rights,
    the annotations' pins, the scan's ``origin`` (3,) (the copy tool and the measurements write file
    coordinates: a point of the model plus the origin), the tours' steps (their words are in the page's
    HTML) and each segment's evidence kind with the kinds' colours and patterns (``evidence``: the entries
    of :func:`.evidence.evidence_entries`; None: ``[paradata]`` off, no mode)."""
    project = publication.project
    centre, radius = bounding_sphere(lods[0].mesh)
    return {
        "id": publication.identifier, "title": project.object.title, "units": project.units,
        "up": up_vector(project.up_axis).tolist(), "centre": centre.tolist(), "radius": radius,
        "origin": [float(c) for c in publication.origin],
        "views": [view_config(v) for v in publication.views] + _section_views(publication, lods)
        + annotation_views(publication.annotations, publication.views),
        "annotations": [annotation_config(a) for a in publication.annotations],
        "lods": [_lod_entry(lod, payload) for lod, payload in zip(lods, payloads)],
        "segments": [{"id": s.id, "name": s.name, "colour": list(s.colour)} for s in publication.segments],
        "rights": rights_lines(project.object), "watermark": project.html.watermark,
        "tours": [tour_config(t) for t in publication.tours],
        "evidence": evidence_config(evidence),
    }


def _section_views(publication: Publication, lods: list[Lod]) -> list[dict]:
    fov = publication.views[0].fov if publication.views else 30.0
    return section_views(publication.sections, lods[0].mesh, fov)


def _about(publication: Publication) -> dict:
    """The About panel's facts: the object's (and the units its measurements are in), then the
    acquisition's under their heading."""
    facts = object_facts(publication.project.object)
    return {"object_facts": [*facts.object, ("Units", publication.project.units)],
            "acquisition": {"heading": ACQUISITION, "facts": list(facts.acquisition)}}


def _segment_view(segment: Segment) -> dict:
    facts = [("Material", segment.material), ("Period", segment.period), ("Notes", segment.notes),
             *segment.metadata]
    return {"id": segment.id, "name": segment.name, "description": segment.description,
            "css_colour": css_colour(segment.colour), "facts": [(k, v) for k, v in facts if v],
            "links": [{"label": link.label, "href": ascii_url(link.href)} for link in segment.links]}


def ascii_url(href: str) -> str:
    """``href`` with every non-ASCII character percent-encoded as UTF-8 (what a browser sends for it from
    a UTF-8 page): a windows-1252 page would encode a query in windows-1252, so its links must be ASCII."""
    return "".join(ch if ch.isascii() else quote(ch, safe="") for ch in href)


@lru_cache(maxsize=2)
def _viewer_block(viewer: str) -> bytes:
    """The viewer's code as a raw block of gzip bytes (Zopfli takes about a second: once per process)."""
    return payload_text(viewer.encode("utf-8"), True)[0]


class _Blocks:
    """The single file's binary blocks, each given to the template as a marker (see :mod:`.octets`)."""

    def __init__(self) -> None:
        self.data: list[bytes] = []

    def add(self, data: bytes) -> Markup:
        self.data.append(data)
        return Markup(marker(len(self.data) - 1))


def _decoder_blocks(decoder: DracoDecoder, packed: bool, blocks: _Blocks) -> list[dict]:
    """The Draco decoder as the single file's non-executed blocks: the wasm, and (when ``packed``) the
    wrapper's code, which the viewer runs as a blob: script; unpacked pages run it inline instead."""
    files = [("hp-draco-wasm", decoder.wasm)] + ([("hp-draco-wrapper", decoder.wrapper.encode())] if packed else [])
    out = []
    for ident, data in files:
        page_data, encoding = payload_text(data, packed, "raw" if packed else "base64")
        out.append({"id": ident, "encoding": encoding, "text": blocks.add(page_data)})
    return out


def _ascii_script(code: str, what: str) -> str:
    """``code`` for an inline script of the single file, which must be ASCII (see :mod:`.octets`)."""
    if not code.isascii():
        position = next(i for i, ch in enumerate(code) if not ch.isascii())
        raise ValueError(f"{what}: character {position} ({code[position]!r}) is not ASCII")
    return code


def render_page(publication: Publication, lods: list[Lod], payloads: list[Payload], viewer: str, *,
                single: bool, evidence: list[dict] | None, decoder: DracoDecoder | None = None) -> bytes:
    """The HTML page: ``single`` inlines the payloads and the viewer (raw gzip blocks in a windows-1252
    page, the viewer run by the boot script, when ``html.compress_payload``; else base64 blocks and the
    viewer as plain inline code); otherwise a UTF-8 page that loads ``model.js`` and ``viewer.js`` from
    beside itself (classic scripts work from file://). ``decoder``: the Draco decoder, when some level
    is Draco-compressed (inline, or ``draco_decoder.js`` beside the folder's page). ``evidence``: the
    segments' evidence entries (:func:`.evidence.evidence_entries`; None: no evidence mode)."""
    project = publication.project
    packed = single and project.html.compress_payload
    blocks = _Blocks()
    inline = ([str(script_text(boot_script()))] if packed else [str(script_text(viewer))]) if single else []
    if single and decoder is not None and not packed:
        inline.insert(0, str(script_text(decoder.wrapper)))
    if single:
        inline = [_ascii_script(code, "an inline script") for code in inline]
    scripts = ["model.js"] + (["draco_decoder.js"] if decoder is not None else []) + ["viewer.js"]
    labels = headings(project.object.language)
    context = {
        "lang": project.object.language, "labels": labels, "house_style": house_css(project),
        "logo": house_logo(project), "logo_alt": project.object.institution or project.object.title,
        "header_text": project.style.header, "footer_text": project.style.footer,
        "report": report_panel(publication, labels, ascii_url),
        "charset": CHARSET if single else "utf-8", "style": Markup(page_style()),
        "csp": csp(inline, external=not single, blob_scripts=packed),
        "generator": f"heritage-publisher {__version__}",
        "object": project.object, "rights": {"licence": project.object.licence,
                                             "licence_url": licence_url(project.object.licence),
                                             "withheld": withheld_note(publication)},
        **_about(publication), "watermark": project.html.watermark,
        "units_text": project.units if project.units != "unknown" else "scan units",
        "views": [{"id": v.id, "title": v.title} for v in publication.views]
        + [{"id": v["id"], "title": v["title"]} for v in _section_views(publication, lods)],
        "segments": [_segment_view(s) for s in publication.segments],
        "evidence": evidence_panel(evidence, ascii_url),
        "annotations": [annotation_panel(a, ascii_url) for a in publication.annotations],
        "categories": list(dict.fromkeys(a.category for a in publication.annotations if a.category)),
        "lods": [{"name": lod.name, "label": _lod_label(lod), "faces_text": f"{lod.mesh.n_faces:,}"}
                 for lod in lods],
        "config_json": script_json(page_config(publication, lods, payloads, evidence)),
        "payloads": [{"name": p.name, "encoding": p.encoding, "text": blocks.add(p.data)} for p in payloads]
        if single else [],
        "script_files": [] if single else scripts,
        "decoder_blocks": _decoder_blocks(decoder, packed, blocks) if single and decoder is not None else [],
        "inline_scripts": [Markup(code) for code in inline],
        "viewer_block": blocks.add(_viewer_block(viewer)) if packed else "",
    }
    text = render(_environment_of(project), TEMPLATE, context)
    return page_bytes(text, blocks.data) if single else text.encode("utf-8")
