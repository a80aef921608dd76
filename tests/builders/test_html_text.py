"""Base-128: the single file's binary payloads as text (publisher/builders/html/escape.py), decoded by the
boot script (templates/html/boot.js) after a real HTML parser has read them."""

from __future__ import annotations

import hashlib

import pytest
from hypothesis import given, settings, strategies as st

from publisher.builders.html.escape import UNSAFE, base128_bytes, base128_text
from publisher.resources import resource_dir


HOSTILE = [
    b"", b"\x00", b"<", b"\r\n", bytes(range(256)), bytes(64), b"<" * 50, b"\x7f" * 33, b"\r" * 9,
    b"</script><!--<script>", b"]]>&amp;&lt;\"'`${}", bytes(range(255, -1, -1)) * 3,
]


@given(st.binary(max_size=600))
@settings(max_examples=300, deadline=None)
def test_round_trip(data):
    text = base128_text(data)
    assert base128_bytes(text) == data
    assert not {chr(v) for v in UNSAFE} & set(text)
    groups = -(-8 * len(data) // 7)  # 8 bits of page per 7 bits of data; an escaped last group takes 2
    assert groups <= len(text.encode("utf-8")) <= groups + 1


@pytest.mark.parametrize("data", HOSTILE)
def test_unsafe_runs(data):
    assert base128_bytes(base128_text(data)) == data


def test_foreign_text_is_refused():
    with pytest.raises(ValueError, match="outside its alphabet"):
        base128_bytes("abc\u00e9")


@pytest.mark.browser
def test_the_browser_reads_what_python_wrote(tmp_path, browser):
    """The bytes survive the HTML parser (NUL, CR, "<", comments) and the boot script's decoder."""
    boot = (resource_dir("templates") / "html" / "boot.js").read_text(encoding="utf-8")
    blocks = "".join(f'<script type="application/octet-stream" id="b{i}">{base128_text(d)}</script>'
                     for i, d in enumerate(HOSTILE))
    page_path = tmp_path / "page.html"
    page_path.write_text(f'<!doctype html><meta charset="utf-8"><title>t</title>{blocks}'
                         f'<div id="hp-viewer" hidden></div><script>{boot}</script>', encoding="utf-8")
    page = browser.new_page()
    page.goto(page_path.as_uri())
    got = page.evaluate("""(n) => Array.from({length: n}, (_, i) => Array.from(
        window.heritageBase128(document.getElementById('b' + i).textContent),
        (b) => b.toString(16).padStart(2, '0')).join(''))""", len(HOSTILE))
    page.close()
    assert [hashlib.sha256(bytes.fromhex(h)).hexdigest() for h in got] == \
        [hashlib.sha256(d).hexdigest() for d in HOSTILE]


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
