"""Getting data into a page safely: JSON inside <script>, binary payloads as text, CSP hashes.

Binary data in the single file is "base-128" text: 7 bits per one-byte UTF-8 character, where base64
spends 8 bits on 6 (the page is 14 % larger than its bytes instead of 33 %). The bytes are read as one
bit string, most significant bit first, cut into 7-bit groups (the last padded with zero bits); a group
is written as the ASCII character of that value, except the four values an HTML parser would change
or act on inside a <script> element (NUL becomes U+FFFD, CR becomes LF, "<" may end the element or
start a comment) and DEL (``UNSAFE``): a group with one of those values is written
together with the next group as one two-byte character ``0x100 + (k << 7 | next)`` (k its index in
``UNSAFE``), or as ``0x300 + k`` when it is the last group. The decoder (``templates/html/boot.js``)
reads the byte count as floor(7 * groups / 8).
"""

from __future__ import annotations

import base64
import gzip
import hashlib
import json
from functools import lru_cache

from markupsafe import Markup

import numpy as np

__all__ = ["script_json", "script_text", "gzip_bytes", "payload_text", "as_text", "base128_text",
           "base128_bytes", "csp_hash", "UNSAFE"]

UNSAFE = (0x00, 0x0D, 0x3C, 0x7F)
"""7-bit group values never written as themselves: NUL, CR, "<" (the HTML parser changes or acts on
them inside <script>) and DEL (the one ASCII control some mail tools strip)."""
_PAIR, _LAST = 0x100, 0x300

_JSON_ESCAPES = {"<": "\\u003c", ">": "\\u003e", "&": "\\u0026", "\u2028": "\\u2028", "\u2029": "\\u2029"}


def script_json(value) -> Markup:
    """``value`` as JSON safe inside a <script> element: <, >, & and U+2028/2029 as \\u escapes, so no
    user string can close the element or open a comment, and the text is also valid JavaScript."""
    text = json.dumps(value, ensure_ascii=False, separators=(",", ":"), allow_nan=False)
    return Markup("".join(_JSON_ESCAPES.get(ch, ch) for ch in text))


def script_text(code: str) -> Markup:
    """JavaScript source for an inline <script>: ``</script`` and ``<!--`` cannot end or change the
    element (``<\\/`` and ``<\\!--`` mean the same inside strings and regular expressions)."""
    safe = code.replace("</", "<\\/").replace("<!--", "<\\!--")
    return Markup(safe)


@lru_cache(maxsize=16)  # the e-mail budget builds the page again for each texture size it tries
def gzip_bytes(data: bytes) -> bytes:
    """``data`` as a gzip member the browser's DecompressionStream reads: Zopfli's deflate (1.5 %
    smaller than zlib's level 9 on meshopt data, 3.7 % on the viewer's script, at about 1 s per MB),
    deterministic (no name, mtime 0); zlib level 9 when the zopfli module is missing."""
    try:
        import zopfli.gzip
    except ImportError:  # pragma: no cover - zopfli is a dependency; a stripped install still works
        return gzip.compress(data, compresslevel=9, mtime=0)
    return zopfli.gzip.compress(data, numiterations=5 if len(data) > 1_000_000 else 10)


def payload_text(data: bytes, compress: bool, text: str = "base128") -> tuple[str, str]:
    """``data`` as page text (gzip-compressed first when ``compress``, see :func:`gzip_bytes`) and its
    encoding name for the viewer, e.g. "gzip+base128".

    text : "base128" (the single file's <script> blocks) or "base64" (strings in the folder's model.js)
    """
    if compress:
        data = gzip_bytes(data)
    return as_text(data, text), f"gzip+{text}" if compress else text


def as_text(data: bytes, text: str) -> str:
    """``data`` in the text encoding ``text``: "base128" or "base64"."""
    return base128_text(data) if text == "base128" else base64.b64encode(data).decode("ascii")


def _groups(data: bytes) -> np.ndarray:
    """(ceil(8 n / 7),) int64 7-bit groups of ``data``, most significant bit first."""
    n = len(data)
    padded = np.zeros(-(-n // 7) * 7, np.uint8)
    padded[:n] = np.frombuffer(data, np.uint8)
    rows = np.zeros((len(padded) // 7, 8), np.uint8)  # every 7 bytes, behind a zero byte, are one 56-bit number
    rows[:, 1:] = padded.reshape(-1, 7)
    numbers = rows.view(">u8").astype(np.uint64)
    shifts = np.arange(49, -1, -7, dtype=np.uint64)
    return ((numbers >> shifts) & np.uint64(0x7F)).astype(np.int64).ravel()[: -(-8 * n // 7)]


def base128_text(data: bytes) -> str:
    """``data`` as base-128 text (see the module docstring); safe inside any <script> element."""
    groups = _groups(data)
    code = groups.copy()
    keep = np.ones(len(groups), bool)
    unsafe = np.flatnonzero(np.isin(groups, UNSAFE))
    # in a run of consecutive unsafe groups, every second one is swallowed by the pair before it
    run_start = np.concatenate([[True], np.diff(unsafe) != 1]) if len(unsafe) else np.zeros(0, bool)
    starts = np.maximum.accumulate(np.where(run_start, np.arange(len(unsafe)), 0))
    starters = unsafe[(np.arange(len(unsafe)) - starts) % 2 == 0]
    k = np.searchsorted(np.asarray(UNSAFE), groups[starters])
    paired = starters[starters + 1 < len(groups)]
    code[paired] = _PAIR + (k[: len(paired)] << 7 | groups[paired + 1])
    keep[paired + 1] = False
    if len(paired) < len(starters):  # the last group, alone
        code[starters[-1]] = _LAST + k[-1]
    return code[keep].astype("<u4").tobytes().decode("utf-32-le")


def base128_bytes(text: str) -> bytes:
    """The reader twin of :func:`base128_text`."""
    code = np.frombuffer(text.encode("utf-32-le"), "<u4").astype(np.int64)
    if np.any((code >= 0x80) & (code < _PAIR)) or np.any(code >= _LAST + len(UNSAFE)):
        raise ValueError("not base-128 text: a character outside its alphabet")
    pair, last = (code >= _PAIR) & (code < _LAST), code >= _LAST
    first = np.where(pair, np.asarray(UNSAFE)[np.clip((code - _PAIR) >> 7, 0, 3)],
                     np.where(last, np.asarray(UNSAFE)[np.clip(code - _LAST, 0, 3)], code))
    groups = np.empty(len(code) + int(pair.sum()), np.int64)
    slot = np.arange(len(code)) + np.concatenate([[0], np.cumsum(pair)[:-1]])
    groups[slot] = first
    groups[slot[pair] + 1] = (code[pair] - _PAIR) & 0x7F
    bits = ((groups[:, None] >> np.arange(6, -1, -1)) & 1).astype(np.uint8).ravel()
    return np.packbits(bits[: len(bits) // 8 * 8]).tobytes()


def csp_hash(code: str) -> str:
    """The CSP source expression allowing exactly the inline script ``code`` ('sha256-...')."""
    digest = hashlib.sha256(code.encode("utf-8")).digest()
    return "'sha256-" + base64.b64encode(digest).decode("ascii") + "'"
