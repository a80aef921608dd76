"""Getting data into a page safely: JSON inside <script>, binary payloads, CSP hashes.

Binary data is gzip (Zopfli) bytes, in the single file as raw blocks of a windows-1252 page
(:mod:`.octets`: 1.6 % larger than the bytes), in the folder's model.js as base64 (33 %).
"""

from __future__ import annotations

import base64
import gzip
import hashlib
import json
from functools import lru_cache

from markupsafe import Markup

from .octets import octet_bytes

__all__ = ["script_json", "script_text", "gzip_bytes", "payload_text", "as_text", "csp_hash"]

_JSON_ESCAPES = {"<": "\\u003c", ">": "\\u003e", "&": "\\u0026"}  # the rest is ASCII already


def script_json(value) -> Markup:
    """``value`` as ASCII JSON safe inside a <script> element: every other character, and <, > and &,
    as \\u escapes, so no user string can close the element or open a comment, the text is also valid
    JavaScript, and it reads the same in a windows-1252 page (:mod:`.octets`) as in a UTF-8 one."""
    text = json.dumps(value, ensure_ascii=True, separators=(",", ":"), allow_nan=False)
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


def payload_text(data: bytes, compress: bool, text: str = "raw") -> tuple[bytes, str]:
    """``data`` as page bytes (gzip-compressed first when ``compress``, see :func:`gzip_bytes`) and its
    encoding name for the viewer, e.g. "gzip+raw".

    text : "raw" (the single file's <script> blocks, :mod:`.octets`) or "base64" (ASCII: strings in the
    folder's model.js, or blocks of a single file without compression)
    """
    if compress:
        data = gzip_bytes(data)
    return as_text(data, text), f"gzip+{text}" if compress else text


def as_text(data: bytes, text: str) -> bytes:
    """``data`` in the page encoding ``text``: "raw" (escaped bytes of a windows-1252 page) or "base64"."""
    if text == "raw":
        return octet_bytes(data)
    if text == "base64":
        return base64.b64encode(data)
    raise ValueError(f"unknown page encoding {text!r}")


def csp_hash(code: str) -> str:
    """The CSP source expression allowing exactly the inline script ``code`` ('sha256-...')."""
    digest = hashlib.sha256(code.encode("utf-8")).digest()
    return "'sha256-" + base64.b64encode(digest).decode("ascii") + "'"
