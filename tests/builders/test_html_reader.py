"""The viewer's own GLB reader (templates/html/src/loader.js) refuses, with a message naming it, every GLB
it does not know instead of drawing it wrong: each case is the test object's smallest level (the one the
page loads first) rewritten by hand, put in a single file in place of the real one and opened in
headless Chromium, which must show the refusal and make no request.
"""

from __future__ import annotations

import base64
import re
import struct

import pytest

from publisher.builders.html import build_html
from publisher.builders.html.models import encode_lod
from publisher.config import HtmlSettings
from publisher.gltf_container import glb_chunks, pack_glb
from tests.builders.browser import ARTIFACTS, open_page
from tests.builders.objects import SEGMENTS, make_publication

pytestmark = pytest.mark.browser


def _glb(gltf: dict, binary: bytes, version: int = 2) -> bytes:
    """``gltf`` and ``binary`` as a GLB whose header says glTF binary ``version``."""
    data = pack_glb(gltf, binary)
    return data[:4] + struct.pack("<I", version) + data[8:]


def _unlit(g):
    g["extensionsUsed"].append("KHR_materials_unlit")


def _external(g):
    g["buffers"][0]["uri"] = "model.bin"


def _lines(g):
    g["meshes"][0]["primitives"][0]["mode"] = 1


def _two_primitives(g):
    g["meshes"][0]["primitives"].append(dict(g["meshes"][0]["primitives"][0]))


def _sparse(g):
    g["accessors"][0]["sparse"] = {"count": 1, "indices": {}, "values": {}}


def _tangents(g):
    primitive = g["meshes"][1]["primitives"][0]
    primitive["attributes"]["TANGENT"] = primitive["attributes"]["POSITION"]


def _normal_map(g):
    g["materials"][0]["normalTexture"] = {"index": 0}


def _gif(g):
    g["images"][0]["mimeType"] = "image/gif"


CASES = {  # name -> (rewrite of the JSON, what the message names)
    "unknown-extension": (_unlit, "extension KHR_materials_unlit"),
    "external-buffer": (_external, "buffer 0 is an external file or data URI"),
    "lines": (_lines, "mesh 0 is not made of triangles (mode 1)"),
    "two-primitives": (_two_primitives, "mesh 0 has 2 primitives, not one"),
    "sparse-accessor": (_sparse, "accessor 0 is sparse"),
    "tangents": (_tangents, "mesh 1's attribute TANGENT"),
    "normal-map": (_normal_map, "material 0 has normalTexture"),
    "gif-texture": (_gif, "image 0 of type image/gif"),
}


@pytest.fixture(scope="module")
def plain_page() -> tuple[str, bytes]:
    """The test object's single file with base64 payloads, and the GLB of its smallest level (d2)."""
    publication = make_publication({"compress_payload": False})
    page = build_html(publication)["test-column.html"].decode()
    d2 = encode_lod(publication.lod("d2"), SEGMENTS, HtmlSettings(compress_payload=False))
    return page, d2


def _with_level(page: str, name: str, glb: bytes) -> str:
    block = re.compile(rf'(<script type="application/octet-stream" data-lod="{name}" data-encoding="base64">)'
                       r'[^<]*(</script>)')
    assert block.search(page), name
    return block.sub(lambda m: m.group(1) + base64.b64encode(glb).decode() + m.group(2), page)


def _refusal(browser, tmp_path, page: str, case: str) -> str:
    path = tmp_path / f"{case}.html"
    path.write_text(page, encoding="utf-8")
    context, watched = open_page(browser, path.as_uri())
    message = watched.page.locator("#hp-message")
    message.wait_for(state="visible")
    text = message.inner_text()
    watched.page.screenshot(path=str(ARTIFACTS / f"reader-refuses-{case}.png"))
    errors = list(watched.errors)
    requests = [url for url in watched.requests if not url.startswith("file:")]
    context.close()
    # the page reports the failure once, as a console error carrying the same message
    assert len(errors) == 1 and "heritage-publisher" in errors[0], errors
    assert not requests, requests
    return text


def test_the_real_level_is_read(plain_page):
    page, d2 = plain_page
    assert _with_level(page, "d2", d2) == page  # the page carries exactly this GLB: the rewrites start from it


@pytest.mark.parametrize("case", list(CASES))
def test_reader_refuses_what_it_does_not_know(browser, tmp_path, plain_page, case):
    page, d2 = plain_page
    gltf, binary = glb_chunks(d2)
    rewrite, named = CASES[case]
    rewrite(gltf)
    text = _refusal(browser, tmp_path, _with_level(page, "d2", _glb(gltf, binary)), case)
    assert text == ("The 3D model could not be shown: this viewer reads only the GLBs heritage-publisher "
                    f"writes: {named}")


def test_reader_refuses_another_glb_version(browser, tmp_path, plain_page):
    page, d2 = plain_page
    gltf, binary = glb_chunks(d2)
    text = _refusal(browser, tmp_path, _with_level(page, "d2", _glb(gltf, binary, version=1)), "version-1")
    assert text.endswith("writes: glTF binary version 1, not 2")
