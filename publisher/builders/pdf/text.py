"""User text on its way into a PDF: characters the font lacks, and LaTeX escaping.

Every user string passes :func:`displayable` (characters outside the font's coverage become a
visible, bracketed note, control characters are dropped) before an engine lays it out; the latex
engine then escapes it with :func:`latex_escape`, applied automatically to every template variable
(only :class:`Tex` values, built in Python from escaped parts, pass unchanged). The PDF metadata
(Info, XMP) keeps the original text: it holds any Unicode.
"""

from __future__ import annotations

import re
import unicodedata

__all__ = ["Tex", "displayable", "latex_escape", "tex_finalize", "FALLBACK_NOTE", "script_of"]

FALLBACK_NOTE = ("Text in a script the document font cannot draw is shown as [CJK: n characters not shown] "
                 "(or [n characters not shown]); the original text is in the document's metadata "
                 "(File > Properties, XMP) and in the HTML bundle.")
"""The sentence the help page prints so that a reader understands a placeholder."""


class Tex(str):
    """A string that is already valid LaTeX (built in Python from escaped pieces); templates emit it as is."""

    __slots__ = ()


_CJK = ((0x1100, 0x11FF), (0x2E80, 0x2FDF), (0x3000, 0x30FF), (0x3100, 0x31FF), (0x3200, 0x9FFF),
        (0xA960, 0xA97F), (0xAC00, 0xD7FF), (0xF900, 0xFAFF), (0xFE30, 0xFE4F), (0xFF00, 0xFFEF),
        (0x20000, 0x3FFFF))


def script_of(char: str) -> str:
    """"CJK" for Chinese, Japanese and Korean characters, else ""."""
    cp = ord(char)
    return "CJK" if any(a <= cp <= b for a, b in _CJK) else ""


def displayable(text: str, coverage: frozenset[int]) -> str:
    """``text`` with every run of characters outside ``coverage`` replaced by a bracketed note
    ("[CJK: 4 characters not shown]"), line breaks and tabs made spaces, other control characters
    removed. Combining sequences are composed first (NFC), so "e" + U+0301 prints as "é"."""
    text = unicodedata.normalize("NFC", str(text))
    out: list[str] = []
    run: list[str] = []

    def flush() -> None:
        if run:
            scripts = {script_of(c) for c in run}
            label = "CJK: " if scripts == {"CJK"} else ""
            n = len(run)
            out.append(f"[{label}{n} character{'s' if n != 1 else ''} not shown]")
            run.clear()

    for char in text:
        if char in "\r\n\t":
            flush()
            out.append(" ")
        elif unicodedata.category(char) in ("Cc", "Cf", "Cs", "Co", "Cn"):
            continue
        elif ord(char) in coverage or char == " ":
            flush()
            out.append(char)
        else:
            run.append(char)
    flush()
    return "".join(out)


_LATEX = {
    "\\": r"\textbackslash{}", "{": r"\{", "}": r"\}", "#": r"\#", "$": r"\$", "%": r"\%", "&": r"\&",
    "_": r"\_", "^": r"\textasciicircum{}", "~": r"\textasciitilde{}", "<": r"\textless{}",
    ">": r"\textgreater{}", "|": r"\textbar{}", '"': r"\textquotedbl{}", "[": "{[}", "]": "{]}",
    "-": r"-\kern0pt{}", "`": r"\textasciigrave{}", "'": r"\textquotesingle{}", "\u00a0": "~",
}
_LATEX_RE = re.compile("|".join(re.escape(k) for k in _LATEX))


LONG_TOKEN = 20
"""Tokens (runs without spaces) longer than this get line-break points: TeX cannot hyphenate an
inventory number, a URL or a file name, and such a token would run out of its table cell."""
_AFTER_SEPARATOR = re.compile(r"(?<=[/._\-:?=&,;#+])")
_CHUNK = 10
_SOFT_BREAK = r"\penalty0{}"  # a legal line break that adds no space and no hyphen
_HARD_BREAK = r"\penalty500{}"  # the same inside a long run of letters or digits, less welcome


def _escape_plain(text: str) -> str:
    return _LATEX_RE.sub(lambda m: _LATEX[m.group(0)], text)


def _escape_long(token: str) -> str:
    """A long token, escaped, with breaks after separators and every ``_CHUNK`` characters of a run
    without them."""
    pieces = []
    for part in _AFTER_SEPARATOR.split(token):
        runs = [part[i:i + _CHUNK] for i in range(0, len(part), _CHUNK)] if len(part) > LONG_TOKEN else [part]
        pieces.append(_HARD_BREAK.join(_escape_plain(run) for run in runs))
    return _SOFT_BREAK.join(piece for piece in pieces if piece)


def latex_escape(text: str) -> str:
    """``text`` as LaTeX that typesets exactly these characters and can run no command: the ten
    specials and the characters that form ligatures or optional arguments are replaced by commands,
    and tokens longer than :data:`LONG_TOKEN` characters get line-break points. Apply
    :func:`displayable` first."""
    return "".join(_escape_long(t) if len(t) > LONG_TOKEN else _escape_plain(t)
                   for t in re.split(r"(\s+)", str(text)))


def tex_finalize(coverage: frozenset[int]):
    """A Jinja2 ``finalize`` hook: every value a template prints goes through :func:`displayable`
    and :func:`latex_escape`, except :class:`Tex` values; printing None is an error."""

    def finalize(value) -> str:
        if isinstance(value, Tex):
            return value
        if value is None:
            raise ValueError("a template printed None")
        return latex_escape(displayable(str(value), coverage))

    return finalize
