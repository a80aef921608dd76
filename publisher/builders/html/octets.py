"""Binary data almost as it is in the single file: a windows-1252 page with raw byte blocks.

The single file declares ``<meta charset="windows-1252">``. That encoding decodes every byte to a
character of its own (0x00-0x7F ASCII, 0xA0-0xFF the same code points, 0x80-0x9F the characters of
the WHATWG windows-1252 index, its five holes to U+0081, U+008D, U+008F, U+0090, U+009D), so the bytes
of a non-executed ``<script type="application/octet-stream">`` block come back from its textContent
one character each (the viewer maps the characters back with a table: ``templates/html/boot.js``).
Inside a <script> element the HTML parser changes only NUL (to U+FFFD) and CR (CR and CRLF to LF),
and acts on "<" (``</script`` ends the element, ``<!--`` changes how the end is found): those three
bytes, and the escape byte itself, are written as ``ESCAPE`` followed by the byte plus 0x40
(``UNSAFE``; 4 bytes in 256 cost 2, so random data grows by 1.6 %). Every other byte is written as it is.

Everything else in the page is ASCII (:func:`page_bytes`): HTML text and attributes carry other
characters as character references, and the JSON and the script inside <script> as \\u escapes. The
C1 controls U+0080-U+009F cannot be written in such a page's text (no byte decodes to most of them,
and the parser reads the references &#128;-&#159; as windows-1252's characters): they become U+FFFD
there (they are never meant as text; the page's JSON still carries them).
"""

from __future__ import annotations

import re

import numpy as np

__all__ = ["CHARSET", "ESCAPE", "UNSAFE", "SHIFT", "octet_bytes", "octets_of", "marker", "page_bytes",
           "page_blocks"]

CHARSET = "windows-1252"
ESCAPE = 0x1B
"""The escape byte (ESC); what follows it is an escaped byte plus ``SHIFT``."""
UNSAFE = (0x00, 0x0D, 0x3C, ESCAPE)
"""Bytes never written as themselves: NUL, CR, "<" (the HTML parser changes or acts on them inside
<script>) and the escape byte."""
SHIFT = 0x40

_C1_CONTROLS = {code: 0xFFFD for code in range(0x80, 0xA0)}
_MARKER = "<hp-octets {}>"  # every user string is escaped ("<" becomes &lt; or \u003c): none can be this
_MARKER_RE = re.compile(rb"<hp-octets (\d+)>")
_BLOCK_RE = re.compile(rb'<script type="application/octet-stream"([^>]*)>(.*?)</script>', re.S)


def octet_bytes(data: bytes) -> bytes:
    """``data`` as the bytes of a raw block: safe inside a <script> element of a windows-1252 page."""
    raw = np.frombuffer(data, np.uint8)
    unsafe = np.isin(raw, UNSAFE)
    out = np.empty(len(raw) + int(unsafe.sum()), np.uint8)
    slot = np.arange(len(raw)) + np.concatenate([[0], np.cumsum(unsafe)[:-1]]) if len(raw) else np.zeros(0, int)
    out[slot] = np.where(unsafe, ESCAPE, raw)
    out[slot[unsafe] + 1] = raw[unsafe] + SHIFT
    return out.tobytes()


def octets_of(block: bytes) -> bytes:
    """The reader twin of :func:`octet_bytes`; a ValueError when ``block`` cannot be one of its outputs."""
    raw = np.frombuffer(block, np.uint8)
    bad = np.isin(raw, UNSAFE[:3])
    if bad.any():
        raise ValueError(f"byte {int(np.flatnonzero(bad)[0])}: 0x{int(raw[bad][0]):02x} is never written raw")
    starts = np.flatnonzero(raw == ESCAPE)  # an escaped byte is never the escape byte: each one starts a pair
    if len(starts) and starts[-1] + 1 >= len(raw):
        raise ValueError(f"byte {int(starts[-1])}: the block ends with an escape byte")
    following = raw[starts + 1].astype(np.int64) - SHIFT
    wrong = ~np.isin(following, UNSAFE)
    if wrong.any():
        raise ValueError(f"byte {int(starts[wrong][0]) + 1}: 0x{int(raw[starts[wrong][0] + 1]):02x} is not an "
                         "escaped byte")
    out = raw.copy()
    out[starts + 1] = following
    keep = np.ones(len(raw), bool)
    keep[starts] = False
    return out[keep].tobytes()


def marker(index: int) -> str:
    """The text standing for raw block ``index`` in a rendered page until :func:`page_bytes` puts it in."""
    return _MARKER.format(index)


def page_bytes(text: str, blocks: list[bytes]) -> bytes:
    """The windows-1252 bytes of a rendered page ``text`` whose raw blocks are still markers
    (``marker(i)`` for ``blocks[i]``, the already escaped bytes): every other character outside ASCII
    as a character reference (C1 controls as U+FFFD's). ``text`` must carry non-ASCII only where references
    are read (HTML text and attribute values): its JSON and scripts must be ASCII already."""
    ascii_text = text.translate(_C1_CONTROLS).encode("ascii", "xmlcharrefreplace")
    pieces = _MARKER_RE.split(ascii_text)
    found = [int(i) for i in pieces[1::2]]
    if sorted(found) != list(range(len(blocks))):
        raise ValueError(f"the page has markers for blocks {found}, expected each of 0..{len(blocks) - 1} once")
    out = [pieces[0]]
    for index, rest in zip(found, pieces[2::2]):
        out += [blocks[index], rest]
    return b"".join(out)


def page_blocks(page: bytes) -> list[tuple[dict[str, str], bytes]]:
    """Reader twin of :func:`page_bytes` for tests and tools: each octet-stream block of a single-file
    page as (its attributes, the bytes it carries: unescaped when its encoding ends in "raw", else its
    text's bytes as they are)."""
    out = []
    for attributes, body in _BLOCK_RE.findall(page):
        attrs = dict(re.findall(r'([\w-]+)="([^"]*)"', attributes.decode("ascii")))
        out.append((attrs, octets_of(body) if attrs.get("data-encoding", "").endswith("raw") else body))
    return out
