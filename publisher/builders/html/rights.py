"""The licence as a link and as the lines every picture of the model carries."""

from __future__ import annotations

import re

from ...config import ObjectMetadata
from ...publication import Publication

__all__ = ["licence_url", "rights_lines", "withheld_note"]

_CC = re.compile(r"^CC-(BY(?:-NC)?(?:-ND|-SA)?)-(\d\.\d)$", re.IGNORECASE)


def licence_url(licence: str) -> str:
    """A web address for an SPDX licence id or a rights statement URI.

    "CC-BY-4.0" -> https://creativecommons.org/licenses/by/4.0/, "CC0-1.0" -> the CC0 deed, another SPDX
    id -> its spdx.org page (compound expressions such as "MIT OR Apache-2.0" -> the SPDX list), a URI
    -> itself.
    """
    if licence.startswith(("http://", "https://")):
        return licence
    match = _CC.match(licence)
    if match:
        return f"https://creativecommons.org/licenses/{match.group(1).lower()}/{match.group(2)}/"
    if licence.upper() == "CC0-1.0":
        return "https://creativecommons.org/publicdomain/zero/1.0/"
    if " " in licence:
        return "https://spdx.org/licenses/"
    return f"https://spdx.org/licenses/{licence}.html"


def rights_lines(obj: ObjectMetadata) -> list[str]:
    """The credit stamped on screenshots: title and identifier, then licence, attribution, institution."""
    credit = " · ".join(part for part in (f"Licence: {obj.licence}", obj.attribution, obj.institution) if part)
    return [f"{obj.title} ({obj.identifier})", credit]


def withheld_note(publication: Publication) -> str:
    """The footer's sentence when the levels builder withheld the level meshes (naming them and why),
    else "" (the page says nothing of files it does not carry)."""
    facts = publication.level_files
    if facts is None or facts.withheld is None:
        return ""
    names = ", ".join(lod.name for lod in publication.lods)
    return f"Level meshes withheld from this deliverable ({names}): {facts.withheld.reason}"
