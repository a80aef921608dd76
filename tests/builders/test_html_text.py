"""Raw blocks: the single file's binary payloads as (almost) their own bytes in a windows-1252 page
(publisher/builders/html/octets.py), decoded by the boot script (templates/html/boot.js) after a real
HTML parser has read them."""

from __future__ import annotations

import hashlib

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from publisher.builders.html.bundle import boot_script
from publisher.builders.html.octets import CHARSET, UNSAFE, marker, octet_bytes, octets_of, page_blocks, page_bytes

HOSTILE = [
    b"", b"\x00", b"<", b"\r\n", bytes(range(256)), bytes(64), b"<" * 50, b"\x1b" * 33, b"\r" * 9,
    b"</script><!--<script>", b"]]>&amp;&lt;\"'`${}", bytes(range(255, -1, -1)) * 3,
    bytes(range(0x80, 0xA0)) * 4, b"\x1b@\x1b", b"<!--" + bytes(range(256)) + b"-->",
]


@given(st.binary(max_size=600))
@settings(max_examples=300, deadline=None)
def test_round_trip(data):
    block = octet_bytes(data)
    assert octets_of(block) == data
    assert not {0x00, 0x0D, 0x3C} & set(block)
    assert len(block) == len(data) + sum(data.count(bytes([b])) for b in UNSAFE)  # 2 bytes per unsafe byte


@pytest.mark.parametrize("data", HOSTILE)
def test_unsafe_runs(data):
    assert octets_of(octet_bytes(data)) == data


@pytest.mark.parametrize(("block", "message"), [
    (b"ab\x00", "byte 2: 0x00 is never written raw"), (b"a<", "byte 1: 0x3c is never written raw"),
    (b"ab\x1b", "byte 2: the block ends with an escape byte"), (b"\x1bA", "byte 1: 0x41 is not an escaped byte"),
])
def test_damaged_blocks_are_refused(block, message):
    with pytest.raises(ValueError, match=message):
        octets_of(block)


def test_the_page_is_ascii_around_its_blocks():
    text = '<title>Ἀθῆναι 東京 é \u0085</title><script type="application/octet-stream" data-encoding="gzip+raw">' \
        f'{marker(1)}</script><p>x</p><script type="application/octet-stream" data-encoding="gzip+raw">' \
        f'{marker(0)}</script>'
    blocks = [octet_bytes(b"\x00\x80<"), octet_bytes(bytes(range(256)))]
    page = page_bytes(text, blocks)
    outside = page.replace(blocks[0], b"").replace(blocks[1], b"")
    assert outside.isascii() and b"&#7944;&#952;" in outside and b"&#65533;</title>" in outside  # C1: U+FFFD
    assert [data for _, data in page_blocks(page)] == [bytes(range(256)), b"\x00\x80<"]
    with pytest.raises(ValueError, match="markers for blocks"):
        page_bytes(text, blocks[:1])


@pytest.mark.browser
def test_the_browser_reads_what_python_wrote(tmp_path, browser):
    """The bytes survive the windows-1252 decoder and the HTML parser (NUL, CR, "<", comments, 0x80-0x9F)
    and come back from the boot script's decoder."""
    boot = boot_script()
    blocks = b"".join(b'<script type="application/octet-stream" id="b%d">' % i + octet_bytes(d) + b"</script>"
                      for i, d in enumerate(HOSTILE))
    page_path = tmp_path / "page.html"
    page_path.write_bytes(f'<!doctype html><meta charset="{CHARSET}"><title>t</title>'.encode("ascii") + blocks
                          + b'<div id="hp-viewer" hidden></div><script>' + boot.encode("ascii") + b"</script>")
    page = browser.new_page()
    page.goto(page_path.as_uri())
    got = page.evaluate("""(n) => Array.from({length: n}, (_, i) => Array.from(
        window.heritageOctets(document.getElementById('b' + i).textContent),
        (b) => b.toString(16).padStart(2, '0')).join(''))""", len(HOSTILE))
    damaged = page.evaluate("""() => { try { window.heritageOctets('ab\\u4e00'); return 'read'; }
                                       catch (e) { return e.message; } }""")
    page.close()
    assert [hashlib.sha256(bytes.fromhex(h)).hexdigest() for h in got] == \
        [hashlib.sha256(d).hexdigest() for d in HOSTILE]
    assert "damaged" in damaged


def test_gzip_is_standard_deterministic_and_no_larger_than_zlib():
    import gzip

    import numpy as np

    from publisher.builders.html.escape import gzip_bytes

    rng = np.random.default_rng(3)
    data = (rng.integers(0, 40, 200_000).cumsum() % 251).astype(np.uint8).tobytes()  # compressible
    packed = gzip_bytes(data)
    assert gzip.decompress(packed) == data and gzip_bytes(data) == packed
    assert packed[4:8] == b"\0\0\0\0"  # no time stamp
    assert len(packed) <= len(gzip.compress(data, compresslevel=9, mtime=0))


@pytest.mark.browser
def test_a_damaged_block_is_reported(tmp_path, browser):
    """Bytes changed inside a level's gzip block (the page still parses): one clear message and one
    console error, no uncaught rejection."""
    import re

    from publisher.builders.html import build_html
    from tests.builders.browser import open_page
    from tests.builders.objects import make_publication

    page = build_html(make_publication())["test-column.html"]
    block = re.search(rb'data-lod="d2" data-encoding="gzip\+raw">(.*?)</script>', page, re.S)
    data = bytearray(octets_of(block.group(1)))
    data[40:400] = bytes(b ^ 0x5A for b in data[40:400])  # past the gzip header: the deflate data
    path = tmp_path / "damaged.html"
    path.write_bytes(page[:block.start(1)] + octet_bytes(bytes(data)) + page[block.end(1):])
    context, watched = open_page(browser, path.as_uri())
    message = watched.page.locator("#hp-message")
    message.wait_for(state="visible")
    text = message.inner_text()
    errors = list(watched.errors)
    context.close()
    assert text.startswith("The 3D model could not be shown: the page's model data is damaged"), text
    assert len(errors) == 1 and "damaged" in errors[0], errors
