"""What ``object.licence`` may say: an SPDX licence expression or a rights statement URI.

SPDX ids and expressions ("CC-BY-4.0", "MIT OR Apache-2.0") are checked against the SPDX licence list
that the ``license-expression`` package ships (and written back in the list's spelling); a user-defined
``LicenseRef-<id>`` and ``NOASSERTION`` are SPDX's own escapes (SPDX 2.3, annex D). URIs are the twelve
rightsstatements.org statements (``http(s)://rightsstatements.org/vocab/<id>/1.0/``) and the Creative
Commons Public Domain Mark. A typo fails with the nearest valid ids.
"""

from __future__ import annotations

import difflib
import re
from functools import cache

__all__ = ["RIGHTS_STATEMENTS", "PUBLIC_DOMAIN_MARK", "normalise_licence", "requires_attribution", "licence_url"]

RIGHTS_STATEMENTS = ("InC", "InC-OW-EU", "InC-EDU", "InC-NC", "InC-RUU", "NoC-CR", "NoC-NC", "NoC-OKLR",
                     "NoC-US", "CNE", "UND", "NKC")
"""The statements of rightsstatements.org, version 1.0 (In Copyright, No Copyright, Other)."""

PUBLIC_DOMAIN_MARK = "https://creativecommons.org/publicdomain/mark/1.0/"
"""Creative Commons' Public Domain Mark: no known copyright (a mark, not a licence)."""

_RIGHTS_URI = re.compile(r"^https?://rightsstatements\.org/vocab/([A-Za-z-]+)/1\.0/$")
_PDM_URI = re.compile(r"^https?://creativecommons\.org/publicdomain/mark/1\.0/$")
_CC_URI = re.compile(r"^https?://creativecommons\.org/(licenses/(by(?:-nc)?(?:-nd|-sa)?)|publicdomain/(zero))"
                     r"/(\d\.\d)/?$")
_USER_REF = re.compile(r"^(DocumentRef-[A-Za-z0-9.-]+:)?LicenseRef-[A-Za-z0-9.-]+$")
_SPECIAL = ("NOASSERTION",)
_ATTRIBUTION = re.compile(r"^(CC-BY-|ODC-By-|ODbL-)", re.IGNORECASE)
"""Licences whose terms ask for a credit line: every Creative Commons BY licence (BY, BY-SA, BY-NC,
BY-ND, BY-NC-SA, BY-NC-ND, ported versions too) and the Open Data Commons attribution licences."""


@cache
def _licensing():
    from license_expression import get_spdx_licensing

    return get_spdx_licensing()


@cache
def _spdx_ids() -> tuple[str, ...]:
    """The SPDX list's own ids (licences and exceptions), without the LicenseRef- entries the package
    adds from ScanCode's database."""
    keys = {str(symbol.key) for symbol in _licensing().known_symbols.values()}
    return tuple(sorted(k for k in keys if not k.startswith("LicenseRef-")))


def _nearest(word: str, choices: tuple[str, ...], n: int = 3) -> list[str]:
    """The ``n`` choices nearest to ``word`` (case-insensitive): those it begins first, then by
    similarity."""
    by_upper = {c.upper(): c for c in choices}
    key = word.upper()
    close = difflib.get_close_matches(key, list(by_upper), n=8, cutoff=0.6)
    close.sort(key=lambda c: (not c.startswith(key), -difflib.SequenceMatcher(None, key, c).ratio(),
                              abs(len(c) - len(key)), c))
    return [by_upper[c] for c in close[:n]]


def _did_you_mean(options: list[str]) -> str:
    if not options:
        return ""
    listed = options[0] if len(options) == 1 else f"{', '.join(options[:-1])} or {options[-1]}"
    return f" (did you mean {listed}?)"


def _check_uri(value: str) -> str:
    match = _RIGHTS_URI.match(value)
    if match and match.group(1) in RIGHTS_STATEMENTS:
        return value
    if _PDM_URI.match(value):
        return value
    if "rightsstatements.org" in value:
        tail = re.sub(r"^.*?/vocab/", "", value).split("/")[0]
        ids = _nearest(tail, RIGHTS_STATEMENTS) if tail else []
        hint = _did_you_mean([f"https://rightsstatements.org/vocab/{i}/1.0/" for i in ids[:2]])
        raise ValueError("not a rightsstatements.org statement: write https://rightsstatements.org/vocab/"
                         f"<statement>/1.0/ with one of {', '.join(RIGHTS_STATEMENTS)}{hint}")
    cc = _CC_URI.match(value)
    if cc:
        spdx = f"CC-{cc.group(2).upper()}-{cc.group(4)}" if cc.group(2) else f"CC0-{cc.group(4)}"
        raise ValueError(f"give a Creative Commons licence by its SPDX id (did you mean {spdx}?)")
    raise ValueError("a licence URI must be a rightsstatements.org statement (https://rightsstatements.org/"
                     f"vocab/InC/1.0/, ...) or the Public Domain Mark ({PUBLIC_DOMAIN_MARK}); "
                     "for a licence give its SPDX id (CC-BY-4.0, CC0-1.0, ...)")


def normalise_licence(value: str) -> str:
    """``value`` checked and in its canonical spelling ("cc-by-4.0" -> "CC-BY-4.0"); raises ValueError
    naming the nearest valid ids for an unknown one."""
    from license_expression import ExpressionError, ExpressionParseError

    value = value.strip()
    if value.startswith(("http://", "https://")):
        return _check_uri(value)
    if value in _SPECIAL or _USER_REF.match(value):
        return value
    licensing = _licensing()
    try:
        parsed = licensing.parse(value, validate=False)
    except (ExpressionError, ExpressionParseError) as exc:
        raise ValueError(f"not an SPDX licence expression: {exc}") from None
    if parsed is None:
        raise ValueError("must be an SPDX licence id such as CC-BY-4.0, or a rights statement URI")
    unknown = [key for key in licensing.unknown_license_keys(parsed)
               if key not in _SPECIAL and not _USER_REF.match(key)]
    if unknown:
        key = unknown[0]
        what = "not on the SPDX licence list" if key == value else f"{key!r} is not on the SPDX licence list"
        raise ValueError(f"{what}{_did_you_mean(_nearest(key, _spdx_ids()))}")
    return parsed.render("{symbol.key}")


def requires_attribution(licence: str) -> bool:
    """Whether ``licence`` (as normalised) asks for a credit line: a BY licence, in an AND of licences
    or in every alternative of an OR. Rights statements ask for none (their terms are the law's)."""
    if licence.startswith(("http://", "https://")) or licence in _SPECIAL or _USER_REF.match(licence):
        return False
    from license_expression import AND, OR

    def needs(node) -> bool:
        if isinstance(node, OR):
            return all(needs(arg) for arg in node.args)
        if isinstance(node, AND):
            return any(needs(arg) for arg in node.args)
        key = str(getattr(getattr(node, "license_symbol", node), "key", node))
        return bool(_ATTRIBUTION.match(key))

    return needs(_licensing().parse(licence, validate=False))


_CC_ID = re.compile(r"^CC-(BY(?:-NC)?(?:-ND|-SA)?)-(\d\.\d)$", re.IGNORECASE)


def licence_url(licence: str) -> str:
    """The web page of a licence (one address for the page, the PDF and the bag): a URI as is;
    "CC-BY-4.0" -> https://creativecommons.org/licenses/by/4.0/; "CC0-1.0" -> the CC0 deed; a compound
    expression ("MIT OR Apache-2.0") -> the SPDX list; another SPDX id -> its spdx.org page."""
    if licence.startswith(("http://", "https://")):
        return licence
    match = _CC_ID.match(licence)
    if match:
        return f"https://creativecommons.org/licenses/{match.group(1).lower()}/{match.group(2)}/"
    if licence.upper().startswith("CC0-"):
        return f"https://creativecommons.org/publicdomain/zero/{licence[4:]}/"
    if " " in licence:
        return "https://spdx.org/licenses/"
    return f"https://spdx.org/licenses/{licence}.html"
