"""The offline WebGL deliverable: ``html/`` (a folder of classic scripts), ``<id>.html`` (one
self-contained file) and ``<id>-email.zip`` (that file, zipped for e-mail gateways).

Every level the page carries is a quantised GLB with one node per segment, its geometry compressed with
meshopt or Draco (``html.codec``; a Draco page also carries Draco's decoder), put in the page as text
(raw gzip bytes in the single file, a windows-1252 page: see :mod:`.octets`; base64 in the folder's
model.js); the viewer (three.js bundled by esbuild, ``templates/html/src``) unpacks it in memory. The page
makes no network request: a Content-Security-Policy forbids them.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

from ...publication import Publication
from ...software import three_revision, versions
from ..built import Built
from .bundle import bundle_path, viewer_script
from .draco_decoder import DracoDecoder, decoder_files
from .escape import payload_text, script_json
from .evidence import evidence_entries
from .models import choose_lods, encode_levels, lighter_levels
from .package import deterministic_zip
from .page import Payload, render_page

__all__ = ["NAME", "MAKES", "HtmlFacts", "build", "build_html", "model_script", "draco_script", "bundle_path"]

NAME = "html"
MAKES = ("html/index.html", "html/viewer.js", "html/model.js", "html/draco_decoder.js", "<id>.html",
         "<id>-email.zip")


@dataclass(frozen=True)
class HtmlFacts:
    """levels : the levels the page carries, largest first; codec : "meshopt" or "draco"; page : bytes
    of the single file; folder : bytes of everything under html/; zip : bytes of the e-mail zip."""

    levels: tuple[str, ...]
    codec: str
    page: int
    folder: int
    zip: int


def model_script(payloads: list[Payload]) -> str:
    """``model.js`` of the folder variant: a classic script filling ``window.HP_MODELS`` (level name ->
    base64 text), which works from file:// where fetch() does not."""
    lines = ["window.HP_MODELS = window.HP_MODELS || {};"]
    for payload in payloads:
        lines.append(f"window.HP_MODELS[{script_json(payload.name)}] = \"{payload.data.decode('ascii')}\";")
    return "\n".join(lines) + "\n"


def draco_script(decoder: DracoDecoder, compress: bool) -> str:
    """``draco_decoder.js`` of the folder variant: Draco's wrapper (a classic script defining
    ``DracoDecoderModule``) and its wasm as base64 (of gzip when ``compress``) in ``window.HP_DRACO_WASM``."""
    data, encoding = payload_text(decoder.wasm, compress, "base64")
    text = data.decode("ascii")
    return decoder.wrapper.rstrip() + "\n" + f"window.HP_DRACO_WASM = {{encoding: \"{encoding}\", text: \"{text}\"}};\n"


def _inline_text(compress: bool) -> str:
    """The single file's block encoding: raw gzip bytes (decoded by the boot script, which only the
    packed page has), or base64."""
    return "raw" if compress else "base64"


def _page_bytes(data: bytes, compress: bool) -> int:
    """What ``data`` weighs in the single file."""
    return len(payload_text(data, compress, _inline_text(compress))[0])


def build(publication: Publication) -> Built[HtmlFacts]:
    """The pipeline's builder: the HTML deliverables of ``publication`` and what they carry."""
    files, lods, codec = _html_files(publication)
    ident = publication.identifier
    facts = HtmlFacts(tuple(lod.name for lod in lods), codec, len(files[f"{ident}.html"]),
                      sum(len(data) for name, data in files.items() if name.startswith("html/")),
                      len(files[f"{ident}-email.zip"]))
    software = {**versions(("jinja2", "meshopt", "pillow")), "three.js": three_revision() or "unknown"}
    return Built(NAME, files, facts, software)


def build_html(publication: Publication) -> dict[str, bytes]:
    """The HTML deliverables of ``publication``: {relative path: bytes}."""
    return _html_files(publication)[0]


def _html_files(publication: Publication):
    """(files, the levels carried, the codec)."""
    settings = publication.project.html
    viewer = viewer_script()
    lods = choose_lods(publication.lods, settings)
    weight = partial(_page_bytes, compress=settings.compress_payload)
    codec, glbs = encode_levels(lods, publication.segments, settings, weight)
    if settings.lods == "auto":  # levels named in html.lods are carried as they are
        lods, glbs = lighter_levels(lods, glbs, weight)
    decoder = decoder_files() if codec == "draco" else None
    inline, scripts = [], []  # raw bytes in the single file's blocks; base64 in model.js's strings
    compress = settings.compress_payload
    for lod, glb in zip(lods, glbs):  # payload_text's gzip is cached: each level is compressed once
        inline.append(Payload(lod.name, *payload_text(glb, compress, _inline_text(compress)), len(glb)))
        scripts.append(Payload(lod.name, *payload_text(glb, compress, "base64"), len(glb)))
    ident = publication.identifier
    evidence = evidence_entries(publication)  # once: it measures the full level's faces
    single = render_page(publication, lods, inline, viewer, single=True, evidence=evidence, decoder=decoder)
    folder = render_page(publication, lods, scripts, viewer, single=False, evidence=evidence, decoder=decoder)
    files = {
        "html/index.html": folder,
        "html/viewer.js": viewer.encode("utf-8"),
        "html/model.js": model_script(scripts).encode("ascii"),
        f"{ident}.html": single,
        f"{ident}-email.zip": deterministic_zip({f"{ident}.html": single}),
    }
    if decoder is not None:
        files["html/draco_decoder.js"] = draco_script(decoder, settings.compress_payload).encode("utf-8")
    return files, lods, codec
